// The whole DOACorrection set live (issue 12 acceptance), on a private JACK dummy server and a
// loopback DDS domain, against the offline run of the same 20-s scene (the paper scene, 10 s × 2):
//   * one process (`masa live`), the file played in real time by `masa play`: θ_corr at the end
//     within 3° of the offline run's, no xruns, no dropped periods;
//   * one process per agent (`masa coord`): the same; soundloc killed mid-run is restarted by the
//     coordinator and /theta_est flows again within 3 s.
// θ_corr is read over DDS (/theta) by this test, as a ROS 2 node would. The tests also print the
// figures of docs/results/live.md: the delivery delay of /jackaudio_filtered (beyond the set's
// declared algorithmic latency) and the CPU share of every process.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "live_test_support.hpp"
#include "masa/core/angles.hpp"
#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"

namespace fs = std::filesystem;
using masa::testing::Child;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kMasa = MASA_BINARY;

std::string text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Mean of the values in the last `seconds` of a (time, value) series (circular-safe near 0°).
double tail_mean(const std::vector<std::pair<double, double>>& v, double seconds) {
  if (v.empty()) return NAN;
  const double t_end = v.back().first;
  double sum = 0;
  int n = 0;
  for (const auto& [t, x] : v)
    if (t >= t_end - seconds) {
      sum += masa::wrap180(x);
      ++n;
    }
  return sum / n;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// /theta and /theta_est as this process receives them over DDS, stamped with arrival time; the
// enhanced audio's and the statistics' header stamps (the sender's input sample clock).
struct DdsListener {
  masa::dds::DdsTransport dds;
  std::mutex mutex;
  std::vector<std::pair<double, double>> theta;
  std::vector<double> theta_est_times;
  std::vector<std::pair<double, double>> audio_stamps, tracks_stamps;  // (arrival, stamp seconds)
  Clock::time_point t0 = Clock::now();
  DdsListener() {
    dds.add_reader("/theta", masa::msg::Float32::kRosType, [this](const void* m) {
      std::lock_guard<std::mutex> lock(mutex);
      theta.emplace_back(now(), static_cast<const masa::msg::Float32*>(m)->data);
    });
    dds.add_reader("/theta_est", masa::msg::DOA::kRosType, [this](const void*) {
      std::lock_guard<std::mutex> lock(mutex);
      theta_est_times.push_back(now());
    });
    dds.add_reader("/jackaudio_filtered", masa::msg::JackAudio::kRosType, [this](const void* m) {
      std::lock_guard<std::mutex> lock(mutex);
      audio_stamps.emplace_back(now(), stamp_seconds(static_cast<const masa::msg::JackAudio*>(m)->header));
    });
    dds.add_reader("/masa/tracks", masa::msg::Tracks::kRosType, [this](const void* m) {
      std::lock_guard<std::mutex> lock(mutex);
      tracks_stamps.emplace_back(now(), stamp_seconds(static_cast<const masa::msg::Tracks*>(m)->header));
    });
    dds.start();
  }
  ~DdsListener() { dds.stop(); }
  double now() const { return std::chrono::duration<double>(Clock::now() - t0).count(); }
  static double stamp_seconds(const masa::msg::Header& h) { return h.stamp.sec + h.stamp.nanosec * 1e-9; }
  // Delivery delay of the enhanced audio: arrival minus the wall time of the period it was
  // published in (its stamp: that period's first sample on the JACK frame clock). The clock's
  // zero is placed at the earliest (arrival − stamp) of soundloc's /masa/tracks, published by a
  // timer at the start of a period, so the figure is the delay beyond the quickest message.
  std::vector<double> audio_delays() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<double> d;
    if (tracks_stamps.empty()) return d;
    double zero = 1e300;
    for (const auto& [arrival, stamp] : tracks_stamps) zero = std::min(zero, arrival - stamp);
    for (const auto& [arrival, stamp] : audio_stamps) d.push_back(arrival - (zero + stamp));
    return d;
  }
  std::vector<std::pair<double, double>> theta_copy() {
    std::lock_guard<std::mutex> lock(mutex);
    return theta;
  }
  double first_theta_est_after(double t) {
    std::lock_guard<std::mutex> lock(mutex);
    for (double x : theta_est_times)
      if (x > t) return x;
    return NAN;
  }
};

