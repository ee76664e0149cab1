#pragma once
// BSS-eval v3 SDR for one source, as mir_eval's bss_eval_sources computes it: the estimate may
// differ from the reference by a causal FIR filter of `filter_length` taps (lags 0…L-1); the
// filtered reference is the target, everything else is error. No mean removal, no scaling.
#include <span>

#include "masa/metrics/stoi.hpp"  // MetricError

namespace masa::metrics {

struct SdrResult {
  double sdr_db = 0.0;          // 10 log10(|s_target|^2 / |e|^2); +inf when e is exactly 0
  double target_energy = 0.0;   // |s_target|^2
  double error_energy = 0.0;    // |e|^2
  // "lu" (as mir_eval) or "eigen-pinv" when the reference's Gram matrix is numerically
  // singular (LU residual above 1e-10), where mir_eval's answer is rounding noise.
  const char* solver = "lu";
};

// reference and estimate must have the same length; neither may be all zero (mir_eval rejects
// that too). Double precision throughout (FFT correlations, LU solve of the Toeplitz system).
SdrResult bss_eval_sdr(std::span<const float> reference, std::span<const float> estimate, int filter_length = 512);
SdrResult bss_eval_sdr(std::span<const double> reference, std::span<const double> estimate, int filter_length = 512);

}  // namespace masa::metrics
