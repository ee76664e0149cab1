#pragma once
// What `masa agent` and `masa live` share: run a graph under the live executor until SIGINT /
// SIGTERM (or a duration), print one readiness line for the coordinator, report statistics.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/live/live_executor.hpp"

namespace masa::cli {

// The line a process prints on stdout once its JACK ports exist and its agents run; the
// coordinator waits for it instead of sleeping.
inline constexpr const char* kReadyPrefix = "MASA_READY ";

struct LiveHostOptions {
  std::string name;                    // for the ready line and logs
  double duration_s = 0;               // 0 = until a signal
  std::vector<std::string> connect_inputs;  // JACK ports to connect to input_1.. in order
  bool json = false;                   // statistics as JSON on stdout at the end
  double status_interval_s = 0;        // > 0: a status line on stderr this often
  std::function<nlohmann::json()> transport_stats;  // merged into the statistics as "transport"
  // Called with the statistics every stats_interval_s while running (/masa/stats over DDS).
  std::function<void(const nlohmann::json&)> publish_stats;
  double stats_interval_s = 1.0;
};

// Blocks SIGINT/SIGTERM in this thread so every thread started later inherits the mask; the
// host then waits for them with sigtimedwait. Call before creating any thread (DDS, JACK).
void block_stop_signals();

// Starts `exec` (already constructed on `graph`), runs, stops. Returns the exit code.
int run_live(live::LiveExecutor& exec, const rt::ConfigureContext& ctx, const LiveHostOptions& options);

}  // namespace masa::cli
