#pragma once
// `masa report RUN_DIR`: a self-contained HTML report of an offline run (charts inline as SVG)
// plus PNG figures like the paper's: soundloc's sources over time, θ_corr over time, quality
// over time, and a table of per-agent statistics and, when the scene's truth is known, the
// DOA error of θ_corr.
#include <filesystem>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

namespace masa::report {

struct ReportRequest {
  std::filesystem::path run_dir;
  std::optional<std::filesystem::path> scene_dir;  // default: the input's folder, if it has truth.json
  bool png = true;
};

struct ReportResult {
  std::filesystem::path html;
  std::vector<std::filesystem::path> figures;  // PNGs
  int charts = 0;
  std::vector<std::string> notices;  // what the report left out and why (also in the HTML)
};

ReportResult write_report(const ReportRequest& request);

// A run directory's manifest.json; throws ConfigError when it is missing or not JSON.
nlohmann::json read_run_manifest(const std::filesystem::path& run_dir);
// The scene a run came from: `given`, else the input's folder when it has a truth.json.
std::optional<std::filesystem::path> scene_of_run(const nlohmann::json& manifest,
                                                  const std::optional<std::filesystem::path>& given);

}  // namespace masa::report
