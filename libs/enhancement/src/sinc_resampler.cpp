#include "masa/enhancement/sinc_resampler.hpp"

#include <cmath>
#include <numbers>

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

}  // namespace masa::enhancement
