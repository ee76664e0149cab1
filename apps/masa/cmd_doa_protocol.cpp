// masa doa-protocol --scene DIR: the paper's good-run protocol for the DOA correction (issue 10).
#include <cstdio>
#include <fstream>
#include <iostream>

#include "command_registry.hpp"
#include "masa/evaluation/doa_protocol.hpp"
#include "masa/offline/offline_run.hpp"
#include "masa/runtime/agent.hpp"

namespace {

namespace fs = std::filesystem;
using masa::evaluation::Injection;

std::function<int()> add_doa_protocol(CLI::App& app) {
  struct Options {
    fs::path scene, json_out, data_dir;
    std::string injection = "start";
    masa::evaluation::ProtocolOptions p;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--scene", o->scene, "scene directory (docs/scene_format.md), e.g. the one `masa demo` caches")->required();
  app.add_option("--set", o->p.set, "agent set with a doaoptimizer")->capture_default_str();
  app.add_option("--quality", o->p.qualities, "quality types, comma separated (sdr, stoi)")->delimiter(',')->capture_default_str();
  app.add_option("--th", o->p.hops, "t_h values (s): doaoptimizer.wait_for_qual and onlinesqa.hop")->delimiter(',')->capture_default_str();
  app.add_option("--eta", o->p.etas, "learning rates η")->delimiter(',')->capture_default_str();
  app.add_option("--errors", o->p.errors, "initial θ_est errors (degrees)")->delimiter(',')->capture_default_str();
  app.add_option("--runs", o->p.runs, "runs per error (start offset and sensor-noise seed vary)")->capture_default_str();
  app.add_option("--offset-step", o->p.offset_step_s, "run k starts k·step seconds into the scene")->capture_default_str();
  app.add_option("--inject", o->injection, "where the error enters: start (the initial θ_est: doaoptimizer.initial_doa) or soundloc (θ_est biased for the whole run)")
      ->check(CLI::IsMember({"start", "soundloc"}))
      ->capture_default_str();
  app.add_option("--good-within", o->p.good_within_deg, "a run is good when its scored RMS error is within this (degrees)")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  app.add_option("--converge-share", o->p.converge_share,
                 "share of each run's θ_corr values (the first ones) left unscored while it converges")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  app.add_option("--set-param", o->p.overrides, "extra override AGENT.PARAM=VALUE for every run (repeatable)");
  app.add_option("-j,--jobs", o->p.jobs, "worker threads")->capture_default_str();
  app.add_option("--json", o->json_out, "also write the report (every run's RMS) as JSON to this file");
  app.add_option("--data-dir", o->data_dir, "where configs/ and models/ are (default: the installed data)");
  app.add_flag("-q,--quiet", o->quiet, "no line per run on stderr");
  app.footer(
      "Each run: the scene's mixture from k·offset-step on (all runs equally long) plus a fresh white sensor noise at the "
      "scene's sensor SNR (seeded per run), the error on alternating sides, the set through the offline executor. A run is "
      "good when the RMS error of the last 3/4 of its /theta values is within ±5°. Prints Markdown tables ranked by the "
      "average number of good runs (the paper's Table of t_h and η).");
  return [o] {
    o->p.injection = o->injection == "start" ? Injection::Start : Injection::Soundloc;
    o->p.data_dir = o->data_dir;
    const masa::evaluation::Scene scene = masa::evaluation::load_scene(o->scene);
    const auto cases = masa::evaluation::protocol_cases(o->p, scene.duration_s);
    if (!o->json_out.empty()) {
      const fs::path parent = fs::absolute(o->json_out).parent_path();
      if (!fs::is_directory(parent)) throw masa::rt::ConfigError("--json " + o->json_out.string() + ": folder " + parent.string() + " does not exist");
    }
    std::fprintf(stderr, "doa-protocol: %zu runs of %.1f s on %d thread(s)\n", cases.size(),
                 scene.duration_s - (o->p.runs - 1) * o->p.offset_step_s, o->p.jobs);
    const bool quiet = o->quiet;
    const auto results = masa::evaluation::run_protocol(scene, o->p, cases, [quiet](const masa::evaluation::ProtocolResult& r, size_t i) {
      if (quiet) return;
      std::fprintf(stderr, "  #%zu %s t_h %.2f η %.2f error %+.0f° offset %.1f s: RMS %.2f° (%d θ_corr)%s\n", i, r.c.quality.c_str(),
                   r.c.hop, r.c.eta, r.c.signed_error, r.c.offset_s, r.rms_deg, r.theta_values, r.good ? " good" : "");
    });
    const auto report = masa::evaluation::protocol_json(scene, o->p, results);
    if (!o->json_out.empty()) {
      const fs::path tmp = o->json_out.string() + ".partial";
      {
        std::ofstream f(tmp);
        f << report.dump(1) << "\n";
        if (!f) throw masa::rt::ConfigError(tmp.string() + ": cannot write");
      }
      fs::rename(tmp, o->json_out);
    }
    std::cout << masa::evaluation::protocol_markdown(report);
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("doa-protocol", "the paper's good-run protocol for the DOA correction (errors × runs × t_h × η)", add_doa_protocol)
