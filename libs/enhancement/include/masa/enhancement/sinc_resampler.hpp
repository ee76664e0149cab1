#pragma once
// The denoiser's fixed half-band sinc resampler (zeros = 56): a 112-tap windowed sinc that
// interpolates the half-sample points (upsample2) or low-passes before decimation (downsample2).
// Data is frame-interleaved with `channels` values per frame; x is zero outside [0, frames).
#include <array>
#include <vector>

namespace masa::enhancement {

inline constexpr int kSincZeros = 56;
inline constexpr int kSincTaps = 2 * kSincZeros;  // 112

// kernel[k] = sinc(π(k − 55.5)) · hann225[2k + 1].
const std::array<float, kSincTaps>& sinc_kernel();

// frames → 2·frames: y[2n] = x[n], y[2n+1] = Σ_k kernel[k]·x[n + k − 55].
void upsample2(const float* x, int frames, int channels, float* y);
// frames → ceil(frames / 2): y[n] = ½(x[2n] + Σ_k kernel[k]·x[2(n + k − 56) + 1]) (odd length: one zero appended).
void downsample2(const float* x, int frames, int channels, float* y);

// Mono upsample2 fed in chunks: y[2n], y[2n+1] are final once x[n + kSincZeros] has arrived, so
// the stream lags the input by kSincZeros input samples; outputs equal upsample2 over the whole
// signal except near its end (where upsample2 reads zeros and the stream waits for samples).
class Upsample2Stream {
 public:
  static constexpr int kDelay = kSincZeros;  // input samples
  void reserve(int max_chunk);
  void reset();
  int process(const float* x, int n, float* y);  // returns the outputs written (≤ 2n)

 private:
  std::vector<float> buf_;  // x[e − kSincTaps + 1 .. e) then this chunk (e: samples before it)
  long long received_ = 0;
};

// Mono downsample2 fed in chunks: y[n] is final once x[2n + 2·kSincZeros − 1] has arrived.
class Downsample2Stream {
 public:
  static constexpr int kDelay = 2 * kSincZeros - 1;  // input samples past 2n
  void reserve(int max_chunk);
  void reset();
  int process(const float* x, int n, float* y);  // returns the outputs written (≤ n/2 + 1)

 private:
  std::vector<float> buf_;
  long long received_ = 0;
};

}  // namespace masa::enhancement
