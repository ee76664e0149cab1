#pragma once
// `masa run SET --input-list FILE | --input-dir DIR`: one set over many recordings, each in its
// own `masa run` process (so one recording's failure, crash or memory cannot touch another),
// `jobs` at a time, one result directory per recording under `out`, and a summary table
// (out/summary.md and out/summary.json). For a cluster, use its scheduler instead, one
// recording per task (docs/usage.md, "Many recordings").
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace masa::offline {

struct BatchRequest {
  std::string set;
  std::filesystem::path input_list;  // a file of paths, one per line ('#' comments, blank lines)
  std::filesystem::path input_dir;   // or every *.wav / *.flac in this folder (not recursive)
  std::filesystem::path out;         // out/<recording's stem>/
  std::vector<std::string> overrides;
  bool overwrite = false;
  bool skip_existing = false;  // a recording whose result directory has a manifest is not run again
  int jobs = 1;
  std::filesystem::path program;  // the masa binary to run per recording (default: this one)
};

// The recordings of a request, in list (or name) order; relative list entries are taken
// relative to the list's folder. Throws ConfigError: no recordings, a missing file, two
// recordings with the same stem (they would share a result directory).
std::vector<std::filesystem::path> batch_inputs(const BatchRequest& request);

// Runs them all and returns the summary ({"recordings": [{input, out, status, seconds, wall_s,
// real_time_factor, error}], "failed": N, ...}); `progress` hears each line as a recording ends.
nlohmann::json run_batch(const BatchRequest& request, const std::function<void(const std::string&)>& progress = {});

}  // namespace masa::offline
