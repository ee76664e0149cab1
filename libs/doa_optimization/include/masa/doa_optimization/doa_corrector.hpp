#pragma once
// The doaoptimizer's whole behaviour with time passed in (seconds on the sample clock):
// θ_est intake, the window clock and DoaOptimizer. The agent only moves messages in and out.
//
// Windows: the paper's loop publishes θ_corr, waits t_h and reads the newest quality. Here a
// window closes on the first finite quality sample that arrives at least t_h/2 after the
// previous θ_corr (the reference code at HEAD waits for the next quality message; onlinesqa
// publishes one every t_h, so both give one window per quality sample). Until the first
// quality sample, and whenever none comes, tick() republishes the last θ_corr every t_h.
//
// Always steering: until soundloc gives a DOA the intake accepts, the waiting steering
// (waiting_doa) goes out at reset and every t_h, so the beamformer is never left without /theta
// (a scene whose most confident talker is never in front would otherwise get none at all).
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "masa/doa_optimization/doa_optimizer.hpp"
#include "masa/doa_optimization/estimate_intake.hpp"

namespace masa::doaopt {

struct CorrectorParams {
  OptimizerParams optimizer;
  IntakeParams intake;
  double window_s = 1.5;                 // t_h
  std::optional<double> initial_doa;     // start here instead of waiting for soundloc
  std::optional<double> waiting_doa;     // published while waiting for soundloc (none: publish nothing)
  std::string validate() const;
};

struct CorrectorCounters {
  uint64_t windows = 0;
  uint64_t quality_non_finite = 0;    // NaN/Inf quality samples ignored
  uint64_t quality_before_doa = 0;    // quality samples before any DOA was known
  uint64_t quality_early = 0;         // quality samples within t_h/2 of the previous window (not used)
  uint64_t estimates_non_finite = 0;  // θ_est entries ignored for NaN/Inf
  uint64_t estimates_accepted = 0;
  uint64_t estimates_rejected = 0;    // messages with nothing in front / near enough / confident enough
  uint64_t republished = 0;           // θ_corr sent again by tick()
  uint64_t waiting = 0;               // waiting_doa sent by tick(): t_h each, before the first DOA
};

class DoaCorrector {
 public:
  // Throws std::invalid_argument (message names the field).
  void configure(const CorrectorParams& p);
  // Back to the configured start: waiting for soundloc, or at initial_doa (returned then).
  std::optional<double> reset(double now_s = 0.0);

  // A /theta_est message. Returns θ_corr to publish when it gave the first DOA.
  std::optional<double> on_estimates(std::span<const float> doas, std::span<const float> confs, double now_s);
  // A quality sample (/STOI or /SDR). Returns θ_corr to publish when it closed a window.
  std::optional<double> on_quality(double quality, double now_s);
  // Periodic call, every t_h. Returns θ_corr again when nothing was published since the
  // previous call.
  std::optional<double> tick(double now_s);

  bool started() const { return opt_.started(); }
  // Seconds from reset to the first accepted DOA (or to now_s while still waiting).
  double waited_s(double now_s) const { return opt_.started() ? started_s_ - reset_s_ : now_s - reset_s_; }
  double theta() const { return opt_.theta(); }
  const DoaOptimizer& optimizer() const { return opt_; }
  const CorrectorCounters& counters() const { return c_; }
  const CorrectorParams& params() const { return p_; }

 private:
  double published();

  CorrectorParams p_;
  DoaOptimizer opt_;
  CorrectorCounters c_;
  double last_window_s_ = 0.0;
  double reset_s_ = 0.0, started_s_ = 0.0;
  bool published_since_tick_ = false;
};

}  // namespace masa::doaopt
