#include "masa/doa_optimization/merge_statistics.hpp"

#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::doaopt {

void sigmoid_weights(std::span<double> w) {
  const double half = static_cast<double>(w.size()) / 2.0;
  for (size_t i = 0; i < w.size(); ++i) w[i] = 1.0 / (1.0 + std::exp(-(static_cast<double>(i + 1) - half)));
}

double detrended_weighted_std(std::span<const double> x_deg, std::span<const double> w, std::span<double> scratch) {
  const size_t n = x_deg.size();
  if (n < 2 || w.size() < n || scratch.size() < n) return 0.0;
  // Unwrap around the first entry, then fit y = a + b·i by least squares.
  double mean_i = 0.0, mean_y = 0.0;
  for (size_t i = 0; i < n; ++i) {
    scratch[i] = x_deg[0] + angular_difference(x_deg[i], x_deg[0]);
    mean_i += static_cast<double>(i);
    mean_y += scratch[i];
  }
  mean_i /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double di = static_cast<double>(i) - mean_i;
    sxy += di * (scratch[i] - mean_y);
    sxx += di * di;
  }
  const double slope = sxy / sxx;  // sxx > 0 for n >= 2
  double mean_r = 0.0;
  for (size_t i = 0; i < n; ++i) {
    scratch[i] -= mean_y + slope * (static_cast<double>(i) - mean_i);
    mean_r += scratch[i];
  }
  mean_r /= static_cast<double>(n);
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) s += (scratch[i] - mean_r) * (scratch[i] * w[i] - mean_r);
  s /= static_cast<double>(n - 1);
  // Rounding can leave a tiny negative sum when the residuals are ~0.
  return s > 0.0 ? std::sqrt(s) : 0.0;
}

double sample_std(std::span<const double> x_deg) {
  const size_t n = x_deg.size();
  if (n < 2) return 0.0;
  double mean = 0.0;
  for (double x : x_deg) mean += angular_difference(x, x_deg[0]);
  mean /= static_cast<double>(n);
  double s = 0.0;
  for (double x : x_deg) {
    const double d = angular_difference(x, x_deg[0]) - mean;
    s += d * d;
  }
  return std::sqrt(s / static_cast<double>(n - 1));
}

double merge_weight(double sigma_hist, double sigma_est) {
  if (sigma_hist <= 0.0 && sigma_est <= 0.0) return 0.0;
  return std::atan2(sigma_hist, sigma_est) / (kPi / 2.0);
}

}  // namespace masa::doaopt
