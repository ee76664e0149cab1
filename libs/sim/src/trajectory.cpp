#include "masa/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::sim {

double azimuth_at(const std::vector<AzimuthKnot>& k, double t) {
  if (k.empty()) return 0.0;
  if (t <= k.front().t) return k.front().deg;
  if (t >= k.back().t) return k.back().deg;
  for (size_t i = 1; i < k.size(); ++i) {
    if (t <= k[i].t) {
      const double span = k[i].t - k[i - 1].t;
      const double u = span > 0 ? (t - k[i - 1].t) / span : 1.0;
      return k[i - 1].deg + u * (k[i].deg - k[i - 1].deg);
    }
  }
  return k.back().deg;
}

bool is_moving(const std::vector<AzimuthKnot>& k) {
  for (size_t i = 1; i < k.size(); ++i)
    if (k[i].deg != k[0].deg) return true;
  return false;
}

std::vector<AzimuthKnot> truth_knots(const std::vector<AzimuthKnot>& k, double duration) {
  std::vector<AzimuthKnot> pts;
  // Every knot inside (0, duration), plus both ends.
  pts.push_back({0.0, azimuth_at(k, 0.0)});
  for (const auto& p : k)
    if (p.t > 0.0 && p.t < duration) pts.push_back({p.t, p.deg});
  pts.push_back({duration, azimuth_at(k, duration)});
  std::vector<AzimuthKnot> out;
  out.push_back({pts[0].t, wrap180(pts[0].deg)});
  for (size_t i = 1; i < pts.size(); ++i) {
    const double d = pts[i].deg - pts[i - 1].deg;
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(d) / 90.0)));
    for (int j = 1; j <= pieces; ++j) {
      const double u = static_cast<double>(j) / pieces;
      out.push_back({pts[i - 1].t + u * (pts[i].t - pts[i - 1].t), wrap180(pts[i - 1].deg + u * d)});
    }
  }
  return out;
}

}  // namespace masa::sim
