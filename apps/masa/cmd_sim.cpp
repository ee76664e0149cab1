// masa sim --preset NAME | --spec FILE.yaml --out DIR [--seed N]: make a scene directory.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "command_registry.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/scenes/sim_scene.hpp"

namespace {

namespace fs = std::filesystem;

// Progress on stderr: a rewritten line on a terminal, a line per 10 % otherwise.
class Progress {
 public:
  explicit Progress(bool on) : on_(on), tty_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}
  void operator()(const std::string& stage, double f) {
    if (!on_) return;
    const int pct = static_cast<int>(f * 100.0);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (tty_) {
      if (t - last_t_ < 0.2 && pct != 100 && stage == last_stage_) return;
      std::fprintf(stderr, "\rmasa sim: %-14s %3d %% (%.1f s)   ", stage.c_str(), pct, t);
      if (stage == "writing files") std::fprintf(stderr, "\n");
    } else {
      if (pct / 10 == last_pct_ / 10 && stage == last_stage_) return;
      std::fprintf(stderr, "masa sim: %s %d %% (%.1f s)\n", stage.c_str(), pct, t);
    }
    std::fflush(stderr);
    last_pct_ = pct;
    last_t_ = t;
    last_stage_ = stage;
  }

 private:
  bool on_, tty_;
  std::chrono::steady_clock::time_point start_;
  int last_pct_ = -100;
  double last_t_ = -1.0;
  std::string last_stage_;
};

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::function<int()> add_sim(CLI::App& app) {
  struct Opts {
    std::string preset, spec, voices;
    fs::path out, sounds_root, cache_dir;
    uint64_t seed = 0;
    bool overwrite = false, json = false, quiet = false, list = false;
  };
  auto o = std::make_shared<Opts>();
  auto* preset =
      app.add_option("-p,--preset", o->preset,
                     "a scene from configs/scenes/ (paper, anechoic, moving, four, noisy, siren, dogbark, random)");
  auto* spec = app.add_option("-s,--spec", o->spec, "a scene spec file (YAML, docs/scene_format.md)");
  preset->excludes(spec);
  app.add_option("-o,--out", o->out, "scene directory to write (whole or not at all)");
  auto* seed = app.add_option("--seed", o->seed, "replaces the spec's seed: the same seed gives identical files");
  app.add_option("--voices", o->voices, "random scenes: comma-separated voices to draw from (e.g. en,es,fr,it)");
  app.add_option("--sounds-root", o->sounds_root,
                 "where the asterisk prompts are (default /usr/share/asterisk/sounds)");
  app.add_option("--cache-dir", o->cache_dir, "decoded-speech cache (default $XDG_CACHE_HOME/masa or ~/.cache/masa)");
  app.add_flag("--overwrite", o->overwrite, "replace an existing scene directory");
  app.add_flag("--json", o->json, "print truth.json");
  app.add_flag("-q,--quiet", o->quiet, "no progress");
  app.add_flag("--list", o->list, "list the presets");
  app.footer(
      "Writes DIR/mixture.wav (48 kHz, one channel per mic), DIR/refs/ID.{dry,image}.{48k,16k}.wav and "
      "DIR/truth.json.");
  return [=] {
    const fs::path data = masa::rt::default_data_dir();
    if (o->list) {
      for (const auto& n : masa::scenes::available_scenes(data)) std::printf("%s\n", n.c_str());
      return masa::cli::kExitOk;
    }
    if (o->preset.empty() == o->spec.empty()) {
      std::fprintf(stderr, "masa sim: give --preset NAME or --spec FILE.yaml (see --help)\n");
      return masa::cli::kExitUsage;
    }
    if (o->out.empty()) {
      std::fprintf(stderr, "masa sim: --out DIR is required\n");
      return masa::cli::kExitUsage;
    }
    masa::scenes::SimRequest req;
    req.scene = o->preset.empty() ? o->spec : o->preset;
    if (!o->spec.empty() && !fs::exists(o->spec)) throw masa::rt::ConfigError(o->spec + ": no such scene spec file");
    req.out = o->out;
    if (seed->count() > 0) req.spec_options.seed = o->seed;
    req.spec_options.voices = split_list(o->voices);
    req.signals.sounds_root = o->sounds_root;
    req.signals.cache_dir = o->cache_dir;
    req.overwrite = o->overwrite;
    req.data_dir = data;
    auto progress = std::make_shared<Progress>(!o->quiet);
    req.progress = [progress](const std::string& stage, double f) { (*progress)(stage, f); };
    const auto res = masa::scenes::simulate_scene(req);
    const auto& t = res.truth;
    if (o->json) {
      std::cout << t.dump(2) << "\n";
    } else {
      std::string rt60 = "anechoic";
      if (!t["room"]["anechoic"].get<bool>()) {
        char b[128];
        const auto& m = t["room"]["rt60_measured"];
        const auto& a = t["room"]["rt60_target"];
        std::snprintf(b, sizeof b, "RT60 %s asked, %s measured",
                      a.is_null() ? "not" : (std::to_string(a.get<double>()).substr(0, 5) + " s").c_str(),
                      m.is_null() ? "not" : (std::to_string(m.get<double>()).substr(0, 5) + " s").c_str());
        rt60 = b;
      }
      std::printf("%s (seed %llu): %.1f s, %zu mics, %zu sources, %s, in %.2f s → %s\n",
                  t["preset"].get<std::string>().c_str(), static_cast<unsigned long long>(t["seed"].get<uint64_t>()),
                  t["duration_s"].get<double>(), t["array"]["mics"].size(), t["sources"].size(), rt60.c_str(),
                  res.wall_seconds, o->out.string().c_str());
    }
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("sim", "make a scene: the room simulator (presets, specs, random scenes)", add_sim)
