#include "masa/localization/pair_lags_to_doa.hpp"

#include <algorithm>
#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::localization {

void PairLagsToDoa::configure(std::vector<MicPair> pairs, const NearFieldParams& near) {
  pairs_ = std::move(pairs);
  near_ = near;
  lag_.assign(pairs_.size(), 0.0);
  cosine_.assign(pairs_.size(), 0.0);
  cand_.assign(2 * pairs_.size(), 0.0);
  weight_.assign(pairs_.size(), 0.0);
  for (size_t p = 0; p < pairs_.size(); ++p) weight_[p] = pairs_[p].max_lag * pairs_[p].max_lag;
}

CoherentDoa PairLagsToDoa::operator()(std::span<const PairLag> lags, double threshold_deg) {
  const size_t n = std::min(lags.size(), pairs_.size());
  for (size_t p = 0; p < n; ++p) {
    cosine_[p] = lag_to_cosine(pairs_[p], lags[p].lag);
    lag_[p] = lags[p].lag;
    lag_to_azimuths(pairs_[p], lags[p].lag, &cand_[2 * p]);
  }
  return solve(threshold_deg);
}

CoherentDoa PairLagsToDoa::from_lags(std::span<const double> lags, double threshold_deg) {
  const size_t n = std::min(lags.size(), pairs_.size());
  for (size_t p = 0; p < n; ++p) {
    cosine_[p] = lag_to_cosine(pairs_[p], lags[p]);
    lag_[p] = lags[p];
    lag_to_azimuths(pairs_[p], lags[p], &cand_[2 * p]);
  }
  return solve(threshold_deg);
}

CoherentDoa PairLagsToDoa::solve(double threshold_deg) {
  CoherentDoa best;
  const size_t np = pairs_.size();
  if (np < 2) return best;
  double best_worst = 1e9;
  double best_theta = 0.0;
  for (size_t anchor = 0; anchor < 2 * np; ++anchor) {
    // Starting point: circular mean of each pair's candidate nearest the anchor.
    const double a = cand_[anchor];
    double s = 0.0, c = 0.0;
    for (size_t p = 0; p < np; ++p) {
      const double c0 = cand_[2 * p], c1 = cand_[2 * p + 1];
      const double pick = angular_distance(c0, a) <= angular_distance(c1, a) ? c0 : c1;
      s += std::sin(deg_to_rad(pick));
      c += std::cos(deg_to_rad(pick));
    }
    double theta = std::atan2(s, c);
    // Gauss-Newton on r_p = cos_meas - cos(theta - psi_p); dr/dtheta = sin(theta - psi_p).
    for (int it = 0; it < 6; ++it) {
      double jr = 0.0, jj = 0.0;
      for (size_t p = 0; p < np; ++p) {
        const double u = theta - deg_to_rad(pairs_[p].baseline_deg);
        const double r = cosine_[p] - std::cos(u);
        const double j = std::sin(u);
        jr += weight_[p] * j * r;
        jj += weight_[p] * j * j;
      }
      if (jj <= 1e-12) break;
      const double step = std::clamp(-jr / jj, -0.35, 0.35);
      theta += step;
      if (std::abs(step) < 1e-7) break;
    }
    // Each pair's delay error as the pair-angle error it implies at the fitted direction; the
    // sensitivity is floored at that of 30° from end-fire.
    double worst = 0.0;
    for (size_t p = 0; p < np; ++p) {
      const double u = theta - deg_to_rad(pairs_[p].baseline_deg);
      const double e = std::asin(std::min(1.0, std::abs(cosine_[p] - std::cos(u))));
      worst = std::max(worst, e / std::max(std::abs(std::sin(u)), 0.5));
    }
    if (worst < best_worst) {
      best_worst = worst;
      best_theta = theta;
    }
  }
  best.azimuth_deg = wrap180(rad_to_deg(best_theta));
  best.far_field_deg = best.azimuth_deg;
  best.worst_deg = rad_to_deg(best_worst);
  best.valid = best.worst_deg <= threshold_deg;
  if (best.valid && near_.enabled) refine_near_field(best);
  return best;
}

void PairLagsToDoa::refine_near_field(CoherentDoa& doa) const {
  const size_t np = pairs_.size();
  const double rho0 = 1.0 / near_.prior_range_m;
  const double rho_max = 1.0 / near_.min_range_m;
  const double w_prior = (near_.lag_sigma * near_.lag_sigma) / (near_.prior_rho_sigma * near_.prior_rho_sigma);
  double theta = deg_to_rad(doa.azimuth_deg), rho = rho0;
  constexpr double h = 1e-5;
  for (int it = 0; it < 8; ++it) {
    // Normal equations of sum_p (lag_p - f_p)^2 + w_prior (rho - rho0)^2.
    double a11 = 0, a12 = 0, a22 = w_prior, b1 = 0, b2 = -w_prior * (rho - rho0);
    for (size_t p = 0; p < np; ++p) {
      const double f = source_to_lag(pairs_[p], theta, rho);
      const double jt = (source_to_lag(pairs_[p], theta + h, rho) - f) / h;
      const double jr = (source_to_lag(pairs_[p], theta, rho + h) - f) / h;
      const double r = lag_[p] - f;
      a11 += jt * jt;
      a12 += jt * jr;
      a22 += jr * jr;
      b1 += jt * r;
      b2 += jr * r;
    }
    const double det = a11 * a22 - a12 * a12;
    if (!(std::abs(det) > 1e-12)) return;
    const double dt = std::clamp((a22 * b1 - a12 * b2) / det, -0.2, 0.2);
    const double dr = (a11 * b2 - a12 * b1) / det;
    theta += dt;
    rho = std::clamp(rho + dr, 0.0, rho_max);
    if (std::abs(dt) < 1e-7 && std::abs(dr) < 1e-6) break;
  }
  doa.azimuth_deg = wrap180(rad_to_deg(theta));
  doa.range_m = rho > 1e-9 ? 1.0 / rho : 0.0;
}

}  // namespace masa::localization
