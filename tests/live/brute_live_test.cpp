// The Brute and BruteMix sets live under `masa coord` (one process per agent) on a private JACK
// dummy server and a loopback DDS domain, playing a 20-s paper scene: onlinesqa_brute answers
// doaoptimizer_brute's requests across processes over DDS with every candidate, /theta flows, and
// once the set has started no agent drops a period over 20 s (/masa/stats). Prints the xruns JACK
// reported and each process's CPU share (docs/results/brute.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>

#include "live_test_support.hpp"
#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"

namespace fs = std::filesystem;
using masa::testing::Child;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kMasa = MASA_BINARY;

struct BruteListener {
  masa::dds::DdsTransport dds;
  std::mutex mutex;
  size_t theta = 0, full_answers = 0, empty_answers = 0;
  std::map<std::string, masa::msg::ProcessStats> stats;  // the latest of each process
  BruteListener() {
    dds.add_reader("/theta", masa::msg::Float32::kRosType, [this](const void*) {
      std::lock_guard<std::mutex> lock(mutex);
      ++theta;
    });
    dds.add_reader("/masa/brute_qualities", masa::msg::BruteQualities::kRosType, [this](const void* m) {
      const auto& a = *static_cast<const masa::msg::BruteQualities*>(m);
      std::lock_guard<std::mutex> lock(mutex);
      (a.thetas.size() == 5 ? full_answers : empty_answers) += 1;
    });
    dds.add_reader("/masa/stats", masa::msg::ProcessStats::kRosType, [this](const void* m) {
      const auto& s = *static_cast<const masa::msg::ProcessStats*>(m);
      std::lock_guard<std::mutex> lock(mutex);
      stats[std::string(s.process.data(), s.process.size())] = s;
    });
    dds.start();
  }
  ~BruteListener() { dds.stop(); }
};

class BruteLive : public ::testing::TestWithParam<const char*> {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("masa-brute-live-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ifstream in(fs::path(MASA_SOURCE_DIR) / "configs" / "scenes" / "paper.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string spec = ss.str();
    spec.replace(spec.find("duration_s: 30"), 14, "duration_s: 10");
    spec.replace(spec.find("repeat: 4"), 9, "repeat: 2");
    std::ofstream(dir_ / "paper-20s.yaml") << spec;
    Child sim({kMasa, "sim", "--spec", (dir_ / "paper-20s.yaml").string(), "--out", (dir_ / "scene").string(), "-q"});
    ok_ = sim.wait(120) == 0;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static inline fs::path dir_;
  static inline bool ok_ = false;
};

}  // namespace

