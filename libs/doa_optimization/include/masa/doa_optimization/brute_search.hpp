#pragma once
// The Brute paradigm's optimizer (doaoptimizer_brute): instead of following a quality gradient,
// it asks for the estimated quality of several steerings of the same window and moves to the best.
//
// Search: candidates θ_c + linspace(−r_k, r_k, steps) (steps odd: the centre is one), r_k shrinking
// geometrically from range_initial to range_final over max_iterations answers, then starting over
// at range_initial (with range_initial = range_final the range stays put: a sliding grid). The best
// candidate becomes θ_brute.
//
// Merge (merge = true), what the reference meant: its doaoptimizer_brute computes the merged DOA
// and never copies it into the DOA it publishes, so the merge has no effect there. Here the
// published and next-searched DOA is θ = w·mean(θ_est hist) + (1 − w)·θ_brute with
// w = atan(σ_brute / σ_est)/(π/2) (Algorithm 2's weight, merge_statistics.hpp): soundloc weighs
// more while the search wanders, the search more while soundloc does.
//
// Start: the first θ_est the intake accepts (estimate_intake.hpp), or initial_doa. Time is the
// caller's, in seconds. Plain state: configure (validates), reset, then events.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "masa/doa_optimization/estimate_intake.hpp"

namespace masa::doaopt {

struct BruteSearchParams {
  double range_initial_deg = 15.0;  // reqrange_ini
  double range_final_deg = 15.0;    // reqrange_fin
  int steps = 5;                    // reqsteps; an even count gets one more (the centre)
  int max_iterations = 50;          // maxiter: answers per shrink cycle (0: no cycle, range_initial throughout)
  bool merge = true;                // merge_doas
  int history_length = 5;           // θ_est and θ_brute entries the merge looks at
  double answer_timeout_s = 2.0;    // ask again when an answer is this late (lost or refused)
  std::optional<double> initial_doa;
  IntakeParams intake;
};

struct BruteRequestOut {
  uint32_t id = 0;
  double theta_deg = 0, range_deg = 0;
  int steps = 1;
};

struct BruteCounters {
  uint64_t requests = 0, answers = 0, empty_answers = 0, stale_answers = 0, timeouts = 0, non_finite = 0,
           estimates_rejected = 0;
};

class BruteSearch {
 public:
  // Throws std::invalid_argument naming the parameter.
  void configure(const BruteSearchParams& p);
  void reset();

  // soundloc's estimates. Returns the DOA to steer at when this starts the search.
  std::optional<double> on_estimates(std::span<const float> doas, std::span<const float> confs);
  // The next request, when the search has a DOA and awaits no answer (or the awaited one timed out).
  std::optional<BruteRequestOut> next_request(double now_s);
  // An answer: the candidates and the quality of each (larger is better). Empty = the window was
  // not assessed (no speech …): the next request goes out at once. Returns the new DOA, if any.
  std::optional<double> on_answer(uint32_t id, std::span<const float> thetas, std::span<const float> quality);

  bool started() const { return current_.has_value(); }
  double current_deg() const { return current_.value_or(0.0); }
  double brute_deg() const { return brute_; }
  double range_deg() const;  // the range of the next request
  const BruteCounters& counters() const { return counters_; }
  const BruteSearchParams& params() const { return p_; }

 private:
  double merged(double brute);

  BruteSearchParams p_;
  std::optional<double> current_;
  double brute_ = 0.0;
  int iteration_ = 0;
  uint32_t next_id_ = 1, awaited_ = 0;
  double asked_at_ = 0.0;
  std::vector<double> est_hist_, brute_hist_, weights_, scratch_;  // sized in configure; histories oldest first
  int est_n_ = 0, brute_n_ = 0;
  BruteCounters counters_;
};

}  // namespace masa::doaopt
