#pragma once
// `masa eval` as functions: run agent sets on a scene directory (docs/scene_format.md) with the
// offline executor and score each run against the scene's truth — the paper's table.
//
// Scoring one run (RUN = the run directory written by run_offline):
//   enhanced  RUN/topics/jackaudio_filtered.wav (16 kHz, the /jackaudio_filtered stream)
//   reference SCENE/refs/<target id>.image.16k.wav (the target's reverberant image at mic0)
//   latency   D48 = the longest sum of manifest set.agents[].latency_samples along the audio
//             path into /jackaudio_filtered: an agent's audio predecessors are the agents that
//             publish a JackAudio topic it subscribes to and the agents whose audio outputs feed
//             its inputs (set file `audio:` edges); `input` and message topics (/theta, …) add
//             nothing. D16 = round(D48 / 3) samples at 16 kHz.
//   alignment reference sample n is compared with enhanced sample n + D16.
//   window    [t0, t1) in scene time; speech metrics on reference samples [t0·16k, t1·16k)
//             (cut short where the enhanced stream ends), DOA error of /theta (held between
//             messages, stamped with their publication time) against the target's truth azimuth
//             on a 1 ms grid over the same window.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/evaluation/metric_report.hpp"
#include "masa/evaluation/segmented_scoring.hpp"
#include "masa/metrics/doa_error.hpp"

namespace masa::evaluation {

struct EvalWindow {
  enum class Kind { All, Last, First, Range } kind = Kind::All;
  double a = 0, b = 0;  // Last/First: a = seconds; Range: [a, b)
  std::string text = "all";
};
// "all", "last:30", "first:10", "from:to" (seconds). Throws ConfigError naming --window.
EvalWindow parse_window(const std::string& text);

struct Scene {
  std::filesystem::path dir;
  nlohmann::json truth;
  double duration_s = 0;  // mixture length
  std::string target_id;
  std::vector<metrics::TimedAngle> target_azimuth;
  std::filesystem::path target_image;  // refs/<target>.image.16k.wav (mono, 16 kHz: checked)
  int64_t target_image_frames = 0;
};
// Reads truth.json and the headers of the mixture and of the target's 16 kHz image (samples are
// read when scored, in segments). Throws ConfigError naming the file and field.
Scene load_scene(const std::filesystem::path& dir);

// D48 of the doc comment above, from the manifest (and the set file for audio edges).
int64_t audio_path_latency(const nlohmann::json& manifest, const std::filesystem::path& set_source);

struct SetScore {
  std::string set;
  std::filesystem::path run_dir;
  double run_wall_s = 0;  // the offline run (run_and_score_set only)
  int64_t latency_48k = 0, latency_16k = 0;  // declared (clock) latency of the audio path
  int64_t content_delay_16k = 0;              // measured shift of the enhanced content (scoring uses it)
  double t0 = 0, t1 = 0;  // the window used for the speech metrics (may end early)
  std::optional<metrics::DoaErrorResult> doa;  // empty when the run published no /theta
  MetricValues speech;  // over the whole window (the segments' weighted means when scored in several)
  std::vector<ScoringSegment> segments;  // only when the window was scored in more than one
  std::vector<std::string> notices;
};

struct ScoreOptions {
  bool with_pesq = true;
  double segment_s = kDefaultScoringSegmentS;  // longest piece scored at once (0: the whole window)
  // The audio topic scored: the enhanced speech, or "jackaudio" for the same run's beam.
  std::string stream = "jackaudio_filtered";
};
// Scores one finished run directory against the scene.
SetScore score_run(const Scene& scene, const std::filesystem::path& run_dir, const EvalWindow& window, const ScoreOptions& options = {});

// `--set AGENT.PARAM=VALUE` across several sets: an override applies to every set that has an
// agent of that name, so one option can aim a model file at the sets that load it. Returns the
// overrides for each set, in the order of `sets`; throws ConfigError naming the override when
// no set has its agent (or it does not parse).
std::vector<std::vector<std::string>> overrides_per_set(const std::vector<std::string>& sets,
                                                        const std::vector<std::string>& overrides,
                                                        const std::filesystem::path& data_dir);

struct SetRunOptions {
  std::vector<std::string> overrides;  // for this set only (overrides_per_set)
  std::filesystem::path data_dir;      // empty = default
  bool progress = true;
  bool with_pesq = true;
  double segment_s = kDefaultScoringSegmentS;
};
// Runs `set` on SCENE/mixture.wav with the offline executor into run_dir (replaced; written
// whole or not at all) and scores it: one row of the table.
SetScore run_and_score_set(const Scene& scene, const std::string& set, const std::filesystem::path& run_dir,
                           const EvalWindow& window, const SetRunOptions& options);

// The table: Markdown and JSON.
std::string eval_markdown(const std::vector<SetScore>& rows, const Scene& scene, const EvalWindow& window);
nlohmann::json eval_json(const std::vector<SetScore>& rows, const Scene& scene, const EvalWindow& window);

}  // namespace masa::evaluation
