#pragma once
// The denoiser's fixed half-band sinc resampler (zeros = 56): a 112-tap windowed sinc that
// interpolates the half-sample points (upsample2) or low-passes before decimation (downsample2).
// Data is frame-interleaved with `channels` values per frame; x is zero outside [0, frames).
#include <array>

namespace masa::enhancement {

inline constexpr int kSincZeros = 56;
inline constexpr int kSincTaps = 2 * kSincZeros;  // 112

// kernel[k] = sinc(π(k − 55.5)) · hann225[2k + 1].
const std::array<float, kSincTaps>& sinc_kernel();

// frames → 2·frames: y[2n] = x[n], y[2n+1] = Σ_k kernel[k]·x[n + k − 55].
void upsample2(const float* x, int frames, int channels, float* y);
// frames → ceil(frames / 2): y[n] = ½(x[2n] + Σ_k kernel[k]·x[2(n + k − 56) + 1]) (odd length: one zero appended).
void downsample2(const float* x, int frames, int channels, float* y);

}  // namespace masa::enhancement
