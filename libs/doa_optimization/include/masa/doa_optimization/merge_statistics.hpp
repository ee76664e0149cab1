#pragma once
// The variability measures of the paper's Algorithm 2 (merge_theta). Inputs are angles in
// degrees, oldest first; they are unwrapped around their first entry before any linear
// arithmetic, so a history straddling ±180° behaves like one near 0°.
#include <span>

namespace masa::doaopt {

// Sigmoid weights w[i] = 1 / (1 + exp(-((i + 1) - n/2))), i = 0 … n-1: the paper's
// [1 … N] − N/2 (the reference code uses [0 … N−1] − N/2). The newest entry weighs most.
void sigmoid_weights(std::span<double> w);

// σ_est_hist of Algorithm 2: the history is detrended by a least-squares line over its index,
// then σ = sqrt(Σ (x_i − x̄)(x_i·w_i − x̄) / (N − 1)) with x̄ the plain mean of the residuals,
// exactly as printed in the paper (x̄ is 0 after detrending, so this is sqrt(Σ w_i x_i² /(N−1))).
// `scratch` needs x.size() entries. Returns 0 for fewer than 2 entries; never negative.
double detrended_weighted_std(std::span<const double> x_deg, std::span<const double> w, std::span<double> scratch);

// σ_hist of Algorithm 2: the sample standard deviation (N − 1) of the unwrapped history.
double sample_std(std::span<const double> x_deg);

// w_est = atan(σ_hist / σ_est) / (π/2) in [0, 1] (atan2, so σ_est = 0 gives 1 and 0/0 gives 0).
double merge_weight(double sigma_hist, double sigma_est);

}  // namespace masa::doaopt
