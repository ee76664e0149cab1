#pragma once
// Scores soundloc on a scene directory (docs/scene_format.md): runs a set through the offline
// executor on mixture.wav, with the scene's own array, and compares /masa/tracks with
// truth.json.
//
// Frames are the /masa/tracks messages (every tracks_period, 0.1 s by default) inside the
// evaluation window. For every source and frame: the source is "detected" when some track lies
// within `detect_deg` of its true azimuth; the "nearest error" is the distance from the truth
// to the nearest track (frames without any track have none).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace masa::test {

struct SceneEvalRequest {
  std::filesystem::path scene;
  std::string set = "SoundLoc";              // name or path
  std::vector<std::string> overrides;        // soundloc.PARAM=VALUE
  std::vector<float> mask_hz;                // delivered on /doafrequencies before the first block
  double from_s = 0.0;                       // evaluation window start; < 0: that many seconds before the end
  double detect_deg = 10.0;
};

struct SourceScore {
  std::string id, role, cls;
  int active_frames = 0, detected_frames = 0;
  int error_frames = 0;  // active frames with at least one track
  double mean_error = 0.0, median_error = 0.0, p90_error = 0.0;
  double seconds_tracked = 0.0;  // time (whole window, active or not) with a track within detect_deg
  double detection_rate() const { return active_frames ? static_cast<double>(detected_frames) / active_frames : 0.0; }
};

struct SceneEvalResult {
  std::string preset;
  double duration_s = 0.0, from_s = 0.0;
  int frames = 0;
  double frame_period_s = 0.0;
  int distinct_track_ids = 0;
  std::vector<SourceScore> sources;
  nlohmann::json to_json() const;
};

SceneEvalResult evaluate_scene(const SceneEvalRequest& request);

}  // namespace masa::test
