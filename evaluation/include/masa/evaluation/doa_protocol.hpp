#pragma once
// The DOA-correction protocol of the paper (MASA §"Time hop and learning rate", §"new
// optimization mechanism"): a set with doaoptimizer is run on a scene with a known θ_est error,
// 10 runs per error, and a run is "good" when the RMS error of the last 3/4 of its θ_corr
// values (/theta) is within ±5°. Used by `masa doa-protocol` (docs/results/doaoptimizer.md).
//
// One run: the scene's mixture from `offset_s` on (every run of a protocol equally long), plus a
// fresh white sensor noise at the scene's sensor SNR (seeded per run), through the offline
// executor with the run's overrides. The error (its sign alternating from run to run) enters as
// configured by `Injection`:
//   Start     doaoptimizer.initial_doa = truth ± error: the initial θ_est is off, later ones come
//             from an unbiased soundloc (taken by the optimizer only within 15° of θ_corr).
//   Soundloc  soundloc.azimuth_offset = ±error: θ_est is biased for the whole run (a localizer
//             turned against the beamformer), the harder case.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/evaluation/scene_eval.hpp"

namespace masa::evaluation {

enum class Injection { Start, Soundloc };

struct ProtocolOptions {
  std::string set = "DOACorrection";
  std::vector<std::string> qualities = {"sdr"};  // doaoptimizer.quality_type
  std::vector<double> hops = {1.5};              // t_h: doaoptimizer.wait_for_qual and onlinesqa.hop
  std::vector<double> etas = {0.3};
  std::vector<double> errors = {1, 5, 10, 15, 20, 25};
  int runs = 10;
  double offset_step_s = 3.0;   // run k starts k·step into the scene
  double good_within_deg = 5.0;
  double converge_share = 0.25;  // the first quarter of the θ_corr values is not scored
  Injection injection = Injection::Start;
  std::vector<std::string> overrides;  // extra AGENT.PARAM=VALUE for every run
  std::filesystem::path data_dir;      // empty = default
  int jobs = 1;                        // worker threads
};

struct ProtocolCase {  // one run of the grid
  std::string quality;
  double hop = 0, eta = 0, error = 0;
  int run = 0;
  double signed_error = 0, offset_s = 0;
  uint64_t noise_seed = 0;
};

struct ProtocolResult {
  ProtocolCase c;
  double rms_deg = 0;     // NaN when the run published no θ_corr
  int theta_values = 0;   // /theta messages of the run
  bool good = false;
};

// The grid in a fixed order (quality, hop, eta, error, run). Throws ConfigError on a bad option.
std::vector<ProtocolCase> protocol_cases(const ProtocolOptions& options, double scene_duration_s);

// RMS over the values after the first `converge_share` of them (by count) of the wrapped
// difference between each θ_corr and the truth at its time; NaN for no values.
double scored_rms(const std::vector<metrics::TimedAngle>& theta, const std::vector<metrics::TimedAngle>& truth,
                  double time_shift_s, double converge_share);

// Runs every case (on `jobs` threads when > 1); `progress` sees each result as it lands
// (in the parent, in completion order). Results come back in the order of `cases`.
std::vector<ProtocolResult> run_protocol(const Scene& scene, const ProtocolOptions& options,
                                         const std::vector<ProtocolCase>& cases,
                                         const std::function<void(const ProtocolResult&, size_t done)>& progress);

// The report: per (quality, t_h, η) the good runs per error, the average over errors, the mean
// RMS per error; the combinations ranked by average good runs.
nlohmann::json protocol_json(const Scene& scene, const ProtocolOptions& options, const std::vector<ProtocolResult>& results);
std::string protocol_markdown(const nlohmann::json& report);

}  // namespace masa::evaluation
