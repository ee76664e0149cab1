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
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include <httplib.h>

#include "live_test_support.hpp"
#include "masa/audio_io/wav_file.hpp"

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
// statistics each publishes on /masa/stats (timing, xruns). With --secure every agent and the
// dashboard are participants of one keystore: the same page, over DDS Security.
static void dashboard_shows_the_set(const std::vector<std::string>& extra) {
  masa::testing::use_loopback_dds();
  const std::string control = ::testing::TempDir() + "/coord-dash-" + std::to_string(getpid()) + ".fifo";
  std::vector<std::string> argv{kHost, "coord", std::string(MASA_SOURCE_DIR) + "/tests/live/sets/Messages.yaml", "--no-jack",
                                "--dashboard", "--dashboard-port", "0", "--control", control};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Child coord(argv);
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

TEST(CoordDashboard, ShowsTheAgentsTopicsAndEachProcessesStatistics) { dashboard_shows_the_set({}); }

TEST(CoordDashboard, ShowsTheSameOverDdsSecurity) {
  const std::string keys = ::testing::TempDir() + "/coord-keys-" + std::to_string(getpid());
  std::filesystem::remove_all(keys);
  Child make({kHost, "keystore", keys});
  ASSERT_EQ(make.wait(30), 0) << make.read_rest(1);
  dashboard_shows_the_set({"--secure", keys});
  std::filesystem::remove_all(keys);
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

namespace {
// The connections of a JACK port, by name.
std::set<std::string> connections_of(const std::string& port) {
  jack_status_t st{};
  jack_client_t* c = jack_client_open("masa-test-query", JackNoStartServer, &st);
  std::set<std::string> out;
  if (c == nullptr) return out;
  if (jack_port_t* p = jack_port_by_name(c, port.c_str())) {
    if (const char** conns = jack_port_get_all_connections(c, p)) {
      for (const char** q = conns; *q != nullptr; ++q) out.insert(*q);
      jack_free(conns);
    }
  }
  jack_client_close(c);
  return out;
}

bool rewire(const std::string& from_old, const std::string& from_new, const std::string& to) {
  jack_status_t st{};
  jack_client_t* c = jack_client_open("masa-test-rewire", JackNoStartServer, &st);
  if (c == nullptr) return false;
  const bool ok = jack_disconnect(c, from_old.c_str(), to.c_str()) == 0 && jack_connect(c, from_new.c_str(), to.c_str()) == 0;
  jack_client_close(c);
  return ok;
}
}  // namespace

// A crashing agent comes back after 0.5 s, 1 s, 2 s (not in a tight loop), and with the JACK
// connections its ports had — here one changed by hand after the coordinator made it.
TEST_F(Coord, RestartsBackOffAndRestoreTheAgentsConnections) {
  ASSERT_TRUE(jack_.ready());
  Child coord({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_});
  std::string line;
  pid_t probe = ready_pid(coord, "test_block_probe", 30);
  ASSERT_GT(probe, 0) << coord.read_rest(1);
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] all agents ready", 30, line).empty()) << coord.output();
  ASSERT_TRUE(rewire("system:capture_1", "system:capture_3", "test_block_probe:input_1"));
  ASSERT_FALSE(wait_line(coord, "remembered the JACK connections of test_block_probe: .*input_1 <- system:capture_3;", 10,
                         line)
                   .empty())
      << coord.output();
  for (const char* delay : {"0.5 s \\(crash 1 ", "1.0 s \\(crash 2 ", "2.0 s \\(crash 3 "}) {
    kill(probe, SIGKILL);
    ASSERT_FALSE(wait_line(coord, std::string("\\[coord\\] restarting test_block_probe in ") + delay, 10, line).empty())
        << coord.output();
    probe = ready_pid(coord, "test_block_probe", 15);
    ASSERT_GT(probe, 0) << coord.read_rest(1);
    ASSERT_FALSE(
        wait_line(coord, "connected system:capture_3 -> test_block_probe:input_1 \\(as before the restart\\)", 10, line).empty())
        << coord.output();
    EXPECT_EQ(connections_of("test_block_probe:input_1"), std::set<std::string>{"system:capture_3"});
    EXPECT_EQ(connections_of("test_block_probe:input_2"), std::set<std::string>{"system:capture_2"});
  }
  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(15), 0) << coord.read_rest(1);
}

