#pragma once
// The quality-driven DOA correction of the paper (Rascon et al., "Multi-agent Auditory Scene
// Analysis"): Algorithm 1 (Adam-like ascent of the speech quality over θ without bias
// correction, with remembering θ_best/Q_best and resetting to θ_best after i_ncm windows
// without improvement) and Algorithm 2 (merge_theta: boredom / excitement merge of θ_corr with
// soundloc's θ_est). Where the paper is ambiguous this follows the reference code; every such
// choice is listed in docs/agents/doaoptimizer.md.
//
// One "window" of the paper's loop is split in two calls: start() runs the part before the
// first wait (θ_c ← θ_est, history, merge, publish); update(Q) runs "read Q … Adam step" and the
// next pass of the top of the loop, and returns the θ_corr to publish. Nothing allocates after
// configure().
#include <optional>
#include <string>
#include <vector>

namespace masa::doaopt {

enum class QualityType { Stoi, Sdr };

// Q_MAX of quality_norm(Q) = Q_MAX − Q: 1 for STOI, 100 for SDR (dB).
double quality_max(QualityType t);

struct OptimizerParams {
  double eta = 0.3;      // learning rate η (deg per unit of the normalised step)
  double q_max = 1.0;    // Q_MAX
  double beta_m = 0.9;   // momentum factor
  double beta_v = 0.999; // variance factor
  double epsilon = 1e-8;
  int history_length = 5;  // length(θ_hist)
  // Windows after a start or reset before Q is compared with Q_best (i_calc's limit). 0 = the
  // paper's length(θ_hist); the reference's current code waits 8 (its own past-DOA history).
  int warmup_windows = 0;
  int reset_windows = 10;  // i_ncm: windows without improvement before the reset (paper: 10; code: 8)
  bool opt_correction = true;  // best/reset bookkeeping of Algorithm 1 active from the start
  bool merge = true;           // Algorithm 2 on
  int estimate_history_length = 5;  // length(θ_est_hist)
  int bored_windows = 5;            // N_bored
  double sigma_est_bored = 6.0;     // σ_bored for θ_est (deg): above it while bored → excited
  double sigma_corr_bored = 0.7;    // σ_bored for θ_hist (deg): below it a window counts as bored
  // Readings of the paper's listing, for comparison (docs/results/doaoptimizer.md):
  // keep_best_quality_on_reset: the literal reset block (θ_best ← None but Q_best kept, so a
  // new best must beat the best so far); off = the reference code (the best quality is
  // forgotten and the next evaluated window becomes the best).
  bool keep_best_quality_on_reset = false;
  // best_is_measured_theta: θ_best ← θ_p (the θ_corr that Q_c was measured for) instead of
  // the paper's θ_c (the candidate after the step).
  bool best_is_measured_theta = false;
  // reset_moments: zero Adam's moments m and v at a reset to θ_best, as the reference's current
  // code does; off keeps them (the paper's listing says nothing), so the momentum that led away
  // from θ_best carries on after returning to it.
  bool reset_moments = false;
  // probe_start_deg > 0: not the paper. After a start or a reset the paper's state θ_p = Q_p = 0
  // makes the first gradient (Q_MAX − Q)/θ_c, a kick toward 0° whatever the landscape. With a
  // probe the first window only measures Q at θ_c, then θ_c moves by this many degrees, and the
  // first gradient is the difference of two measured qualities. 0 = the paper.
  double probe_start_deg = 0.0;

  // Empty when valid, else what is wrong (names the field).
  std::string validate() const;
};

// What the last window did; for tests, plots and statistics.
struct OptimizerState {
  double theta_c = 0.0;  // current DOA θ_c = the last θ_corr (deg)
  double theta_p = 0.0;
  double q_c = 0.0, q_p = 0.0;  // normalised qualities (lower is better)
  double m = 0.0, v = 0.0;
  double gradient = 0.0;
  double q_best = 0.0;
  bool q_best_set = true;  // false after a reset until the next evaluated window (unless keep_best_quality_on_reset)
  std::optional<double> theta_best;
  int i_calc = 0, i_nocorr = 0, i_bored = 0;
  bool alg1_active = true;  // false while "Algorithm 1 is suspended" (excited)
  bool bored = false;       // i_bored ≥ N_bored at the last merge
  double sigma_est = 0.0, sigma_hist = 0.0, w_est = 0.0;
  long windows = 0;      // update() calls
  long resets = 0;       // resets to θ_best
  long excitements = 0;  // bored → excited transitions
  long restarts = 0;     // Algorithm 1 restarted on becoming bored again
  bool probe_pending = false;  // the next window measures the start point (probe_start_deg > 0)
};

class DoaOptimizer {
 public:
  // Allocates the histories. Throws std::invalid_argument with validate()'s text.
  void configure(const OptimizerParams& p);
  // Back to "not started"; keeps the parameters.
  void reset();

  bool started() const { return started_; }
  // Algorithm 1's initialisation θ_c ← θ_est and the first pass of the loop top. Returns θ_corr.
  double start(double theta0_deg);
  // An accepted θ_est (deg) enters θ_est_hist.
  void add_estimate(double theta_est_deg);
  // One window with the quality Q measured for the last θ_corr (raw: STOI or SDR dB, finite).
  // Returns the next θ_corr (wrapped to (−180, 180]).
  double update(double quality);

  double theta() const { return s_.theta_c; }
  const OptimizerState& state() const { return s_; }
  const OptimizerParams& params() const { return p_; }
  int estimate_count() const { return est_n_; }

 private:
  void loop_top();
  double merge_theta();
  void reset_to(double theta);

  OptimizerParams p_;
  OptimizerState s_;
  bool started_ = false;
  std::optional<double> theta_of_q_best_;  // the θ that gave Q_best (kept across resets)
  std::vector<double> hist_;      // θ_hist, oldest first, hist_n_ valid entries at the back
  int hist_n_ = 0;
  std::vector<double> est_hist_;  // θ_est_hist, oldest first
  int est_n_ = 0;
  std::vector<double> est_weights_;
  std::vector<double> scratch_;
};

}  // namespace masa::doaopt
