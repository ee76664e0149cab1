// masa run SET --input WAV --out DIR [--set agent.param=value]...
// masa run SET --input-list FILE | --input-dir DIR --out DIR [-j N] [--skip-existing]: many recordings.
#include <cstdio>
#include <iostream>

#include <spdlog/spdlog.h>

#include "masa/offline/batch_run.hpp"
#include "command_registry.hpp"
#include "masa/dashboard/dashboard_server.hpp"
#include "masa/offline/offline_run.hpp"
#include "masa/runtime/set_config.hpp"

#include <chrono>
#include <csignal>
#include <thread>

namespace {

volatile std::sig_atomic_t stop_serving = 0;

std::function<int()> add_run(CLI::App& app) {
  auto req = std::make_shared<masa::offline::OfflineRunRequest>();
  auto json = std::make_shared<bool>(false);
  app.add_option("set", req->set, "agent set: a name from configs/sets/ or a YAML path")->required();
  auto batch = std::make_shared<masa::offline::BatchRequest>();
  // Exactly one of the three (a usage error otherwise).
  auto* inputs = app.add_option_group("input", "what to run on: one of");
  inputs->add_option("-i,--input", req->input, "multichannel WAV, one channel per mic (48 kHz; other rates are resampled)");
  inputs->add_option("--input-list", batch->input_list,
                     "many recordings: a file of paths, one per line (relative ones from the list's folder; '#' comments)");
  inputs->add_option("--input-dir", batch->input_dir, "many recordings: every .wav/.flac in this folder");
  inputs->require_option(1);
  app.add_option("-o,--out", req->out,
                 "result directory (written whole or not at all); with many recordings, the folder of their result "
                 "directories (one per recording, named by its file's stem) and summary.md/.json")
      ->required();
  app.add_option("-j,--jobs", batch->jobs, "many recordings: how many run at once (one process each)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_flag("--skip-existing", batch->skip_existing, "many recordings: do not run again those whose result directory is complete");
  app.add_option("--set", req->overrides, "override a parameter: AGENT.PARAM=VALUE (repeatable)");
  app.add_flag("--overwrite", req->overwrite, "replace an existing result directory");
  app.add_flag("--json", *json, "print the manifest as JSON");
  auto dashboard = std::make_shared<bool>(false);
  auto port = std::make_shared<int>(8765);
  app.add_flag("--dashboard", *dashboard, "serve the live browser view while running, and after it until Ctrl-C");
  app.add_option("--dashboard-port", *port, "port of the dashboard (0 = any free port)")->capture_default_str();
  app.footer("Writes DIR/audio/*.wav (every audio output), DIR/topics/*.jsonl (every topic) and DIR/manifest.json.");
  return [=] {
    if (!batch->input_list.empty() || !batch->input_dir.empty()) {
      if (*dashboard) throw masa::rt::ConfigError("--dashboard: one recording at a time (not with --input-list/--input-dir)");
      batch->set = req->set;
      batch->out = req->out;
      batch->overrides = req->overrides;
      batch->overwrite = req->overwrite;
      const auto summary = masa::offline::run_batch(*batch, [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); });
      if (*json) std::cout << summary.dump(2) << "\n";
      std::printf("%d ok, %d failed, %d skipped; %.1f s of audio in %.1f s → %s\n", summary["ok"].get<int>(),
                  summary["failed"].get<int>(), summary["skipped"].get<int>(), summary["audio_seconds"].get<double>(),
                  summary["wall_seconds"].get<double>(), (req->out / "summary.md").string().c_str());
      return summary["failed"].get<int>() == 0 ? masa::cli::kExitOk : masa::cli::kExitBadInput;
    }
    std::unique_ptr<masa::dashboard::EventHub> hub;
    std::unique_ptr<masa::dashboard::DashboardServer> server;
    if (*dashboard) {
      hub = std::make_unique<masa::dashboard::EventHub>();
      server = std::make_unique<masa::dashboard::DashboardServer>(*hub, "127.0.0.1", *port);
      server->start();
      std::printf("dashboard: %s\n", server->url().c_str());
      std::fflush(stdout);
      hub->push({{"type", "meta"}, {"t", 0.0}, {"set", req->set}});
      req->on_message = [h = hub.get()](const std::string& topic, double t, const nlohmann::json& msg) {
        if (auto e = masa::dashboard::dashboard_event(topic, t, msg)) h->push(*e);
      };
    }
    const auto manifest = masa::offline::run_offline(*req);
    if (hub) {
      hub->push(masa::dashboard::stats_event(manifest["statistics"], manifest["input"]["seconds"].get<double>()));
      hub->push({{"type", "end"}, {"t", manifest["input"]["seconds"]}});
    }
    if (*json) {
      std::cout << manifest.dump(2) << "\n";
    } else {
      std::printf("%s: %.1f s of audio in %.2f s (real-time factor %.4f) → %s\n", manifest["set"]["name"].get<std::string>().c_str(),
                  manifest["input"]["seconds"].get<double>(), manifest["wall_seconds"].get<double>(),
                  manifest["real_time_factor"].get<double>(), req->out.string().c_str());
    }
    if (server) {
      std::printf("dashboard still serving at %s — Ctrl-C to stop\n", server->url().c_str());
      std::fflush(stdout);
      std::signal(SIGINT, [](int) { stop_serving = 1; });
      std::signal(SIGTERM, [](int) { stop_serving = 1; });
      while (!stop_serving) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      server->stop();
    }
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("run", "run an agent set on a recording with the offline executor", add_run)
