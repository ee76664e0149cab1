// `masa coord SET` on a private JACK dummy server (3 capture ports): agents start in order and
// are awaited by their ready line, JACK inputs are connected explicitly, a killed agent comes
// back, `masa coord restart` works, SIGTERM stops all, and a SIGKILLed coordinator leaves no
// orphan.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <chrono>
#include <regex>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include <httplib.h>

#include "live_test_support.hpp"

using masa::testing::Child;

namespace {

const std::string kHost = MASA_TEST_HOST;
const std::string kSet = std::string(MASA_SOURCE_DIR) + "/tests/live/sets/LiveProbe.yaml";

// Gone, or a zombie nobody has reaped yet (an orphan's parent may be a non-reaping init).
bool alive(pid_t pid) {
  FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (f == nullptr) return false;
  char buf[512] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const char* close_paren = std::strrchr(buf, ')');
  return n > 0 && close_paren != nullptr && close_paren[1] == ' ' && close_paren[2] != 'Z';
}

// Reads coordinator lines until one matches `re`; returns the match or an empty result.
std::smatch wait_line(Child& c, const std::string& re, double seconds, std::string& line) {
  const std::regex r(re);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::smatch m;
  while (std::chrono::steady_clock::now() < end) {
    if (!c.read_line(line, std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count())) break;
    if (std::regex_search(line, m, r)) return m;
  }
  return {};
}

pid_t ready_pid(Child& c, const std::string& agent, double seconds) {
  std::string line;
  auto m = wait_line(c, "\\[coord\\] " + agent + " ready \\(pid ([0-9]+)", seconds, line);
  return m.empty() ? -1 : static_cast<pid_t>(std::stol(m[1].str()));
}

class Coord : public ::testing::Test {
 protected:
  void SetUp() override {
    masa::testing::use_loopback_dds();
    control_ = ::testing::TempDir() + "/coord-" + std::to_string(getpid()) + ".fifo";
  }
  masa::testing::JackDummyServer jack_;
  std::string control_;
};

}  // namespace

TEST_F(Coord, StartsConnectsRestartsAndStopsWithoutOrphans) {
  ASSERT_TRUE(jack_.ready());
  Child coord({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_});
  std::string line;
  std::set<pid_t> pids;
  for (const char* a : {"test_block_probe", "test_doa_source", "test_doa_sink"}) {
    const pid_t p = ready_pid(coord, a, 30);
    ASSERT_GT(p, 0) << a << "\n" << coord.read_rest(1);
    pids.insert(p);
  }
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] all agents ready", 10, line).empty()) << coord.output();
  // docs/decisions.md D1: the mic inputs were connected by the coordinator.
  EXPECT_NE(coord.output().find("[coord] connected system:capture_3 -> test_block_probe:input_3"), std::string::npos)
      << coord.output();
  // Agent logs are multiplexed with their prefix.
  if (coord.output().find("[test_doa_sink] ") == std::string::npos) {
    EXPECT_FALSE(wait_line(coord, "^\\[test_doa_sink\\] ", 10, line).empty()) << coord.output();
  }

  // A crash: the coordinator restarts the agent, which is ready again within 3 s.
  pid_t sink = -1;
  {
    std::smatch m;
    const std::string out = coord.output();
    std::regex r("\\[coord\\] test_doa_sink ready \\(pid ([0-9]+)");
    ASSERT_TRUE(std::regex_search(out, m, r));
    sink = static_cast<pid_t>(std::stol(m[1].str()));
  }
  const auto t0 = std::chrono::steady_clock::now();
  kill(sink, SIGKILL);
  const pid_t sink2 = ready_pid(coord, "test_doa_sink", 10);
  const double recovery = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_GT(sink2, 0) << coord.read_rest(1);
  EXPECT_NE(sink2, sink);
  EXPECT_LT(recovery, 3.0);
  std::printf("coordinator restarted a killed agent in %.2f s\n", recovery);
  pids.insert(sink2);

  // By hand.
  Child ask({kHost, "coord", "restart", "test_doa_source", "--control", control_});
  EXPECT_EQ(ask.wait(10), 0) << ask.read_rest(1);
  const pid_t src2 = ready_pid(coord, "test_doa_source", 10);
  ASSERT_GT(src2, 0) << coord.read_rest(1);
  pids.insert(src2);

  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(15), 0) << coord.read_rest(1);
  const std::string out = coord.read_rest(1);
  EXPECT_NE(out.find("[coord] SIGTERM: stopping all agents"), std::string::npos) << out;
  EXPECT_NE(out.find("[coord] all agents stopped"), std::string::npos) << out;
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "orphan pid " << p;
}

