#pragma once
// Integer-factor decimation of a whole buffer by a linear-phase windowed-sinc low-pass:
// y[n] = Σ_{|k| ≤ L} h[k]·x[M·n − k], x zero outside the buffer, so y[n] is aligned with x[M·n]
// (no delay). For short signals converted many times from a clean state (onlinesqa_brute's
// candidate beams): libsoxr's converter is the project's resampler, but clearing its state
// allocates (soxr_clear), and a window handled whole needs no state at all.
#include <span>
#include <vector>

namespace masa::dsp {

struct FirDecimatorParams {
  int factor = 3;
  int half_length = 48;   // L: 2L + 1 taps
  double cutoff = 0.45;   // passband edge as a share of the output's Nyquist frequency
};

class FirDecimator {
 public:
  // Throws std::invalid_argument naming the parameter. Allocates the taps.
  void configure(const FirDecimatorParams& p);
  // out.size() = ceil(in.size() / factor) outputs. No allocation.
  void process(std::span<const float> in, std::span<float> out) const;
  size_t output_length(size_t input_length) const;
  const std::vector<float>& taps() const { return taps_; }  // h[−L … L]

 private:
  FirDecimatorParams p_;
  std::vector<float> taps_;
};

}  // namespace masa::dsp
