#include "masa/localization/pair_lags_to_doa.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "masa/core/angles.hpp"

namespace masa::localization {

std::optional<std::string> validate(const DoaFitParams& p) {
  if (!(p.range_m >= 0.3 && p.range_m <= 100.0)) return "range must be in [0.3, 100] m";
  if (!(p.max_elevation_deg >= 0.0 && p.max_elevation_deg <= 80.0)) return "max_elevation must be in [0, 80] degrees";
  return std::nullopt;
}

void PairLagsToDoa::configure(std::vector<MicPair> pairs, const DoaFitParams& params) {
  if (auto err = validate(params)) throw std::invalid_argument(*err);
  // The normal matrix of lag_p = g_p . v, g_p = (b - a) in samples.
  double xx = 0.0, xy = 0.0, yy = 0.0;
  gx_.clear();
  gy_.clear();
  for (const auto& p : pairs) {
    const double s = p.max_lag / p.distance_m, gx = (p.bx - p.ax) * s, gy = (p.by - p.ay) * s;
    gx_.push_back(gx);
    gy_.push_back(gy);
    xx += gx * gx;
    xy += gx * gy;
    yy += gy * gy;
  }
  const double det = xx * yy - xy * xy;
  if (pairs.size() < 2 || !(det > 1e-9 * (xx + yy) * (xx + yy))) {
    throw std::invalid_argument("the mic pairs' baselines are (nearly) parallel: no azimuth can be fitted");
  }
  inv_[0] = yy / det;
  inv_[1] = -xy / det;
  inv_[2] = xx / det;
  pairs_ = std::move(pairs);
  params_ = params;
  lag_.assign(pairs_.size(), 0.0);
  min_horizontal_ = std::cos(deg_to_rad(params.max_elevation_deg));
  rho_ = params.near_field ? 1.0 / params.range_m : 0.0;
}

CoherentDoa PairLagsToDoa::operator()(std::span<const PairLag> lags, double threshold_deg) {
  const size_t n = std::min(lags.size(), pairs_.size());
  for (size_t p = 0; p < n; ++p) lag_[p] = lags[p].lag;
  return solve(threshold_deg);
}

CoherentDoa PairLagsToDoa::from_lags(std::span<const double> lags, double threshold_deg) {
  const size_t n = std::min(lags.size(), pairs_.size());
  for (size_t p = 0; p < n; ++p) lag_[p] = lags[p];
  return solve(threshold_deg);
}

CoherentDoa PairLagsToDoa::solve(double threshold_deg) {
  CoherentDoa out;
  if (pairs_.size() < 2) return out;
  // Far field: v by linear least squares.
  double bx = 0.0, by = 0.0;
  for (size_t p = 0; p < pairs_.size(); ++p) {
    bx += gx_[p] * lag_[p];
    by += gy_[p] * lag_[p];
  }
  const double vx = inv_[0] * bx + inv_[1] * by, vy = inv_[1] * bx + inv_[2] * by;
  double theta = std::atan2(vy, vx);
  double w = std::clamp(std::hypot(vx, vy), min_horizontal_, 1.0);
  out.far_field_deg = wrap180(rad_to_deg(theta));

  // Gauss-Newton on (theta, w) for the assumed range (and for a clamped w in the far field,
  // where the least-squares direction need not be the best one at that length).
  constexpr double h = 1e-6;
  for (int it = 0; it < 8; ++it) {
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (size_t p = 0; p < pairs_.size(); ++p) {
      const double f = source_to_lag(pairs_[p], theta, w, rho_);
      const double jt = (source_to_lag(pairs_[p], theta + h, w, rho_) - f) / h;
      const double jw = (source_to_lag(pairs_[p], theta, w - h, rho_) - f) / -h;
      const double r = lag_[p] - f;
      a11 += jt * jt;
      a12 += jt * jw;
      a22 += jw * jw;
      b1 += jt * r;
      b2 += jw * r;
    }
    double dt = 0.0, dw = 0.0;
    const double det = a11 * a22 - a12 * a12;
    if (std::abs(det) > 1e-12 * (a11 + a22) * (a11 + a22)) {
      dt = (a22 * b1 - a12 * b2) / det;
      dw = (a11 * b2 - a12 * b1) / det;
    }
    // At a bound, w stays there if the step would leave the interval: theta alone then.
    if ((w >= 1.0 && dw > 0.0) || (w <= min_horizontal_ && dw < 0.0) || det == 0.0) {
      dw = 0.0;
      dt = a11 > 1e-12 ? b1 / a11 : 0.0;
    }
    dt = std::clamp(dt, -0.2, 0.2);
    theta += dt;
    w = std::clamp(w + dw, min_horizontal_, 1.0);
    if (std::abs(dt) < 1e-9 && std::abs(dw) < 1e-9) break;
  }

  double worst = 0.0;
  for (size_t p = 0; p < pairs_.size(); ++p) {
    const MicPair& q = pairs_[p];
    const double r = std::abs(lag_[p] - source_to_lag(q, theta, w, rho_)) / q.max_lag;
    const double u = theta - deg_to_rad(q.baseline_deg);
    worst = std::max(worst, std::asin(std::min(1.0, r)) / std::max(w * std::abs(std::sin(u)), 0.5));
  }
  out.azimuth_deg = wrap180(rad_to_deg(theta));
  out.elevation_deg = rad_to_deg(std::acos(std::min(1.0, w)));
  out.worst_deg = rad_to_deg(worst);
  out.valid = out.worst_deg <= threshold_deg;
  return out;
}

}  // namespace masa::localization
