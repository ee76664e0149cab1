#pragma once
// `masa sim` as functions: scene specs from YAML (configs/scenes/NAME.yaml, or any file), the
// signal provider (speech corpus + urban synthesizers), and scene directories written whole or
// not at all (docs/scene_format.md). Used by `masa sim`, `masa demo` and `masa eval`.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/scene_signals/signal_provider.hpp"
#include "masa/sim/random_scene.hpp"
#include "masa/sim/scene.hpp"

namespace masa::scenes {

struct SceneSpecOptions {
  std::optional<uint64_t> seed;     // replaces the file's seed
  std::vector<std::string> voices;  // random generator only: replaces random.voices
};

// By name (data_dir/configs/scenes/NAME.yaml) or path. Throws rt::ConfigError naming the file,
// line and field.
sim::SceneSpec load_scene_spec(const std::string& name_or_path, const std::filesystem::path& data_dir,
                               const SceneSpecOptions& options = {});
sim::SceneSpec parse_scene_spec(const std::string& yaml_text, const std::string& source,
                                const std::filesystem::path& data_dir, const SceneSpecOptions& options = {});
std::vector<std::string> available_scenes(const std::filesystem::path& data_dir);
// The file a scene name stands for: a path as given, a bare name under data_dir/configs/scenes/.
std::filesystem::path scene_spec_path(const std::string& name_or_path, const std::filesystem::path& data_dir);

// Speech from the asterisk prompts, urban sounds from the synthesizers (libs/scene_signals).
using scene_signals::make_signal_provider;
using scene_signals::SignalOptions;

// truth.json of docs/scene_format.md.
nlohmann::json scene_truth(const sim::RenderedScene& scene);
// Writes mixture.wav, refs/ and truth.json into dir (which must exist). WAV files carry no
// PEAK chunk (its timestamp would make equal scenes differ).
void write_scene_files(const sim::RenderedScene& scene, const std::filesystem::path& dir);

struct SimRequest {
  std::string scene;  // preset name or YAML path
  std::filesystem::path out;
  SceneSpecOptions spec_options;
  SignalOptions signals;
  bool overwrite = false;
  std::filesystem::path data_dir;  // empty = default
  // Progress: stage and fraction; empty = silent.
  std::function<void(const std::string&, double)> progress;
};

struct SimResult {
  nlohmann::json truth;
  double wall_seconds = 0.0;
};

// Renders the scene and writes it to a temporary directory beside out, renamed into place
// when complete.
SimResult simulate_scene(const SimRequest& request);

}  // namespace masa::scenes