// jackd stops: the set is stopped (no restart loop against a dead server) and started again,
// in order, when a server of the same name is back.
TEST_F(Coord, WaitsForTheJackServerAndStartsTheSetAgain) {
  ASSERT_TRUE(jack_.ready());
  Child coord({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_});
  std::string line;
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] all agents ready", 40, line).empty()) << coord.read_rest(1);
  jack_.stop();
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] waiting for the JACK server to come back", 20, line).empty()) << coord.read_rest(1);
  ASSERT_TRUE(jack_.start());
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] the JACK server is back; starting the set again", 20, line).empty())
      << coord.read_rest(1);
  ASSERT_FALSE(wait_line(coord, "\\[coord\\] all agents ready", 40, line).empty()) << coord.read_rest(1);
  EXPECT_EQ(connections_of("test_block_probe:input_1"), std::set<std::string>{"system:capture_1"});
  const std::string out = coord.output();
  EXPECT_EQ(out.find("restarting test_"), std::string::npos) << "restarted against a dead server:\n" << out;
  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(15), 0) << coord.read_rest(1);
}

TEST_F(Coord, JackLostExitStopsTheSetAndExitsNonZero) {
  ASSERT_TRUE(jack_.ready());
  Child coord({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_, "--jack-lost", "exit"});
  std::set<pid_t> pids;
  for (const char* a : {"test_block_probe", "test_doa_source", "test_doa_sink"}) {
    const pid_t p = ready_pid(coord, a, 30);
    ASSERT_GT(p, 0) << coord.read_rest(1);
    pids.insert(p);
  }
  jack_.stop();
  EXPECT_EQ(coord.wait(20), 1) << coord.read_rest(1);
  const std::string out = coord.read_rest(1);
  EXPECT_NE(out.find("[coord] the JACK server stopped; stopping the set"), std::string::npos) << out;
  EXPECT_NE(out.find("[coord] exiting (--jack-lost exit)"), std::string::npos) << out;
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "orphan pid " << p;
}

// masa play ends (code 1, with a message) when the server it plays into stops.
TEST_F(Coord, PlayExitsWhenTheJackServerStops) {
  ASSERT_TRUE(jack_.ready());
  const std::string wav = ::testing::TempDir() + "/coord-play-" + std::to_string(getpid()) + ".wav";
  masa::audio_io::write_wav_mono(wav, 48000, std::vector<float>(48000 * 30, 0.0f));
  Child play({kHost, "play", wav});
  std::string line;
  ASSERT_FALSE(wait_line(play, "MASA_READY", 20, line).empty()) << play.read_rest(1);
  jack_.stop();
  EXPECT_EQ(play.wait(20), 1) << play.read_rest(1);
  EXPECT_NE(play.read_rest(1).find("the JACK server stopped after"), std::string::npos) << play.output();
  std::filesystem::remove(wav);
}

// --control never deletes a file that is not a FIFO, and a second coordinator does not take the
// first one's FIFO over (`masa coord restart` still reaches the first).
TEST_F(Coord, ControlPathIsNeitherDeletedNorTakenOver) {
  ASSERT_TRUE(jack_.ready());
  const std::string plain = ::testing::TempDir() + "/coord-plain-" + std::to_string(getpid());
  { std::ofstream(plain) << "keep me\n"; }
  {
    Child c({kHost, "coord", kSet, "--control", plain, "--capture", "^system:capture_"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("--control " + plain + ": exists and is not a FIFO; it is left alone"), std::string::npos)
        << c.output();
    std::ifstream in(plain);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "keep me\n");
  }
  std::filesystem::remove(plain);
  Child first({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_});
  std::string line;
  ASSERT_FALSE(wait_line(first, "\\[coord\\] all agents ready", 40, line).empty()) << first.read_rest(1);
  {
    Child second({kHost, "coord", kSet, "--capture", "^system:capture_", "--control", control_});
    EXPECT_EQ(second.wait(20), 1);
    EXPECT_NE(second.read_rest(1).find("another coordinator is listening on it"), std::string::npos) << second.output();
  }
  Child ask({kHost, "coord", "restart", "test_doa_sink", "--control", control_});
  EXPECT_EQ(ask.wait(10), 0) << ask.read_rest(1);
  EXPECT_GT(ready_pid(first, "test_doa_sink", 15), 0) << first.read_rest(1);
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait(15), 0) << first.read_rest(1);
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
  {
    Child c({kHost, "coord", kSet, "--secure", "/nonexistent/keys"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("--secure: DDS security: /nonexistent/keys/ca.pem is missing (make a keystore with: masa "
                                  "keystore DIR)"),
              std::string::npos)
        << c.output();
  }
}
