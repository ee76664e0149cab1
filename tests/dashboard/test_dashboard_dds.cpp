// `masa dashboard` with no --run listens to the live system over DDS: a /theta published by
// another process on the same (loopback, private) domain shows up in the page's event stream.
#include <gtest/gtest.h>
#include <httplib.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "live_test_support.hpp"
#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"

namespace fs = std::filesystem;

namespace {
// Starts a command in the background, logging to `log`; returns its process id (0 on failure).
// Each test stops what it started by that id: a pattern (pkill -f) would also stop the
// dashboard of a test running beside it.
pid_t start_background(const std::string& command, const fs::path& log) {
  const fs::path pid_file = log.string() + ".pid";
  if (std::system((command + " > " + log.string() + " 2>&1 & echo $! > " + pid_file.string()).c_str()) != 0) return 0;
  std::ifstream in(pid_file);
  pid_t pid = 0;
  in >> pid;
  fs::remove(pid_file);
  return pid;
}

void stop(pid_t pid) {
  if (pid > 0) ::kill(pid, SIGTERM);
}

// Starts `masa dashboard` (live over DDS) in the background, logging to `log`; returns its port
// (0 when it did not report its address within 10 s) and sets pid.
int start_live_dashboard(const fs::path& log, pid_t& pid) {
  pid = start_background(std::string(MASA_BINARY) + " dashboard --port 0 --exit-after 40", log);
  if (pid <= 0) return 0;
  for (int i = 0; i < 200; ++i) {
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    std::smatch m;
    const std::string text = s.str();
    if (std::regex_search(text, m, std::regex("dashboard: http://127\\.0\\.0\\.1:([0-9]+)/"))) return std::stoi(m[1]);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}
}  // namespace

TEST(DashboardLive, ShowsThetaPublishedOverDds) {
  masa::testing::use_loopback_dds();
  const fs::path log = fs::temp_directory_path() / ("masa_dash_dds_" + std::to_string(::getpid()) + ".log");
  pid_t dashboard = 0;
  const int port = start_live_dashboard(log, dashboard);
  if (port <= 0) stop(dashboard);
  ASSERT_GT(port, 0) << "dashboard did not start";

  masa::dds::DdsTransport dds;
  const int w = dds.add_writer("/theta", masa::msg::Float32::kRosType);
  dds.start();
  std::atomic<bool> seen{false};
  std::thread publisher([&] {
    masa::msg::Float32 m;
    m.data = 12.5f;
    for (int i = 0; i < 200 && !seen; ++i) {
      if (dds.matched_readers(w) > 0) dds.write(w, &m);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(15, 0);
  std::string stream;
  cli.Get("/events", [&](const char* data, size_t n) {
    stream.append(data, n);
    if (stream.find("\"type\":\"theta\"") != std::string::npos) seen = true;
    return !seen.load();
  });
  publisher.join();
  dds.stop();
  stop(dashboard);
  fs::remove(log);
  EXPECT_TRUE(seen) << stream.substr(0, 400);
  EXPECT_NE(stream.find("\"value\":12.5"), std::string::npos);
  EXPECT_NE(stream.find("live (DDS domain"), std::string::npos);
}

// A live process publishes its statistics on /masa/stats once a second; the dashboard shows
// them per process (the agents' timing table), with the process's JACK periods and xruns.
TEST(DashboardLive, ShowsTheStatisticsOfALiveProcess) {
  masa::testing::use_loopback_dds();
  const std::string tag = std::to_string(::getpid());
  const fs::path log = fs::temp_directory_path() / ("masa_dash_stats_" + tag + ".log");
  const fs::path agent_log = fs::temp_directory_path() / ("masa_dash_stats_agent_" + tag + ".log");
  pid_t dashboard = 0;
  const int port = start_live_dashboard(log, dashboard);
  if (port <= 0) stop(dashboard);
  ASSERT_GT(port, 0) << "dashboard did not start";
  const std::string client = "stats_probe_" + tag;
  const pid_t agent = start_background(
      std::string(MASA_BINARY) + " agent doaoptimizer_dummy --no-jack --duration 30 --client " + client, agent_log);
  if (agent <= 0) stop(dashboard);
  ASSERT_GT(agent, 0);
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(20, 0);
  std::string stream;
  int seen = 0;
  const std::string needle = "\"process\":\"" + client + "\"";
  cli.Get("/events", [&](const char* data, size_t n) {
    stream.append(data, n);
    seen = 0;
    for (size_t at = stream.find(needle); at != std::string::npos; at = stream.find(needle, at + 1)) ++seen;
    return seen < 2;
  });
  stop(dashboard);
  stop(agent);
  EXPECT_GE(seen, 2) << stream.substr(0, 600);
  // The event names the agent and carries its timing and the process's xruns.
  EXPECT_NE(stream.find("\"name\":\"doaoptimizer_dummy\""), std::string::npos) << stream.substr(0, 600);
  EXPECT_NE(stream.find("\"xruns\":0"), std::string::npos) << stream.substr(0, 600);
  EXPECT_NE(stream.find("\"mean_us\":"), std::string::npos) << stream.substr(0, 600);
  fs::remove(log);
  fs::remove(agent_log);
}
