#include "live_host.hpp"

#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>

#include <unistd.h>

#include <spdlog/spdlog.h>

#include "command_registry.hpp"

namespace masa::cli {

void block_stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

namespace {

// Waits up to `seconds` for SIGINT/SIGTERM; returns the signal or 0 on timeout.
int wait_stop_signal(double seconds) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  timespec ts{static_cast<time_t>(seconds), static_cast<long>((seconds - static_cast<double>(static_cast<time_t>(seconds))) * 1e9)};
  const int sig = sigtimedwait(&set, nullptr, &ts);
  return sig > 0 ? sig : 0;
}

std::string summary_line(const nlohmann::json& st) {
  std::string s = "periods " + std::to_string(st["periods"].get<uint64_t>()) + ", xruns " + std::to_string(st["xruns"].get<uint64_t>());
  for (const auto& a : st["agents"]) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "; %s: %llu blocks, %.3f ms mean, %.3f ms max, %llu dropped periods, %llu msgs in, %llu out",
                  a["name"].get<std::string>().c_str(), static_cast<unsigned long long>(a["process_calls"].get<uint64_t>()),
                  a["process_ms_mean"].get<double>(), a["process_ms_max"].get<double>(),
                  static_cast<unsigned long long>(a["dropped_periods"].get<uint64_t>()),
                  static_cast<unsigned long long>(a["messages_received"].get<uint64_t>()),
                  static_cast<unsigned long long>(a["messages_published"].get<uint64_t>()));
    s += buf;
  }
  return s;
}

}  // namespace

int run_live(live::LiveExecutor& exec, const rt::ConfigureContext& ctx, const LiveHostOptions& o) {
  exec.start(ctx);
  for (size_t k = 0; k < o.connect_inputs.size() && k < exec.input_ports().size(); ++k) {
    const std::string err = exec.connect(o.connect_inputs[k], exec.input_ports()[k]);
    if (!err.empty()) {
      exec.stop();
      throw rt::ConfigError(err);
    }
  }
  nlohmann::json ready{{"name", o.name},     {"client", exec.client_name()}, {"inputs", exec.input_ports()},
                       {"outputs", exec.output_ports()}, {"pid", static_cast<int>(getpid())}};
  std::cout << kReadyPrefix << ready.dump() << std::endl;
  spdlog::info("{}: running (JACK client {}); Ctrl-C stops", o.name, exec.client_name());
  double left = o.duration_s > 0 ? o.duration_s : 1e300;
  const double slice = 0.1;
  double since_status = 0, since_stats = 0;
  int sig = 0;
  while (left > 0 && !exec.jack_shut_down()) {
    const double step = std::min(slice, left);
    sig = wait_stop_signal(step);
    if (sig != 0) break;
    left -= step;
    since_status += step;
    since_stats += step;
    if (o.publish_stats && since_stats >= o.stats_interval_s - 1e-9) {
      since_stats = 0;
      o.publish_stats(exec.statistics());
    }
    if (o.status_interval_s > 0 && since_status >= o.status_interval_s) {
      since_status = 0;
      spdlog::info("{}: {}", o.name, summary_line(exec.statistics()));
    }
  }
  const bool jack_died = exec.jack_shut_down();
  exec.stop();
  auto st = exec.statistics();
  if (o.transport_stats) st["transport"] = o.transport_stats();
  spdlog::info("{}: stopped{}; {}", o.name, sig ? (sig == SIGINT ? " (SIGINT)" : " (SIGTERM)") : "", summary_line(st));
  if (o.json) std::cout << st.dump(2) << std::endl;
  if (jack_died) {
    spdlog::error("{}: the JACK server went away", o.name);
    return kExitBadInput;
  }
  return kExitOk;
}

}  // namespace masa::cli
