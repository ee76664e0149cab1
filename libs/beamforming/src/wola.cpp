#include "masa/beamforming/wola.hpp"

#include <fftw3.h>

#include <mutex>

#include "masa/dsp/real_fft.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "masa/core/angles.hpp"

namespace masa::beamforming {

std::vector<float> sqrt_hann(int length) {
  std::vector<float> h(static_cast<size_t>(length));
  for (int n = 0; n < length; ++n) {
    h[static_cast<size_t>(n)] = static_cast<float>(std::sqrt(0.5 - 0.5 * std::cos(2.0 * kPi * n / length)));
  }
  return h;
}

WolaAnalysis::~WolaAnalysis() { release(); }

void WolaAnalysis::release() {
  const std::lock_guard<std::mutex> planner(masa::dsp::fftw_planner_mutex());
  if (plan_ != nullptr) fftwf_destroy_plan(static_cast<fftwf_plan>(plan_));
  if (frame_ != nullptr) fftwf_free(frame_);
  if (spectra_ != nullptr) fftwf_free(spectra_);
  if (scratch_ != nullptr) fftwf_free(scratch_);
  plan_ = nullptr;
  frame_ = nullptr;
  spectra_ = nullptr;
  scratch_ = nullptr;
}

void WolaAnalysis::configure(int channels, int hop, int max_shift) {
  if (channels <= 0 || hop <= 0) throw std::invalid_argument("wola analysis: channels and hop must be positive");
  if (max_shift < 0 || max_shift > hop) throw std::invalid_argument("wola analysis: max_shift must be in [0, hop]");
  release();
  channels_ = channels;
  hop_ = hop;
  const int L = 2 * hop;
  bins_ = hop + 1;
  max_shift_ = max_shift;
  window_ = sqrt_hann(L);
  history_.assign(static_cast<size_t>(channels) * static_cast<size_t>(max_shift + L), 0.0f);
  shifts_.assign(static_cast<size_t>(channels), 0);
  frame_ = static_cast<float*>(fftwf_malloc(sizeof(float) * static_cast<size_t>(L)));
  spectra_ = static_cast<std::complex<float>*>(
      fftwf_malloc(sizeof(fftwf_complex) * static_cast<size_t>(channels) * static_cast<size_t>(bins_)));
  scratch_ = static_cast<std::complex<float>*>(fftwf_malloc(sizeof(fftwf_complex) * static_cast<size_t>(bins_)));
  if (frame_ == nullptr || spectra_ == nullptr || scratch_ == nullptr) throw std::bad_alloc();
  // FFTW_ESTIMATE: the plan (and so every output bit) does not depend on timing measurements,
  // which keeps offline runs bit-identical.
  {
    const std::lock_guard<std::mutex> planner(masa::dsp::fftw_planner_mutex());
    plan_ = fftwf_plan_dft_r2c_1d(L, frame_, reinterpret_cast<fftwf_complex*>(scratch_), FFTW_ESTIMATE);
  }
  if (plan_ == nullptr) throw std::runtime_error("wola analysis: FFTW could not plan");
  reset();
}

void WolaAnalysis::reset() {
  std::fill(history_.begin(), history_.end(), 0.0f);
  std::fill(spectra_, spectra_ + static_cast<size_t>(channels_) * static_cast<size_t>(bins_), std::complex<float>{});
}

void WolaAnalysis::set_shifts(std::span<const int> shifts) {
  for (int c = 0; c < channels_ && static_cast<size_t>(c) < shifts.size(); ++c) {
    shifts_[static_cast<size_t>(c)] = std::clamp(shifts[static_cast<size_t>(c)], -max_shift_, max_shift_);
  }
}

void WolaAnalysis::push(std::span<const float* const> channels) {
  const int N = hop_;
  const int L = 2 * hop_;
  const int D = max_shift_;
  const size_t stride = static_cast<size_t>(D + L);
  for (int c = 0; c < channels_; ++c) {
    // buf[D + n] is sample n of the frame [previous hop | current hop], n in [-D, L).
    float* buf = history_.data() + static_cast<size_t>(c) * stride;
    std::copy(buf + N, buf + D + L, buf);
    std::copy_n(channels[static_cast<size_t>(c)], N, buf + D + N);
    const float* x = buf + D;
    const int s = shifts_[static_cast<size_t>(c)];
    if (s == 0) {
      for (int n = 0; n < L; ++n) frame_[n] = x[n] * window_[static_cast<size_t>(n)];
    } else if (s < 0) {
      // Samples n in [s, L + s): n < 0 wraps to the end of the frame.
      for (int n = s; n < 0; ++n) frame_[L + n] = x[n] * window_[static_cast<size_t>(n - s)];
      for (int n = 0; n < L + s; ++n) frame_[n] = x[n] * window_[static_cast<size_t>(n - s)];
    } else {
      // Samples n in [s, L + s): those at n >= L are not there yet (the window is cut).
      for (int n = 0; n < s; ++n) frame_[n] = 0.0f;
      for (int n = s; n < L; ++n) frame_[n] = x[n] * window_[static_cast<size_t>(n - s)];
    }
    // Transform into the aligned scratch the plan was made for (a channel's slot in spectra_ is
    // not SIMD-aligned: 1025 bins), then copy.
    fftwf_execute(static_cast<fftwf_plan>(plan_));
    std::copy_n(scratch_, bins_, spectra_ + static_cast<size_t>(c) * static_cast<size_t>(bins_));
  }
}

WolaSynthesis::~WolaSynthesis() { release(); }

void WolaSynthesis::release() {
  const std::lock_guard<std::mutex> planner(masa::dsp::fftw_planner_mutex());
  if (plan_ != nullptr) fftwf_destroy_plan(static_cast<fftwf_plan>(plan_));
  if (frame_ != nullptr) fftwf_free(frame_);
  if (spectrum_ != nullptr) fftwf_free(spectrum_);
  plan_ = nullptr;
  frame_ = nullptr;
  spectrum_ = nullptr;
}

void WolaSynthesis::configure(int hop) {
  if (hop <= 0) throw std::invalid_argument("wola synthesis: hop must be positive");
  release();
  hop_ = hop;
  const int L = 2 * hop;
  bins_ = hop + 1;
  window_ = sqrt_hann(L);
  for (float& w : window_) w /= static_cast<float>(L);
  tail_.assign(static_cast<size_t>(hop), 0.0f);
  frame_ = static_cast<float*>(fftwf_malloc(sizeof(float) * static_cast<size_t>(L)));
  spectrum_ = static_cast<std::complex<float>*>(fftwf_malloc(sizeof(fftwf_complex) * static_cast<size_t>(bins_)));
  if (frame_ == nullptr || spectrum_ == nullptr) throw std::bad_alloc();
  {
    const std::lock_guard<std::mutex> planner(masa::dsp::fftw_planner_mutex());
    plan_ = fftwf_plan_dft_c2r_1d(L, reinterpret_cast<fftwf_complex*>(spectrum_), frame_, FFTW_ESTIMATE);
  }
  if (plan_ == nullptr) throw std::runtime_error("wola synthesis: FFTW could not plan");
  reset();
}

void WolaSynthesis::reset() {
  std::fill(tail_.begin(), tail_.end(), 0.0f);
  std::fill(spectrum_, spectrum_ + bins_, std::complex<float>{});
}

void WolaSynthesis::emit(std::span<float> out) {
  const size_t N = static_cast<size_t>(hop_);
  // c2r overwrites its input; the spectrum is refilled every hop anyway.
  fftwf_execute(static_cast<fftwf_plan>(plan_));
  for (size_t n = 0; n < N; ++n) out[n] = tail_[n] + frame_[n] * window_[n];
  for (size_t n = 0; n < N; ++n) tail_[n] = frame_[N + n] * window_[N + n];
}

}  // namespace masa::beamforming
