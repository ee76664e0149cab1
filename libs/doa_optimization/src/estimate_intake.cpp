#include "masa/doa_optimization/estimate_intake.hpp"

#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::doaopt {
namespace {

size_t usable(std::span<const float> doas, std::span<const float> confs) {
  return doas.size() < confs.size() ? doas.size() : confs.size();
}

bool finite_entry(std::span<const float> doas, std::span<const float> confs, size_t i) {
  return std::isfinite(doas[i]) && std::isfinite(confs[i]);
}

}  // namespace

IntakeResult pick_most_confident(std::span<const float> doas, std::span<const float> confs) {
  IntakeResult r;
  const size_t n = usable(doas, confs);
  int best = -1;
  for (size_t i = 0; i < n; ++i) {
    if (!finite_entry(doas, confs, i)) {
      ++r.non_finite;
      continue;
    }
    if (best < 0 || confs[i] > confs[static_cast<size_t>(best)]) best = static_cast<int>(i);
  }
  if (best >= 0) r.theta = wrap180(doas[static_cast<size_t>(best)]);
  return r;
}

IntakeResult pick_first_estimate(std::span<const float> doas, std::span<const float> confs, const IntakeParams& p) {
  IntakeResult r = pick_most_confident(doas, confs);
  if (r.theta && !(std::abs(*r.theta) < p.first_max_abs_deg)) r.theta.reset();
  return r;
}

IntakeResult pick_tracking_estimate(std::span<const float> doas, std::span<const float> confs, double current_deg,
                                    const IntakeParams& p) {
  IntakeResult r;
  const size_t n = usable(doas, confs);
  int nearest = -1;
  double nearest_dist = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!finite_entry(doas, confs, i)) {
      ++r.non_finite;
      continue;
    }
    const double d = angular_distance(doas[i], current_deg);
    if (nearest < 0 || d < nearest_dist) {
      nearest = static_cast<int>(i);
      nearest_dist = d;
    }
  }
  if (nearest >= 0 && nearest_dist < p.max_jump_deg && confs[static_cast<size_t>(nearest)] >= p.min_confidence) {
    r.theta = wrap180(doas[static_cast<size_t>(nearest)]);
  }
  return r;
}

}  // namespace masa::doaopt
