#pragma once
// Which θ_est of a soundloc message the optimizer takes (docs/design.md §12.2; the paper says nothing
// about it, so this follows the reference code, with circular distances).
#include <optional>
#include <span>

namespace masa::doaopt {

struct IntakeParams {
  double first_max_abs_deg = 60.0;  // the first DOA must lie in front: |θ| < 60°
  double max_jump_deg = 15.0;       // later ones within 15° of the current DOA …
  // … and with at least this confidence. The reference gates at 4, but our soundloc's confidence
  // is its cluster size and a cluster exists only with min_cluster_size (5) members, so that
  // gate could never reject: off by default (the check is upstream); set it to demand more.
  double min_confidence = 0.0;
};

// What one message yielded. Entries with a non-finite DOA or confidence are skipped and counted.
struct IntakeResult {
  std::optional<double> theta;  // the accepted DOA (deg, wrapped), if any
  int non_finite = 0;           // entries skipped for NaN/Inf
};

// Entries used: the first min(doas.size(), confs.size()).
// The first DOA: the most confident entry (first on ties), taken only if it lies in front.
IntakeResult pick_first_estimate(std::span<const float> doas, std::span<const float> confs, const IntakeParams& p);
// Later DOAs: the entry nearest to `current_deg`, taken only if close and confident enough.
IntakeResult pick_tracking_estimate(std::span<const float> doas, std::span<const float> confs, double current_deg,
                                    const IntakeParams& p);
// doaoptimizer_dummy: the most confident entry, anywhere.
IntakeResult pick_most_confident(std::span<const float> doas, std::span<const float> confs);

}  // namespace masa::doaopt
