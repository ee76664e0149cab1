// masa demo: the main job (docs/design.md §1, issue 14). Simulates the `paper` scene (cached in the output
// folder), runs Linear, FrequencySelection, DOACorrection and DOACorrectionMix on it with the
// offline executor one after another, scores the last 30 s, prints the table beside the paper's
// Table "globalresults", and writes the enhanced WAVs and a report with figures per set, timing
// every step.
//
// Output folder (default runs/demo):
//   scene/            the simulated scene (docs/scene_format.md) + demo-scene.json (the cache key)
//   runs/SET/         each set's run (`masa run` layout) with report/ (index.html + PNG figures)
//   enhanced/SET.wav  each set's enhanced speech (/jackaudio_filtered, 16 kHz)
//   table.md          the Markdown section the demo prints (table, paper, ordering, timings)
//   table.json        the same as data
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command_registry.hpp"
#include "masa/evaluation/paper_comparison.hpp"
#include "masa/evaluation/scene_eval.hpp"
#include "masa/offline/offline_run.hpp"
#include "masa/report/run_report.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/scenes/sim_scene.hpp"

namespace {

namespace fs = std::filesystem;
using masa::rt::ConfigError;
using Clock = std::chrono::steady_clock;

const char* const kDefaultSets = "Linear,FrequencySelection,DOACorrection,DOACorrectionMix";
const char* const kCacheFile = "demo-scene.json";

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::vector<std::string> split_list(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw ConfigError(option + " " + text + ": expected a comma-separated list");
  return out;
}

// The 1-minute load average: the demo's timings mean little without it on a shared machine.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  if (!(in >> one >> five >> fifteen)) return "unknown";
  return one + " / " + five + " / " + fifteen;
}

std::string remedy(const masa::offline::MissingModelFile& m) {
  const std::string p = m.path.string();
  if (m.type == "demucs" || m.type == "demucsmix" || m.type == "lstmmask" || m.type == "lstmmaskmix")
    return "train it with `masa-train " + m.type + " --out DIR --export " + p + "` (docs/training.md)";
  if (m.type == "onlinesqa") return "train it with `masa-train qe --out DIR --export " + p + "` (docs/training.md)";
  if (m.type == "freqselect") return "make it with `masa train-urban` (docs/results/freqselect.md)";
  return "see docs/training.md";
}

// Every set's agents are built and every model file looked for before anything is written, so
// a missing piece leaves the output folder as it was.
void check_sets_can_run(const std::vector<std::string>& sets, const std::vector<std::vector<std::string>>& overrides,
                        const fs::path& data) {
  std::string problems;
  for (size_t i = 0; i < sets.size(); ++i) {
    std::vector<masa::offline::MissingModelFile> missing;
    try {
      missing = masa::offline::missing_model_files(sets[i], overrides[i], data);
    } catch (const ConfigError& e) {
      problems += "\n  set " + sets[i] + ": " + e.what();
      continue;
    }
    for (const auto& m : missing)
      problems += "\n  set " + sets[i] + ": " + m.path.string() + " does not exist (agent " + m.agent +
                  ", parameter model); " + remedy(m) + ", or use another file with --set " + m.agent + ".model=PATH";
  }
  if (!problems.empty()) throw ConfigError("masa demo cannot run; nothing was written:" + problems);
}

// The cached scene is reused when it was made from the same spec file contents (and seed) by a
// simulator that renders them the same way (sim::kSceneRenderVersion), and its truth.json and
// mixture are the ones written then.
nlohmann::json scene_cache_key(const fs::path& spec_file, const std::optional<uint64_t>& seed) {
  return {{"spec", spec_file.string()},
          {"spec_sha256", masa::offline::sha256_file(spec_file)},
          {"seed", seed ? nlohmann::json(*seed) : nlohmann::json(nullptr)},
          {"render_version", masa::sim::kSceneRenderVersion}};
}