TEST_F(Coord, KilledCoordinatorLeavesNoOrphan) {
  ASSERT_TRUE(jack_.ready());
  Child coord({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_});
  std::vector<pid_t> pids;
  for (const char* a : {"test_block_probe", "test_doa_source", "test_doa_sink"}) {
    const pid_t p = ready_pid(coord, a, 30);
    ASSERT_GT(p, 0) << coord.read_rest(1);
    pids.push_back(p);
  }
  coord.signal(SIGKILL);
  coord.wait(5);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  bool any = true;
  while (any && std::chrono::steady_clock::now() < end) {
    any = false;
    for (pid_t p : pids) any = any || alive(p);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "orphan pid " << p;
}

// --dashboard: the coordinator's page shows the agents' topics and, per agent process, the
// statistics each publishes on /masa/stats (timing, xruns).
TEST(CoordDashboard, ShowsTheAgentsTopicsAndEachProcessesStatistics) {
  masa::testing::use_loopback_dds();
  const std::string control = ::testing::TempDir() + "/coord-dash-" + std::to_string(getpid()) + ".fifo";
  Child coord({kHost, "coord", std::string(MASA_SOURCE_DIR) + "/tests/live/sets/Messages.yaml", "--no-jack", "--dashboard",
               "--dashboard-port", "0", "--control", control});
  std::string line;
  const auto m = wait_line(coord, "\\[coord\\] dashboard: http://127\\.0\\.0\\.1:([0-9]+)/", 30, line);
  ASSERT_FALSE(m.empty()) << coord.read_rest(1);
  const int port = std::stoi(m[1].str());
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] all agents ready", 30, line).empty()) << coord.read_rest(1);
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(20, 0);
  std::string stream;
  auto has = [&](const std::string& s) { return stream.find(s) != std::string::npos; };
  cli.Get("/events", [&](const char* data, size_t n) {
    stream.append(data, n);
    return !(has("\"process\":\"test_doa_source\"") && has("\"process\":\"test_doa_sink\"") && has("\"type\":\"theta_est\""));
  });
  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(15), 0) << coord.read_rest(1);
  EXPECT_TRUE(has("\"type\":\"theta_est\"")) << stream.substr(0, 800);
  EXPECT_TRUE(has("\"process\":\"test_doa_source\"")) << stream.substr(0, 800);
  EXPECT_TRUE(has("\"process\":\"test_doa_sink\"")) << stream.substr(0, 800);
  EXPECT_TRUE(has("\"name\":\"test_doa_sink\"")) << stream.substr(0, 800);
  EXPECT_TRUE(has("\"xruns\":0")) << stream.substr(0, 800);
}

// --tmux: one pane per agent (on a private tmux server), titled with the agent's name and
// following its log; the session goes when the coordinator stops.
TEST(CoordTmux, OnePanePerAgentFollowingItsLog) {
  if (std::system("command -v tmux > /dev/null 2>&1") != 0) GTEST_SKIP() << "tmux not installed";
  masa::testing::use_loopback_dds();
  const std::string socket = "masa-test-" + std::to_string(getpid());
  const std::string control = ::testing::TempDir() + "/coord-tmux-" + std::to_string(getpid()) + ".fifo";
  Child coord({kHost, "coord", std::string(MASA_SOURCE_DIR) + "/tests/live/sets/Messages.yaml", "--no-jack", "--tmux",
               "--tmux-socket", socket, "--control", control});
  std::string line;
  const auto m = wait_line(coord, "\\[coord\\] tmux: one pane per agent, logs in (\\S+);", 30, line);
  ASSERT_FALSE(m.empty()) << coord.read_rest(1);
  const std::string logs = m[1].str();
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] all agents ready", 30, line).empty()) << coord.read_rest(1);
  auto tmux_out = [&](const std::string& args) {
    std::string out;
    FILE* p = popen(("tmux -L " + socket + " " + args + " 2>&1").c_str(), "r");
    char buf[512];
    while (p != nullptr && std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    if (p != nullptr) pclose(p);
    return out;
  };
  const std::string panes = tmux_out("list-panes -t masa-Messages -F '#{pane_title} #{pane_start_command}'");
  EXPECT_NE(panes.find("test_doa_source \"tail -n +1 -F"), std::string::npos) << panes;
  EXPECT_NE(panes.find("test_doa_sink \"tail -n +1 -F"), std::string::npos) << panes;
  // The agents' lines go to their logs (and panes), not to the coordinator's output.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::ifstream log(logs + "/test_doa_sink.log");
  std::string content((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(content.find("test_doa_sink: running"), std::string::npos) << content;
  EXPECT_EQ(coord.output().find("[test_doa_sink] "), std::string::npos) << coord.output();
  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(15), 0) << coord.read_rest(1);
  EXPECT_NE(tmux_out("has-session -t masa-Messages; echo rc=$?").find("rc=1"), std::string::npos);
  std::system(("tmux -L " + socket + " kill-server 2>/dev/null; rm -rf " + logs).c_str());
}

TEST(CoordCli, BadInput) {
  {
    Child c({kHost, "coord", "NoSuchSet"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("NoSuchSet"), std::string::npos) << c.output();
  }
  {
    Child c({kHost, "coord", "restart", "x", "--control", "/nonexistent/fifo"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("no coordinator is running (control FIFO /nonexistent/fifo not open)"), std::string::npos)
        << c.output();
  }
  {
    Child c({kHost, "coord", "restart"});
    EXPECT_EQ(c.wait(20), 2);
  }
}
