// `masa dashboard` with no --run listens to the live system over DDS: a /theta published by
// another process on the same (loopback, private) domain shows up in the page's event stream.
#include <gtest/gtest.h>
#include <httplib.h>

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <thread>

#include "live_test_support.hpp"
#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"
#include "masa/subprocess/subprocess.hpp"


namespace {
// A program started in the background (libs/subprocess: an argument vector, no shell) with its
// merged output read from a pipe. Each test stops what it started by its id: a pattern
// (pkill -f) would also stop the dashboard of a test running beside it.
struct Background {
  pid_t pid = -1;
  int fd = -1;
  std::string out;
  void drain() {
    char buf[4096];
    for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) out.append(buf, static_cast<size_t>(n));
  }
  void stop() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
      pid = -1;
    }
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  ~Background() { stop(); }
};

void start_background(Background& b, const std::vector<std::string>& argv) {
  const auto s = masa::subprocess::spawn(argv);
  b.pid = s.pid;
  b.fd = s.output_fd;
}

// Starts `masa dashboard` (live over DDS); returns its port, or 0 when it did not report its
// address within 10 s.
int start_live_dashboard(Background& b) {
  start_background(b, {MASA_BINARY, "dashboard", "--port", "0", "--exit-after", "40"});
  const std::regex address("dashboard: http://127\\.0\\.0\\.1:([0-9]+)/");
  for (int i = 0; i < 200; ++i) {
    pollfd p{b.fd, POLLIN, 0};
    ::poll(&p, 1, 50);
    b.drain();
    std::smatch m;
    if (std::regex_search(b.out, m, address)) return std::stoi(m[1]);
  }
  return 0;
}
}  // namespace

TEST(DashboardLive, ShowsThetaPublishedOverDds) {
  masa::testing::use_loopback_dds();
  Background dashboard;
  const int port = start_live_dashboard(dashboard);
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
  dashboard.stop();
  EXPECT_TRUE(seen) << stream.substr(0, 400);
  EXPECT_NE(stream.find("\"value\":12.5"), std::string::npos);
  EXPECT_NE(stream.find("live (DDS domain"), std::string::npos);
}

// A live process publishes its statistics on /masa/stats once a second; the dashboard shows
// them per process (the agents' timing table), with the process's JACK periods and xruns.
TEST(DashboardLive, ShowsTheStatisticsOfALiveProcess) {
  masa::testing::use_loopback_dds();
  const std::string tag = std::to_string(::getpid());
  Background dashboard;
  const int port = start_live_dashboard(dashboard);
  ASSERT_GT(port, 0) << "dashboard did not start";
  const std::string client = "stats_probe_" + tag;
  Background agent;
  start_background(agent, {MASA_BINARY, "agent", "doaoptimizer_dummy", "--no-jack", "--duration", "30", "--client", client});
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
  dashboard.stop();
  agent.stop();
  EXPECT_GE(seen, 2) << stream.substr(0, 600);
  // The event names the agent and carries its timing and the process's xruns.
  EXPECT_NE(stream.find("\"name\":\"doaoptimizer_dummy\""), std::string::npos) << stream.substr(0, 600);
  EXPECT_NE(stream.find("\"xruns\":0"), std::string::npos) << stream.substr(0, 600);
  EXPECT_NE(stream.find("\"mean_us\":"), std::string::npos) << stream.substr(0, 600);
}