bool cached_scene_matches(const fs::path& dir, const nlohmann::json& key) {
  std::error_code ec;
  if (!fs::exists(dir / kCacheFile, ec) || !fs::exists(dir / "truth.json", ec) || !fs::exists(dir / "mixture.wav", ec))
    return false;
  try {
    std::ifstream in(dir / kCacheFile);
    const auto cached = nlohmann::json::parse(in);
    return cached.value("spec_sha256", "") == key["spec_sha256"] && cached.value("seed", nlohmann::json()) == key["seed"] &&
           cached.value("render_version", 0) == key["render_version"] &&
           cached.value("truth_sha256", "") == masa::offline::sha256_file(dir / "truth.json") &&
           cached.value("mixture_bytes", uintmax_t{0}) == fs::file_size(dir / "mixture.wav");
  } catch (const std::exception&) {
    return false;  // unreadable key: simulate again
  }
}

struct Step {
  std::string name;
  double wall_s = 0;
  std::string detail;
};

std::function<int()> add_demo(CLI::App& app) {
  struct Options {
    fs::path out = "runs/demo", scene;
    std::string preset = "paper", sets = kDefaultSets, window = "last:30";
    std::vector<std::string> overrides;
    std::optional<uint64_t> seed;
    bool no_pesq = false, resimulate = false, markdown = false, json = false, no_figures = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("-o,--out", o->out, "output folder: scene cache, runs, enhanced WAVs, reports, table")->capture_default_str();
  auto* preset = app.add_option("-p,--preset", o->preset, "scene to simulate: a preset name (configs/scenes/) or a spec YAML file")
                     ->capture_default_str();
  auto* scene_opt = app.add_option("--scene", o->scene, "use this scene directory (docs/scene_format.md) instead of simulating");
  preset->excludes(scene_opt);
  scene_opt->excludes(preset);
  app.add_option("--seed", o->seed, "replaces the scene spec's seed");
  app.add_option("--sets", o->sets, "comma-separated agent sets, run one after another")->capture_default_str();
  app.add_option("--window", o->window, "scored time span: all, last:SECONDS, first:SECONDS or FROM:TO")->capture_default_str();
  app.add_option("--set", o->overrides,
                 "override a parameter: AGENT.PARAM=VALUE (repeatable); applies to every set with that agent, e.g. "
                 "--set demucsmix.model=/path/to/file.safetensors");
  app.add_flag("--resimulate", o->resimulate, "simulate the scene even when the cached one matches");
  app.add_flag("--no-pesq", o->no_pesq, "skip PESQ (in-house P.862.2; it is the slowest metric)");
  app.add_flag("--no-figures", o->no_figures, "reports without PNG figures (no rsvg-convert)");
  auto* md_flag = app.add_flag("--markdown", o->markdown, "print only the Markdown section (as in table.md) on stdout");
  auto* json_flag = app.add_flag("--json", o->json, "print table.json on stdout");
  md_flag->excludes(json_flag);
  app.footer(
      "Progress and step timings go to stderr. The scene is cached in OUT/scene and reused while its spec file and "
      "seed are unchanged. A missing agent or model file is reported before anything is written.");
  return [o] {
    const auto t_all = Clock::now();
    const fs::path data = masa::rt::default_data_dir();
    const auto sets = split_list(o->sets, "--sets");
    const auto window = masa::evaluation::parse_window(o->window);
    const auto overrides = masa::evaluation::overrides_per_set(sets, o->overrides, data);
    check_sets_can_run(sets, overrides, data);
    const std::string load_at_start = load_average();
    std::vector<Step> steps;
    const int total_steps = static_cast<int>(sets.size()) + 2;
    int step_no = 0;
    auto announce = [&](const std::string& what) {
      std::fprintf(stderr, "masa demo [%d/%d] %s\n", ++step_no, total_steps, what.c_str());
      std::fflush(stderr);
    };

    // 1. The scene.
    fs::path scene_dir = o->scene;
    {
      const auto t0 = Clock::now();
      if (!o->scene.empty()) {
        announce("scene " + o->scene.string() + " (given)");
        steps.push_back({"scene (given)", 0.0, o->scene.string()});
      } else {
        const fs::path spec_file = masa::scenes::scene_spec_path(o->preset, data);
        if (!fs::exists(spec_file)) masa::scenes::load_scene_spec(o->preset, data);  // throws the sim's message
        scene_dir = o->out / "scene";
        nlohmann::json key = scene_cache_key(spec_file, o->seed);
        if (!o->resimulate && cached_scene_matches(scene_dir, key)) {
          announce("scene " + o->preset + ": reusing " + scene_dir.string() + " (same spec, seed and simulator)");
          steps.push_back({"scene (cached)", seconds_since(t0), scene_dir.string()});
        } else {
          announce("simulating scene " + o->preset + " into " + scene_dir.string());
          masa::scenes::SimRequest req;
          req.scene = o->preset;
          req.out = scene_dir;
          req.spec_options.seed = o->seed;
          req.overwrite = true;
          req.data_dir = data;
          int last = -1;
          req.progress = [&](const std::string& stage, double f) {
            const int pct = static_cast<int>(f * 100);
            if (pct / 25 == last / 25 && pct != 100) return;
            last = pct;
            std::fprintf(stderr, "  sim: %s %d %% (%.1f s)\n", stage.c_str(), pct, seconds_since(t0));
          };
          masa::scenes::simulate_scene(req);
          key["truth_sha256"] = masa::offline::sha256_file(scene_dir / "truth.json");
          key["mixture_bytes"] = fs::file_size(scene_dir / "mixture.wav");
          std::ofstream(scene_dir / kCacheFile) << key.dump(2) << "\n";
          steps.push_back({"scene (simulated)", seconds_since(t0), scene_dir.string()});
        }
      }
    }
    const auto scene = masa::evaluation::load_scene(scene_dir);

    // Results of an earlier demo must not sit beside this one's: each set's run is replaced as it
    // completes, the rest is removed now.
    for (const char* stale : {"runs", "enhanced", "table.md", "table.json"}) fs::remove_all(o->out / stale);
    fs::create_directories(o->out / "enhanced");

    // 2. The sets, one after another.
    std::vector<masa::evaluation::SetScore> rows, beam_rows;
    for (size_t i = 0; i < sets.size(); ++i) {
      const std::string name = fs::path(sets[i]).stem().string();
      announce("set " + name + " on " + masa::evaluation::format_value(scene.duration_s, 1) + " s");
      const auto t0 = Clock::now();
      masa::evaluation::SetRunOptions run;
      run.overrides = overrides[i];
      run.with_pesq = !o->no_pesq;
      run.data_dir = data;
      const fs::path run_dir = o->out / "runs" / name;
      rows.push_back(masa::evaluation::run_and_score_set(scene, sets[i], run_dir, window, run));
      for (const auto& n : rows.back().notices) std::fprintf(stderr, "  notice: %s\n", n.c_str());
      const double t_run = rows.back().run_wall_s;
      // The same run's beam (its mono /jackaudio, before the enhancer), scored the same way: what
      // the enhancer adds or takes away.
      if (fs::exists(run_dir / "topics" / "jackaudio.wav")) {
        auto beam = masa::evaluation::score_run(scene, run_dir, window, {.with_pesq = !o->no_pesq, .stream = "jackaudio"});
        beam.set = name + " (beam only)";
        beam_rows.push_back(std::move(beam));
      }
      masa::report::write_report({run_dir, scene_dir, !o->no_figures});
      fs::copy_file(run_dir / "topics" / "jackaudio_filtered.wav", o->out / "enhanced" / (name + ".wav"),
                    fs::copy_options::overwrite_existing);
      // The agent that took longest: where the time goes when the demo is slow.
      const auto manifest = masa::report::read_run_manifest(run_dir);
      std::string slowest;
      double slowest_s = -1;
      for (const auto& [agent, st] : manifest["statistics"].items()) {
        const double s = st.value("process_total_s", 0.0);
        if (s > slowest_s) slowest_s = s, slowest = agent;
      }
      const double t_set = seconds_since(t0);
      char detail[256];
      std::snprintf(detail, sizeof detail, "run %.1f s (%.1fx real time), score + report %.1f s; slowest agent %s %.1f s", t_run,
                    t_run > 0 ? scene.duration_s / t_run : 0.0, t_set - t_run, slowest.c_str(), slowest_s);
      steps.push_back({"set " + name, t_set, detail});
      std::fprintf(stderr, "  %s: %s\n", name.c_str(), detail);
    }

    // 3. The table.
    announce("table");
    const double total_s = seconds_since(t_all);
    const auto ordering = masa::evaluation::check_paper_ordering(rows);
    // Beam-only rows follow the sets' (the ordering check reads the sets alone).
    std::vector<masa::evaluation::SetScore> table_rows = rows;
    table_rows.insert(table_rows.end(), beam_rows.begin(), beam_rows.end());
    std::ostringstream md;
    md << "### Scene " << (o->scene.empty() ? o->preset : o->scene.string()) << " (" << masa::evaluation::format_value(scene.duration_s, 1)
       << " s), window " << window.text << "\n\n";
    md << masa::evaluation::comparison_markdown(table_rows) << "\n";
    md << "\"paper\": the MASA paper's Table globalresults (its own 120-s car-horn recording, last 30 s); it has no "
          "DOACorrectionMix row.";
    bool pesq_missing = false;
    for (const auto& r : rows) pesq_missing = pesq_missing || !r.speech.pesq.available;
    if (pesq_missing && !rows.empty()) md << " PESQ n/a: " << rows.front().speech.pesq.reason << ".";
    md << "\n\n";
    if (ordering.evaluated) {
      md << "Paper's ordering: **" << (ordering.holds ? "holds" : "does not hold") << "**\n\n";
      for (const auto& l : ordering.lines) md << "- " << l << "\n";
      md << "\n";
    }
    md << "| step | wall (s) | detail |\n|---|---|---|\n";
    for (const auto& s : steps) md << "| " << s.name << " | " << masa::evaluation::format_value(s.wall_s, 1) << " | " << s.detail << " |\n";
    md << "| **total** | **" << masa::evaluation::format_value(total_s, 1) << "** | load average (1/5/15 min) at start " << load_at_start
       << ", at end " << load_average() << " |\n";

    nlohmann::json js = masa::evaluation::eval_json(rows, scene, window);
    js["beam_only"] = masa::evaluation::eval_json(beam_rows, scene, window)["sets"];
    js["paper_table"] = "globalresults";
    for (auto& s : js["sets"]) {
      if (const auto* p = masa::evaluation::paper_row(s["set"].get<std::string>()))
        s["paper"] = {{"doa_error_deg", p->doa_error_deg}, {"stoi", p->stoi}, {"pesq", p->pesq}, {"sdr_db", p->sdr_db}};
    }
    js["ordering"] = {{"evaluated", ordering.evaluated}, {"holds", ordering.holds}, {"lines", ordering.lines}};
    js["steps"] = nlohmann::json::array();
    for (const auto& s : steps) js["steps"].push_back({{"step", s.name}, {"wall_s", s.wall_s}, {"detail", s.detail}});
    js["total_wall_s"] = total_s;
    js["load_average"] = {{"start", load_at_start}, {"end", load_average()}};
    std::ofstream(o->out / "table.md") << md.str();
    std::ofstream(o->out / "table.json") << js.dump(2) << "\n";

    if (o->json) {
      std::cout << js.dump(2) << "\n";
    } else if (o->markdown) {
      std::cout << md.str();
    } else {
      std::cout << md.str() << "\nResults in " << o->out.string() << ": enhanced/*.wav, runs/SET/report/index.html (figures), "
                << "table.md, table.json\n";
    }
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("demo", "the main job: simulate the paper scene, run the four sets, print the table beside the paper's",
                      add_demo)
