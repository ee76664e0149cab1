#pragma once
// A closed-loop stand-in for soundloc → beamformer → demucs → onlinesqa, for the doaoptimizer:
// the quality the enhancer would reach as a function of the steering error (a concave peak
// with a floor, see quality_landscape()), measured like onlinesqa does it (mean over its
// 3 s window of what was steered, measurement noise, exponential smoothing, one sample every
// hop) and a soundloc that reports the true direction plus a fixed error and jitter at 5 Hz.
// Time advances in 1024-sample blocks at 48 kHz, like the offline executor.
#include <cstdint>
#include <functional>
#include <vector>

#include "masa/doa_optimization/doa_corrector.hpp"

namespace masa::doaopt::test {

// Quality vs signed steering error e (deg). Either a table (linear between its points, flat
// beyond its ends) or, when the table is empty, floor + (peak − floor)·exp(−e²/(2·width²)),
// flat beyond plateau_deg.
struct Landscape {
  double peak = 0.88, floor = 0.72;
  double width_deg = 10.0;
  double plateau_deg = 180.0;
  double noise = 0.006;  // std of one raw measurement
  std::vector<double> table_error_deg, table_value;
  double value(double error_deg) const;
};

// SI-SDR (dB) of beamformphase on speech vs steering error, as measured in
// docs/results/beamform.md (gain over the −0.97 dB mixture, target 0°, interferer +90°), with
// 1.0 dB raw measurement noise.
Landscape sdr_landscape();
// No STOI curve is measured: the same curve mapped linearly onto 0.72 … 0.88 (the paper's
// Linear and DOACorrection STOI), 0.006 raw noise.
Landscape stoi_landscape();
// The Gaussian used by the unit tests: 0.72 … 0.88, 10° wide.
Landscape gaussian_stoi_landscape();

struct ClosedLoopConfig {
  QualityType type = QualityType::Stoi;
  Landscape landscape = stoi_landscape();
  double eta = 0.3;
  double t_h = 1.5;                 // optimizer window = onlinesqa hop
  bool merge = true;
  bool opt_correction = true;
  int reset_windows = 10;
  bool keep_best_quality_on_reset = false;  // reference-code variants (OptimizerParams)
  bool best_is_measured_theta = false;
  std::function<double(double)> truth = [](double) { return 0.0; };  // θ*(t)
  double est_error_deg = 10.0;      // soundloc's error (θ_est − θ*)
  double est_jitter_deg = 1.0;      // std of soundloc's jitter
  double est_rate_hz = 5.0;
  double est_confidence = 8.0;
  bool est_stream = true;           // false: θ_est only starts the optimizer (initial_doa)
  std::function<double(double, double)> est_override;  // optional θ_est(t, θ steered now) replacing truth + error
  double sqa_window_s = 3.0;
  double smooth_alpha = 0.65;       // weight of the new sample (the paper's α)
  double duration_s = 120.0;
  uint64_t seed = 1;
};

struct ClosedLoopResult {
  std::vector<double> publish_t, theta_corr;  // every θ_corr sent
  std::vector<OptimizerState> states;         // the optimizer's state at each θ_corr
  std::vector<double> quality_t, quality;     // every quality sample sent
  double rms_last_3_4 = 0.0;                  // RMS of θ_corr − θ* over the last 3/4 of the θ_corr values
  bool good = false;                          // rms_last_3_4 within ±5°
  CorrectorCounters counters;
  OptimizerState final_state;
  long excitements = 0, resets = 0;
};

ClosedLoopResult run_closed_loop(const ClosedLoopConfig& c);

}  // namespace masa::doaopt::test
