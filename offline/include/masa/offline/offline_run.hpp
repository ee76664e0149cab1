#pragma once
// `masa run` as a function: a set on a file with the offline executor, results written to a
// temporary directory and renamed into place only when complete. Also used by demo and eval.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/audio_io/wav_file.hpp"

namespace masa::offline {

struct OfflineRunRequest {
  std::string set;                      // name or path
  std::filesystem::path input;          // multichannel WAV
  std::filesystem::path out;            // result directory
  std::vector<std::string> overrides;   // AGENT.PARAM=VALUE
  bool overwrite = false;
  bool progress = true;
  std::filesystem::path data_dir;       // empty = default
  // Called for every published message (off the agents' path), e.g. to feed the dashboard.
  std::function<void(const std::string& topic, double t, const nlohmann::json& msg)> on_message;
};

// Checks and prepares the input: NaN/Inf (error with the position) and a rate other than
// 48 kHz (resampled, with a notice through `notice`).
audio_io::AudioData load_input(const std::filesystem::path& path, const std::function<void(const std::string&)>& notice);

// Runs and returns the manifest (also written as DIR/manifest.json). Throws on bad input.
nlohmann::json run_offline(const OfflineRunRequest& request);

// The files a set's agents would load that are not there: every parameter named `model` (the
// convention of the agents that load weights: demucs, demucsmix, onlinesqa, freqselect),
// resolved like ConfigureContext::resolve. Builds the graph (parameters checked) but configures
// nothing, so it is cheap and loads no model. Throws ConfigError as build_graph does.
struct MissingModelFile {
  std::string agent, type;
  std::filesystem::path path;
};
std::vector<MissingModelFile> missing_model_files(const std::string& set, const std::vector<std::string>& overrides,
                                                  const std::filesystem::path& data_dir);

// Hex SHA-256 of a file's bytes.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace masa::offline
