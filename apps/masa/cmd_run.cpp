// masa run SET --input WAV --out DIR [--set agent.param=value]...
#include <cstdio>
#include <iostream>

#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "dashboard_server.hpp"
#include "offline_run.hpp"

#include <chrono>
#include <csignal>
#include <thread>

namespace {

volatile std::sig_atomic_t stop_serving = 0;

std::function<int()> add_run(CLI::App& app) {
  auto req = std::make_shared<masa::cli::OfflineRunRequest>();
  auto json = std::make_shared<bool>(false);
  app.add_option("set", req->set, "agent set: a name from configs/sets/ or a YAML path")->required();
  app.add_option("-i,--input", req->input, "multichannel WAV, one channel per mic (48 kHz; other rates are resampled)")->required();
  app.add_option("-o,--out", req->out, "result directory (written whole or not at all)")->required();
  app.add_option("--set", req->overrides, "override a parameter: AGENT.PARAM=VALUE (repeatable)");
  app.add_flag("--overwrite", req->overwrite, "replace an existing result directory");
  app.add_flag("--json", *json, "print the manifest as JSON");
  auto dashboard = std::make_shared<bool>(false);
  auto port = std::make_shared<int>(8765);
  app.add_flag("--dashboard", *dashboard, "serve the live browser view while running, and after it until Ctrl-C");
  app.add_option("--dashboard-port", *port, "port of the dashboard (0 = any free port)")->capture_default_str();
  app.footer("Writes DIR/audio/*.wav (every audio output), DIR/topics/*.jsonl (every topic) and DIR/manifest.json.");
  return [=] {
    std::unique_ptr<masa::cli::EventHub> hub;
    std::unique_ptr<masa::cli::DashboardServer> server;
    if (*dashboard) {
      hub = std::make_unique<masa::cli::EventHub>();
      server = std::make_unique<masa::cli::DashboardServer>(*hub, "127.0.0.1", *port);
      server->start();
      std::printf("dashboard: %s\n", server->url().c_str());
      std::fflush(stdout);
      hub->push({{"type", "meta"}, {"t", 0.0}, {"set", req->set}});
      req->on_message = [h = hub.get()](const std::string& topic, double t, const nlohmann::json& msg) {
        if (auto e = masa::cli::dashboard_event(topic, t, msg)) h->push(*e);
      };
    }
    const auto manifest = masa::cli::run_offline(*req);
    if (hub) {
      hub->push(masa::cli::stats_event(manifest["statistics"], manifest["input"]["seconds"].get<double>()));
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
