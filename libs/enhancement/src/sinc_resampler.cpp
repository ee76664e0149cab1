#include "masa/enhancement/sinc_resampler.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

namespace masa::enhancement {

const std::array<float, kSincTaps>& sinc_kernel() {
  static const std::array<float, kSincTaps> k = [] {
    std::array<float, kSincTaps> r{};
    const int n = 4 * kSincZeros + 1;  // symmetric Hann of 225 points; its odd samples
    for (int i = 0; i < kSincTaps; ++i) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * (2 * i + 1) / (n - 1));
      const double t = std::numbers::pi * (i - (kSincZeros - 0.5));
      r[static_cast<size_t>(i)] = static_cast<float>((t == 0.0 ? 1.0 : std::sin(t) / t) * w);
    }
    return r;
  }();
  return k;
}

namespace {
// Σ_k kernel[k] · x[(j0 + k)·step + c] over the taps whose index lies in [0, len).
inline float correlate(const float* x, int len, int j0, int step) {
  const auto& k = sinc_kernel();
  int kb = j0 < 0 ? -j0 : 0;
  int ke = len - j0 < kSincTaps ? len - j0 : kSincTaps;
  float s = 0.0f;
  for (int i = kb; i < ke; ++i) s += k[static_cast<size_t>(i)] * x[static_cast<size_t>(j0 + i) * step];
  return s;
}
}  // namespace

void upsample2(const float* x, int frames, int channels, float* y) {
  for (int c = 0; c < channels; ++c) {
    for (int n = 0; n < frames; ++n) {
      y[static_cast<size_t>(2 * n) * channels + c] = x[static_cast<size_t>(n) * channels + c];
      y[static_cast<size_t>(2 * n + 1) * channels + c] = correlate(x + c, frames, n - (kSincZeros - 1), channels);
    }
  }
}

void downsample2(const float* x, int frames, int channels, float* y) {
  const int half = (frames + 1) / 2;
  const int odd_count = frames / 2;  // the appended zero of an odd length is never read
  for (int c = 0; c < channels; ++c) {
    for (int n = 0; n < half; ++n) {
      const float even = x[static_cast<size_t>(2 * n) * channels + c];
      const float odd = correlate(x + static_cast<size_t>(channels) + c, odd_count, n - kSincZeros, 2 * channels);
      y[static_cast<size_t>(n) * channels + c] = 0.5f * (even + odd);
    }
  }
}

// ---------------------------------------------------------------- streams
// Both keep the last H inputs before each chunk (zeros before the signal, as the whole-signal
// functions read them) in front of it, so every window is one contiguous run of buf_.
namespace {
constexpr int kUpHistory = kSincTaps - 1;        // x[n − 55 .. n + 56]: 111 before the newest
constexpr int kDownHistory = 2 * kSincTaps - 2;  // x[2n − 111 .. 2n + 111]: 222 before the newest

void keep_tail(std::vector<float>& buf, int history, int n) {
  std::memmove(buf.data(), buf.data() + n, sizeof(float) * static_cast<size_t>(history));
}
}  // namespace

void Upsample2Stream::reserve(int max_chunk) {
  if (max_chunk < 1) throw std::invalid_argument("Upsample2Stream: max_chunk must be >= 1");
  buf_.assign(static_cast<size_t>(kUpHistory + max_chunk), 0.0f);
  reset();
}

void Upsample2Stream::reset() {
  std::fill(buf_.begin(), buf_.end(), 0.0f);
  received_ = 0;
}

int Upsample2Stream::process(const float* x, int n, float* y) {
  if (kUpHistory + n > static_cast<int>(buf_.size())) throw std::logic_error("Upsample2Stream: chunk larger than reserved");
  std::memcpy(buf_.data() + kUpHistory, x, sizeof(float) * static_cast<size_t>(n));
  const auto& k = sinc_kernel();
  int written = 0;
  for (int i = 0; i < n; ++i) {
    // buf_[kUpHistory + i] is x[m], m = received_ + i; it completes the window of n' = m − 56.
    if (received_ + i < kDelay) continue;
    const float* w = buf_.data() + i;  // x[n' − 55 .. n' + 56]
    float s = 0.0f;
    for (int t = 0; t < kSincTaps; ++t) s += k[static_cast<size_t>(t)] * w[t];
    y[written++] = w[kSincZeros - 1];  // x[n']
    y[written++] = s;
  }
  received_ += n;
  keep_tail(buf_, kUpHistory, n);
  return written;
}

void Downsample2Stream::reserve(int max_chunk) {
  if (max_chunk < 1) throw std::invalid_argument("Downsample2Stream: max_chunk must be >= 1");
  buf_.assign(static_cast<size_t>(kDownHistory + max_chunk), 0.0f);
  reset();
}

void Downsample2Stream::reset() {
  std::fill(buf_.begin(), buf_.end(), 0.0f);
  received_ = 0;
}

int Downsample2Stream::process(const float* x, int n, float* y) {
  if (kDownHistory + n > static_cast<int>(buf_.size()))
    throw std::logic_error("Downsample2Stream: chunk larger than reserved");
  std::memcpy(buf_.data() + kDownHistory, x, sizeof(float) * static_cast<size_t>(n));
  const auto& k = sinc_kernel();
  int written = 0;
  for (int i = 0; i < n; ++i) {
    // x[m], m = received_ + i, completes y[n'] when m = 2n' + 111.
    const long long m = received_ + i;
    if (m < kDelay || (m - kDelay) % 2 != 0) continue;
    const float* w = buf_.data() + i;  // x[2n' − 111 .. 2n' + 111]; its odd samples are w[0], w[2], …
    float s = 0.0f;
    for (int t = 0; t < kSincTaps; ++t) s += k[static_cast<size_t>(t)] * w[2 * t];
    y[written++] = 0.5f * (w[kDelay] + s);  // x[2n'] sits kDelay before the newest
  }
  received_ += n;
  keep_tail(buf_, kDownHistory, n);
  return written;
}

}  // namespace masa::enhancement
