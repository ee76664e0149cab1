// masa eval (--scene DIR | --preset NAME) [--sets A,B,C] [--window last:30] [--set A.P=V] [--json] [--out DIR]
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command_registry.hpp"
#include "masa/evaluation/scene_eval.hpp"
#include "masa/offline/offline_run.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/scenes/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using masa::rt::ConfigError;

std::vector<std::string> split_sets(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw ConfigError("--sets " + text + ": expected a comma-separated list of set names or YAML paths");
  return out;
}

// --preset: the scene comes from `masa sim`, when this build has it.
fs::path simulate_preset(const std::string& preset, const fs::path& dest) {
  const auto& cmds = masa::cli::commands();
  const bool have_sim = std::any_of(cmds.begin(), cmds.end(), [](const auto& c) { return c.name == "sim"; });
  if (!have_sim)
    throw ConfigError("--preset " + preset + ": this build has no `masa sim` (libs/sim); make the scene elsewhere and pass --scene DIR");
  const std::string out = dest.string();
  const char* argv[] = {"masa", "sim", "--preset", preset.c_str(), "--out", out.c_str()};
  std::fprintf(stderr, "eval: simulating preset %s into %s\n", preset.c_str(), out.c_str());
  const int rc = masa::cli::run_cli(6, argv);
  if (rc != 0) throw ConfigError("--preset " + preset + ": `masa sim --preset " + preset + "` failed (exit " + std::to_string(rc) + ")");
  return dest;
}

std::function<int()> add_eval(CLI::App& app) {
  struct Options {
    fs::path scene, out;
    std::string preset, sets = "Linear,FrequencySelection,DOACorrection", window = "last:30";
    std::vector<std::string> overrides;
    bool json = false, no_pesq = false, overwrite = false;
    double segment_s = masa::evaluation::kDefaultScoringSegmentS;
  };
  auto o = std::make_shared<Options>();
  auto* scene_opt = app.add_option("--scene", o->scene, "scene directory (docs/scene_format.md), e.g. from `masa sim`");
  auto* preset = app.add_option("--preset", o->preset, "simulate this `masa sim` preset first and evaluate on it");
  scene_opt->excludes(preset);
  preset->excludes(scene_opt);
  app.add_option("--sets", o->sets, "comma-separated agent sets (names in configs/sets/ or YAML paths)")->capture_default_str();
  app.add_option("--window", o->window, "scored time span: all, last:SECONDS, first:SECONDS or FROM:TO")->capture_default_str();
  app.add_option("-o,--out", o->out, "keep the runs and write table.md / table.json here (default: a temporary directory, removed)");
  app.add_option("--set", o->overrides,
                 "override a parameter: AGENT.PARAM=VALUE (repeatable); applies to every set with that agent");
  app.add_flag("--overwrite", o->overwrite, "replace an existing --out directory");
  app.add_flag("--json", o->json, "print the table as JSON instead of Markdown");
  app.add_flag("--no-pesq", o->no_pesq, "skip PESQ (in-house P.862.2; it is the slowest metric)");
  app.add_option("--segment", o->segment_s,
                 "score windows longer than this many seconds in equal segments and report their length-weighted means "
                 "(memory stays flat on long recordings; 0: always in one piece)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.footer(
      "Each set runs on SCENE/mixture.wav with the offline executor. Its /jackaudio_filtered stream is compared with the "
      "target's 16 kHz reverberant image at mic0, shifted by the content delay measured by cross-correlation within the "
      "set's declared audio-path latency (sum of the agents' latency_samples from input to /jackaudio_filtered); /theta "
      "is scored against the target's azimuth over the window.");
  // Checked while parsing, so a missing scene is a usage error (exit 2).
  app.callback([o] {
    if (o->scene.empty() && o->preset.empty()) throw CLI::RequiredError("--scene DIR or --preset NAME");
  });
  return [o] {
    const auto sets = split_sets(o->sets);
    const auto window = masa::evaluation::parse_window(o->window);
    // Written beside --out (or a temporary --out) and renamed into place at the end: a failed or
    // interrupted eval leaves an existing --out as it was, and --out may not hold the scene it reads.
    if (!o->out.empty()) {
      masa::scenes::check_destination(o->out, o->overwrite);
      if (!o->scene.empty()) masa::scenes::check_destination_spares(o->out, o->scene, "scene");
    }
    const fs::path dest = o->out.empty() ? fs::temp_directory_path() / ("masa-eval-" + std::to_string(::getpid())) : o->out;
    masa::scenes::TempDirBeside scratch(dest);
    const fs::path work = scratch.path();
    const fs::path scene_dir = o->preset.empty() ? o->scene : simulate_preset(o->preset, work / "scene");
    const auto scene = masa::evaluation::load_scene(scene_dir);
    const auto overrides = masa::evaluation::overrides_per_set(sets, o->overrides, {});
    std::vector<masa::evaluation::SetScore> rows;
    for (size_t i = 0; i < sets.size(); ++i) {
      std::fprintf(stderr, "eval: running %s on %s\n", sets[i].c_str(), (scene_dir / "mixture.wav").string().c_str());
      masa::evaluation::SetRunOptions run;
      run.overrides = overrides[i];
      run.with_pesq = !o->no_pesq;
      run.segment_s = o->segment_s;
      rows.push_back(masa::evaluation::run_and_score_set(scene, sets[i], work / "runs" / fs::path(sets[i]).stem(), window, run));
      for (const auto& n : rows.back().notices) std::fprintf(stderr, "notice: %s\n", n.c_str());
    }
    const std::string md = masa::evaluation::eval_markdown(rows, scene, window);
    const nlohmann::json js = masa::evaluation::eval_json(rows, scene, window);
    if (!o->out.empty()) {
      std::ofstream(work / "table.md") << md;
      std::ofstream(work / "table.json") << js.dump(2) << "\n";
      scratch.commit(o->out, o->overwrite);
    }
    if (o->json)
      std::cout << js.dump(2) << "\n";
    else
      std::cout << md;
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("eval", "run agent sets on a scene and print the paper's table (DOA error, STOI, PESQ, SDR, ESTOI, SI-SDR)",
                      add_eval)