class DoaCorrectionLive : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("masa-doacorr-live-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string spec = text(fs::path(MASA_SOURCE_DIR) / "configs" / "scenes" / "paper.yaml");
    spec.replace(spec.find("duration_s: 30"), 14, "duration_s: 10");
    spec.replace(spec.find("repeat: 4"), 9, "repeat: 2");
    std::ofstream(dir_ / "paper-20s.yaml") << spec;
    Child sim({kMasa, "sim", "--spec", (dir_ / "paper-20s.yaml").string(), "--out", (dir_ / "scene").string(), "-q"});
    if (sim.wait(120) != 0) return;
    Child run({kMasa, "run", "DOACorrection", "-i", (dir_ / "scene" / "mixture.wav").string(), "-o", (dir_ / "offline").string()});
    if (run.wait(120) != 0) return;
    std::ifstream in(dir_ / "offline" / "topics" / "theta.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      offline_.emplace_back(j["t"].get<double>(), j["msg"]["data"].get<double>());
    }
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    ASSERT_FALSE(offline_.empty()) << "the offline reference run failed";
    masa::testing::use_loopback_dds();
  }
  static inline fs::path dir_;
  static inline std::vector<std::pair<double, double>> offline_;
};

}  // namespace

TEST_F(DoaCorrectionLive, OneProcessMatchesTheOfflineRunWithoutXruns) {
  masa::testing::JackDummyServer jack;
  ASSERT_TRUE(jack.ready()) << jack.log();
  DdsListener listen;
  Child live({kMasa, "live", "DOACorrection", "--dds", "--client", "masa_live", "--json"});
  std::string rest;
  ASSERT_TRUE(live.wait_for("MASA_READY ", rest, 60)) << live.read_rest(1);
  Child play({kMasa, "play", (dir_ / "scene" / "mixture.wav").string(), "--connect", "^masa_live:input_"});
  ASSERT_EQ(play.wait(60), 0) << play.read_rest(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double cpu = masa::testing::cpu_share(live.pid());
  const auto delays = listen.audio_delays();
  live.signal(SIGINT);
  ASSERT_EQ(live.wait(20), 0) << live.read_rest(1);
  const std::string out = live.read_rest(1);
  const auto brace = out.find("\n{");
  ASSERT_NE(brace, std::string::npos) << out;
  const auto st = nlohmann::json::parse(out.substr(brace + 1, out.rfind('}') - brace));
  EXPECT_EQ(st["xruns"], 0) << out;
  for (const auto& a : st["agents"]) EXPECT_EQ(a["dropped_periods"], 0) << a["name"] << "\n" << out;
  EXPECT_NE(play.output().find(", 0 xruns"), std::string::npos) << play.output();

  const auto theta = listen.theta_copy();
  ASSERT_GT(theta.size(), 5u) << out;
  const double off = tail_mean(offline_, 5.0), on = tail_mean(theta, 5.0);
  std::printf("DOACorrection: offline θ_corr %.2f°, live %.2f° (last 5 s; %zu / %zu messages)\n", off, on, offline_.size(),
              theta.size());
  EXPECT_LT(masa::angular_distance(on, off), 3.0);
  ASSERT_FALSE(delays.empty());
  std::printf("one process: CPU %.1f %% of one core; /jackaudio_filtered delivery delay median %.1f ms, 95th percentile %.1f ms "
              "(%zu messages)\n",
              100 * cpu, 1e3 * percentile(delays, 0.5), 1e3 * percentile(delays, 0.95), delays.size());
}

TEST_F(DoaCorrectionLive, OneProcessPerAgentMatchesAndRecoversFromAKilledSoundloc) {
  masa::testing::JackDummyServer jack;
  ASSERT_TRUE(jack.ready()) << jack.log();
  DdsListener listen;
  // The player loops, so the agents (and a restarted soundloc) always find its ports.
  Child play({kMasa, "play", (dir_ / "scene" / "mixture.wav").string(), "--loop", "--client", "masa_play"});
  std::string rest;
  ASSERT_TRUE(play.wait_for("MASA_READY ", rest, 20)) << play.read_rest(1);
  const std::string control = ::testing::TempDir() + "/coord-doacorr-" + std::to_string(getpid()) + ".fifo";
  Child coord({kMasa, "coord", "DOACorrection", "--capture", "^masa_play:", "--control", control});
  std::string line;
  pid_t soundloc = -1;
  std::vector<std::pair<std::string, pid_t>> agents;
  const std::regex ready_re("\\[coord\\] ([a-z_]+) ready \\(pid ([0-9]+)");
  const auto ready_deadline = Clock::now() + std::chrono::seconds(90);
  bool all_ready = false;
  while (!all_ready && Clock::now() < ready_deadline && coord.read_line(line, 5)) {
    std::smatch m;
    if (std::regex_search(line, m, ready_re)) {
      agents.emplace_back(m[1].str(), static_cast<pid_t>(std::stol(m[2].str())));
      if (m[1].str() == "soundloc") soundloc = agents.back().second;
    }
    all_ready = line.find("[coord] all agents ready") != std::string::npos;
  }
  ASSERT_TRUE(all_ready) << coord.read_rest(1);
  ASSERT_GT(soundloc, 0);
  const double t_ready = listen.now();
  // 20 s of the looping scene (one whole period and a half of the 10-s scene period: the state
  // converges as offline), then compare.
  while (listen.now() < t_ready + 20.0) coord.read_line(line, 0.2);
  const auto theta = listen.theta_copy();
  ASSERT_GT(theta.size(), 5u) << coord.output();
  const double off = tail_mean(offline_, 5.0), on = tail_mean(theta, 5.0);
  std::printf("DOACorrection distributed: offline θ_corr %.2f°, live %.2f° (last 5 s)\n", off, on);
  EXPECT_LT(masa::angular_distance(on, off), 3.0);
  for (const auto& [name, pid] : agents) std::printf("  %-14s CPU %.1f %% of one core\n", name.c_str(), 100 * masa::testing::cpu_share(pid));

  // Kill soundloc: the coordinator restarts it, and θ_est comes back within 3 s.
  const double t_kill = listen.now();
  kill(soundloc, SIGKILL);
  // Messages of the old process may still be in flight: count only those after the restart.
  double restarted = NAN;
  while (std::isnan(restarted) && listen.now() < t_kill + 10.0) {
    if (!coord.read_line(line, 0.1)) continue;
    if (line.find("[coord] soundloc ready") != std::string::npos) restarted = listen.now();
  }
  ASSERT_FALSE(std::isnan(restarted)) << coord.read_rest(1);
  EXPECT_NE(coord.output().find("[coord] soundloc was killed by"), std::string::npos) << coord.output();
  double back = NAN;
  while (std::isnan(back) && listen.now() < restarted + 10.0) {
    coord.read_line(line, 0.05);
    back = listen.first_theta_est_after(restarted);
  }
  ASSERT_FALSE(std::isnan(back)) << coord.read_rest(1);
  std::printf("soundloc killed: /theta_est again after %.2f s\n", back - t_kill);
  EXPECT_LT(back - t_kill, 3.0) << coord.output();
  coord.signal(SIGTERM);
  EXPECT_EQ(coord.wait(20), 0) << coord.read_rest(1);
  play.signal(SIGTERM);
  play.wait(10);
}
