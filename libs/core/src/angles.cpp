#include "masa/core/angles.hpp"

#include <cmath>

namespace masa {

double wrap180(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w > 180.0) w -= 360.0;
  if (w <= -180.0) w += 360.0;
  return w;
}

double angular_difference(double a_deg, double b_deg) { return wrap180(a_deg - b_deg); }

double angular_distance(double a_deg, double b_deg) { return std::abs(angular_difference(a_deg, b_deg)); }

double circular_mean(std::span<const double> deg) {
  double s = 0.0, c = 0.0;
  for (double d : deg) {
    s += std::sin(deg_to_rad(d));
    c += std::cos(deg_to_rad(d));
  }
  if (s == 0.0 && c == 0.0) return 0.0;
  return wrap180(rad_to_deg(std::atan2(s, c)));
}

double circular_mean(std::span<const double> deg, std::span<const double> weights) {
  double s = 0.0, c = 0.0;
  const size_t n = deg.size() < weights.size() ? deg.size() : weights.size();
  for (size_t i = 0; i < n; ++i) {
    s += weights[i] * std::sin(deg_to_rad(deg[i]));
    c += weights[i] * std::cos(deg_to_rad(deg[i]));
  }
  if (s == 0.0 && c == 0.0) return 0.0;
  return wrap180(rad_to_deg(std::atan2(s, c)));
}

}  // namespace masa
