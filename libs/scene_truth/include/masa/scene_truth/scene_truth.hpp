#pragma once
// A scene's truth.json (docs/scene_format.md), parsed once: its sources with their azimuth
// tracks ([t, degrees] knots, interpolated by metrics::truth_azimuth_at, the one rule) and
// activity intervals, its array, its length. Every reader of a scene goes through read_truth.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/metrics/doa_error.hpp"

namespace masa::scene {

struct TruthError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TruthSource {
  std::string id, role, cls;                             // role: "target", "interferer", …
  std::vector<metrics::TimedAngle> azimuth;              // [t, degrees] knots; may be empty
  std::vector<std::pair<double, double>> activity;       // [t0, t1) intervals; may be empty
};

struct SceneTruth {
  std::filesystem::path file;
  nlohmann::json document;  // the whole file, for fields not named here
  double duration_s = 0.0;  // 0 when absent
  std::vector<TruthSource> sources;
  std::optional<ArrayGeometry> array;  // when the file has array.mics
  // The first source with role "target", or null.
  const TruthSource* target() const;
};

// Throws TruthError naming the file and the field: unreadable, not JSON, `sources` not a list,
// a source that is not an object, an id/role/class that is not a string, azimuth or activity
// entries that are not pairs of numbers, array mics that are not [x, y, z].
SceneTruth read_truth(const std::filesystem::path& truth_json);

}  // namespace masa::scene
