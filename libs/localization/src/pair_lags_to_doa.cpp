#include "masa/localization/pair_lags_to_doa.hpp"

#include <algorithm>
#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::localization {

void PairLagsToDoa::configure(std::vector<MicPair> pairs) {
  pairs_ = std::move(pairs);
  cosine_.assign(pairs_.size(), 0.0);
  cand_.assign(2 * pairs_.size(), 0.0);
  weight_.assign(pairs_.size(), 0.0);
  for (size_t p = 0; p < pairs_.size(); ++p) weight_[p] = pairs_[p].max_lag * pairs_[p].max_lag;
}

CoherentDoa PairLagsToDoa::operator()(std::span<const PairLag> lags, double threshold_deg) {
  const size_t n = std::min(lags.size(), pairs_.size());
  for (size_t p = 0; p < n; ++p) {
    cosine_[p] = lag_to_cosine(pairs_[p], lags[p].lag);
    lag_to_azimuths(pairs_[p], lags[p].lag, &cand_[2 * p]);
  }
  return solve(threshold_deg);
}

CoherentDoa PairLagsToDoa::from_lags(std::span<const double> lags, double threshold_deg) {
  const size_t n = std::min(lags.size(), pairs_.size());
  for (size_t p = 0; p < n; ++p) {
    cosine_[p] = lag_to_cosine(pairs_[p], lags[p]);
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
    double worst = 0.0;
    for (size_t p = 0; p < np; ++p) {
      worst = std::max(worst, std::abs(cosine_[p] - std::cos(theta - deg_to_rad(pairs_[p].baseline_deg))));
    }
    if (worst < best_worst) {
      best_worst = worst;
      best_theta = theta;
    }
  }
  best.azimuth_deg = wrap180(rad_to_deg(best_theta));
  best.worst_deg = rad_to_deg(std::asin(std::min(best_worst, 1.0)));
  best.valid = best.worst_deg <= threshold_deg;
  return best;
}

}  // namespace masa::localization