TEST_P(BruteLive, RunsUnderCoordAnsweringWithEveryCandidateAndDroppingNoPeriod) {
  ASSERT_TRUE(ok_) << "the scene was not simulated";
  masa::testing::use_loopback_dds();
  masa::testing::JackDummyServer jack;
  ASSERT_TRUE(jack.ready()) << jack.log();
  BruteListener listen;
  Child play({kMasa, "play", (dir_ / "scene" / "mixture.wav").string(), "--loop", "--client", "masa_play"});
  std::string rest;
  ASSERT_TRUE(play.wait_for("MASA_READY ", rest, 20)) << play.read_rest(1);
  const std::string control = ::testing::TempDir() + "/coord-brute-" + std::to_string(getpid()) + ".fifo";
  Child coord({kMasa, "coord", GetParam(), "--capture", "^masa_play:", "--control", control});
  std::string line;
  std::vector<std::pair<std::string, pid_t>> agents;
  const std::regex ready_re("\\[coord\\] ([a-z_]+) ready \\(pid ([0-9]+)");
  const auto deadline = Clock::now() + std::chrono::seconds(90);
  bool all_ready = false;
  while (!all_ready && Clock::now() < deadline && coord.read_line(line, 5)) {
    std::smatch m;
    if (std::regex_search(line, m, ready_re)) agents.emplace_back(m[1].str(), static_cast<pid_t>(std::stol(m[2].str())));
    all_ready = line.find("[coord] all agents ready") != std::string::npos;
  }
  ASSERT_TRUE(all_ready) << coord.read_rest(1);
  // Starting clients and connecting ports reorders JACK's graph, and the dummy driver counts an
  // xrun for each, and the last connections are made after the agents report ready: the figure
  // is the xruns after the set has settled. The baseline is taken once every process has sent
  // two statistics messages (one a second) with the same xrun count, at least 3 s after ready.
  std::map<std::string, masa::msg::ProcessStats> baseline, previous;
  const auto earliest = Clock::now() + std::chrono::seconds(3), latest = Clock::now() + std::chrono::seconds(15);
  for (;;) {
    const auto tick = Clock::now() + std::chrono::milliseconds(1100);
    while (Clock::now() < tick) coord.read_line(line, 0.1);
    std::map<std::string, masa::msg::ProcessStats> now;
    {
      std::lock_guard<std::mutex> lock(listen.mutex);
      now = listen.stats;
    }
    bool steady = now.size() >= agents.size() && Clock::now() >= earliest;
    for (const auto& [process, s] : now) steady = steady && previous.count(process) && previous[process].xruns == s.xruns;
    previous = now;
    if (steady || Clock::now() > latest) {
      baseline = now;
      break;
    }
  }
  const auto until = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < until) {
    coord.read_line(line, 0.2);
    if (std::getenv("MASA_TEST_XRUN_TRACE")) {  // every process's xrun count as it goes, to see when they come
      std::lock_guard<std::mutex> lock(listen.mutex);
      std::string t;
      for (const auto& [process, st] : listen.stats) t.append(" ").append(std::to_string(st.xruns));
      std::printf("xruns:%s | %s\n", t.c_str(), line.c_str());
    }
  }
  {
    std::lock_guard<std::mutex> lock(listen.mutex);
    // 0.25-s requests over ~17 s after the first window: most answered with all five candidates.
    EXPECT_GE(listen.full_answers, 30u) << "empty " << listen.empty_answers << "\n" << coord.output();
    EXPECT_GT(listen.theta, 30u);
    EXPECT_GE(listen.stats.size(), agents.size()) << coord.output();
    uint64_t xruns = 0;
    for (const auto& [process, s] : listen.stats) {
      ASSERT_TRUE(baseline.count(process)) << process << " reported no statistics before the measured 20 s";
      const auto& b = baseline[process];
      // JACK counts an xrun in every client when the server misses a cycle, whoever is to blame;
      // on this 2-core VM that happens now and then with any set under coord (DOACorrection too,
      // docs/results/brute.md), so the xruns are reported, and what the agents themselves lose
      // (dropped periods, below) is asserted.
      xruns = std::max<uint64_t>(xruns, s.xruns - b.xruns);
      EXPECT_GT(s.periods - b.periods, 900u) << process;  // 20 s at 1024/48 kHz: 937
      for (size_t i = 0; i < s.agents.size() && i < b.agents.size(); ++i)
        EXPECT_EQ(s.agents[i].dropped_periods - b.agents[i].dropped_periods, 0u)
            << process << " " << std::string(s.agents[i].name.data(), s.agents[i].name.size());
    }
    std::printf("%s under coord: %zu answers with 5 candidates, %zu empty; %llu xruns in 20 s\n", GetParam(), listen.full_answers,
                listen.empty_answers, static_cast<unsigned long long>(xruns));
  }
  for (const auto& [name, pid] : agents) std::printf("  %-20s CPU %.1f %% of one core\n", name.c_str(), 100 * masa::testing::cpu_share(pid));
  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(20), 0) << coord.read_rest(1);
}

INSTANTIATE_TEST_SUITE_P(BothSets, BruteLive, ::testing::Values("Brute", "BruteMix"));
