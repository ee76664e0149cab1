// masa dashboard [--run DIR]: the browser view on localhost, of the live system over DDS or of
// a recorded run (replayed at real speed or at once).
#include <csignal>
#include <cstdio>
#include <thread>

#include "command_registry.hpp"
#include "masa/dashboard/dashboard_server.hpp"
#include "masa/runtime/agent.hpp"

namespace {

volatile std::sig_atomic_t stop_requested = 0;

bool should_stop(std::chrono::steady_clock::time_point t0, double exit_after) {
  return stop_requested ||
         (exit_after > 0 && std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(exit_after));
}

int serve_live(const std::string& host, int port, double exit_after) {
  masa::dashboard::LiveDashboard dash(host, port);
  dash.start();
  std::printf("dashboard: %s (live, DDS domain %d; Ctrl-C to stop)\n", dash.url().c_str(), dash.domain());
  std::fflush(stdout);
  std::signal(SIGINT, [](int) { stop_requested = 1; });
  std::signal(SIGTERM, [](int) { stop_requested = 1; });
  const auto t0 = std::chrono::steady_clock::now();
  while (!should_stop(t0, exit_after)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  dash.stop();
  return masa::cli::kExitOk;
}

std::function<int()> add_dashboard(CLI::App& app) {
  struct Options {
    std::string run_dir, scene, host = "127.0.0.1";
    int port = 8765;
    double speed = 1.0;
    bool at_once = false;
    double exit_after = 0;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--run", o->run_dir, "replay a directory written by `masa run` (default: listen to the live system over DDS)");
  app.add_option("--scene", o->scene, "scene directory with truth.json (default: the input's folder)");
  app.add_option("--host", o->host, "address to listen on (loopback by default)")->capture_default_str();
  app.add_option("--port", o->port, "port (0 = any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  app.add_option("--speed", o->speed, "replay speed (1 = real time)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--at-once", o->at_once, "send the whole run at once instead of at real speed");
  app.add_option("--exit-after", o->exit_after, "stop serving after this many seconds (0 = at Ctrl-C)");
  return [=] {
    if (o->run_dir.empty()) return serve_live(o->host, o->port, o->exit_after);
    if (!std::filesystem::exists(std::filesystem::path(o->run_dir) / "manifest.json")) {
      throw masa::rt::ConfigError(o->run_dir + ": not a run directory (no manifest.json; make one with `masa run`)");
    }
    masa::dashboard::EventHub hub;
    masa::dashboard::DashboardServer server(hub, o->host, o->port);
    server.start();
    std::printf("dashboard: %s (Ctrl-C to stop)\n", server.url().c_str());
    std::fflush(stdout);
    std::signal(SIGINT, [](int) { stop_requested = 1; });
    std::signal(SIGTERM, [](int) { stop_requested = 1; });
    std::optional<std::filesystem::path> scene;
    if (!o->scene.empty()) scene = o->scene;
    std::exception_ptr failure;
    std::thread feeder([&] {
      try {
        masa::dashboard::replay_run(o->run_dir, hub, o->at_once ? 0.0 : o->speed, scene);
      } catch (...) {
        failure = std::current_exception();
        stop_requested = 1;
      }
    });
    const auto t0 = std::chrono::steady_clock::now();
    while (!should_stop(t0, o->exit_after)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    hub.close();
    feeder.join();
    server.stop();
    if (failure) std::rethrow_exception(failure);
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("dashboard", "live browser view of a run (θ_est, θ_corr, quality, class, timing)", add_dashboard)
