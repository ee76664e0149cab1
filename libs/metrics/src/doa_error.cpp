#include "masa/metrics/doa_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "masa/core/angles.hpp"

namespace masa::metrics {

double truth_azimuth_at(std::span<const TimedAngle> knots, double t) {
  if (knots.empty()) throw MetricError("DOA error: the truth has no azimuth knots");
  if (t <= knots.front().t) return wrap180(knots.front().deg);
  if (t >= knots.back().t) return wrap180(knots.back().deg);
  const auto it = std::upper_bound(knots.begin(), knots.end(), t, [](double v, const TimedAngle& k) { return v < k.t; });
  const TimedAngle& b = *it;
  const TimedAngle& a = *(it - 1);
  if (b.t <= a.t) return wrap180(b.deg);
  const double f = (t - a.t) / (b.t - a.t);
  // Along the shorter arc, so a path through ±180° does not swing through 0°.
  return wrap180(a.deg + f * angular_difference(b.deg, a.deg));
}

DoaErrorResult doa_error(std::span<const TimedAngle> estimates, std::span<const TimedAngle> truth, const DoaErrorParams& p) {
  if (truth.empty()) throw MetricError("DOA error: the truth has no azimuth knots");
  if (!(p.t1 > p.t0) || !std::isfinite(p.t0) || !std::isfinite(p.t1))
    throw MetricError("DOA error: the window must have t1 > t0, got [" + std::to_string(p.t0) + ", " + std::to_string(p.t1) + "]");
  if (!(p.step_s > 0.0)) throw MetricError("DOA error: the grid step must be positive");
  for (size_t i = 1; i < truth.size(); ++i)
    if (truth[i].t < truth[i - 1].t) throw MetricError("DOA error: truth knots must be in time order (knot " + std::to_string(i) + ")");
  for (size_t i = 1; i < estimates.size(); ++i)
    if (estimates[i].t < estimates[i - 1].t)
      throw MetricError("DOA error: estimates must be in time order (message " + std::to_string(i) + ")");

  const auto grid = static_cast<long long>(std::ceil((p.t1 - p.t0) / p.step_s - 1e-9));
  std::vector<double> errors;
  errors.reserve(static_cast<size_t>(grid));
  long long within = 0;
  size_t next = 0;  // first message later than the grid time
  for (long long k = 0; k < grid; ++k) {
    const double t = p.t0 + (static_cast<double>(k) + 0.5) * p.step_s;
    if (t >= p.t1) break;
    while (next < estimates.size() && estimates[next].t <= t) ++next;
    if (next == 0) continue;  // nothing published yet
    const double e = angular_distance(estimates[next - 1].deg, truth_azimuth_at(truth, t));
    errors.push_back(e);
    if (e <= p.within_deg) ++within;
  }
  DoaErrorResult r;
  r.points = static_cast<int>(errors.size());
  r.coverage = grid > 0 ? static_cast<double>(errors.size()) / static_cast<double>(grid) : 0.0;
  r.within_share = grid > 0 ? static_cast<double>(within) / static_cast<double>(grid) : 0.0;
  if (errors.empty()) {
    r.mean_abs_deg = r.median_abs_deg = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double sum = 0.0;
  for (double e : errors) sum += e;
  r.mean_abs_deg = sum / static_cast<double>(errors.size());
  const size_t mid = errors.size() / 2;
  std::nth_element(errors.begin(), errors.begin() + static_cast<long>(mid), errors.end());
  const double upper = errors[mid];
  if (errors.size() % 2 == 1) {
    r.median_abs_deg = upper;
  } else {
    const double lower = *std::max_element(errors.begin(), errors.begin() + static_cast<long>(mid));
    r.median_abs_deg = 0.5 * (lower + upper);
  }
  return r;
}

}  // namespace masa::metrics
