#include "masa/beamforming/wola.hpp"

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

void WolaAnalysis::configure(int channels, int hop, int max_shift) {
  if (channels <= 0 || hop <= 0) throw std::invalid_argument("wola analysis: channels and hop must be positive");
  if (max_shift < 0 || max_shift > hop) throw std::invalid_argument("wola analysis: max_shift must be in [0, hop]");
  channels_ = channels;
  hop_ = hop;
  const int L = 2 * hop;
  bins_ = hop + 1;
  max_shift_ = max_shift;
  window_ = sqrt_hann(L);
  history_.assign(static_cast<size_t>(channels) * static_cast<size_t>(max_shift + L), 0.0f);
  shifts_.assign(static_cast<size_t>(channels), 0);
  spectra_.assign(static_cast<size_t>(channels) * static_cast<size_t>(bins_), {});
  fft_ = std::make_unique<dsp::RealFft>(static_cast<size_t>(L));
  reset();
}

void WolaAnalysis::reset() {
  std::fill(history_.begin(), history_.end(), 0.0f);
  std::fill(spectra_.begin(), spectra_.end(), std::complex<float>{});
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
  float* frame = fft_->time();
  for (int c = 0; c < channels_; ++c) {
    // buf[D + n] is sample n of the frame [previous hop | current hop], n in [-D, L).
    float* buf = history_.data() + static_cast<size_t>(c) * stride;
    std::copy(buf + N, buf + D + L, buf);
    std::copy_n(channels[static_cast<size_t>(c)], N, buf + D + N);
    const float* x = buf + D;
    const int s = shifts_[static_cast<size_t>(c)];
    if (s == 0) {
      for (int n = 0; n < L; ++n) frame[n] = x[n] * window_[static_cast<size_t>(n)];
    } else if (s < 0) {
      // Samples n in [s, L + s): n < 0 wraps to the end of the frame.
      for (int n = s; n < 0; ++n) frame[L + n] = x[n] * window_[static_cast<size_t>(n - s)];
      for (int n = 0; n < L + s; ++n) frame[n] = x[n] * window_[static_cast<size_t>(n - s)];
    } else {
      // Samples n in [s, L + s): those at n >= L are not there yet (the window is cut).
      for (int n = 0; n < s; ++n) frame[n] = 0.0f;
      for (int n = s; n < L; ++n) frame[n] = x[n] * window_[static_cast<size_t>(n - s)];
    }
    // Transform in the FFT's own aligned buffers (a channel's slot in spectra_ is not
    // SIMD-aligned: 1025 bins), then copy.
    fft_->forward();
    std::copy_n(fft_->freq(), bins_, spectra_.begin() + static_cast<ptrdiff_t>(c) * bins_);
  }
}

void WolaSynthesis::configure(int hop) {
  if (hop <= 0) throw std::invalid_argument("wola synthesis: hop must be positive");
  hop_ = hop;
  const int L = 2 * hop;
  bins_ = hop + 1;
  window_ = sqrt_hann(L);
  for (float& w : window_) w /= static_cast<float>(L);
  tail_.assign(static_cast<size_t>(hop), 0.0f);
  fft_ = std::make_unique<dsp::RealFft>(static_cast<size_t>(L));
  reset();
}

void WolaSynthesis::reset() {
  std::fill(tail_.begin(), tail_.end(), 0.0f);
  std::fill(fft_->freq(), fft_->freq() + bins_, std::complex<float>{});
}

void WolaSynthesis::emit(std::span<float> out) {
  const size_t N = static_cast<size_t>(hop_);
  // c2r overwrites its input; the spectrum is refilled every hop anyway.
  fft_->inverse();
  const float* frame = fft_->time();
  for (size_t n = 0; n < N; ++n) out[n] = tail_[n] + frame[n] * window_[n];
  for (size_t n = 0; n < N; ++n) tail_[n] = frame[N + n] * window_[N + n];
}

}  // namespace masa::beamforming
