#pragma once
// Scale-invariant SDR (Le Roux et al. 2019) with mean removal and no epsilon:
// alpha = <y, s> / <s, s> on zero-mean signals, SI-SDR = 10 log10(|alpha s|^2 / |y - alpha s|^2).
#include <span>

#include "masa/metrics/stoi.hpp"  // MetricError

namespace masa::metrics {

// Same length required; throws MetricError when the reference is constant (zero after mean
// removal). Returns +inf when the estimate is an exact scaled copy.
double si_sdr(std::span<const float> reference, std::span<const float> estimate);
double si_sdr(std::span<const double> reference, std::span<const double> estimate);

}  // namespace masa::metrics
