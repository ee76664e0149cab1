// The live executor on a private JACK dummy server: a file played in real time reaches the
// agents, comes back out of their JACK ports, topics flow between agent threads, and the JACK
// process callback never allocates.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include <pthread.h>

#include "allocation_counter.hpp"
#include "live_test_support.hpp"
#include "masa/live/jack_session.hpp"
#include "masa/live/live_executor.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/set_config.hpp"
#include "live_test_agents.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "test_agents.hpp"


using namespace masa;

namespace {

rt::Graph graph_of(const std::string& yaml, int channels) {
  const auto set = rt::parse_set(yaml, "test.yaml");
  rt::GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = channels;
  return rt::build_graph(set, o);
}

audio_io::AudioData tone(double seconds, int channels, double amp) {
  audio_io::AudioData a;
  a.sample_rate = 48000;
  a.channels = channels;
  const auto n = static_cast<size_t>(seconds * 48000);
  a.samples.resize(n * static_cast<size_t>(channels));
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < channels; ++c)
      a.samples[i * static_cast<size_t>(channels) + static_cast<size_t>(c)] =
          static_cast<float>(amp * std::sin(2 * M_PI * (440.0 * (c + 1)) * static_cast<double>(i) / 48000.0));
  return a;
}

uint64_t counter(const nlohmann::json& st, const std::string& agent, const std::string& name) {
  for (const auto& a : st["agents"])
    if (a["name"] == agent) return a["counters"][name].get<uint64_t>();
  return 0;
}

rt::ConfigureContext ctx() {
  rt::ConfigureContext c;
  c.data_dir = MASA_SOURCE_DIR;
  return c;
}

const char* kSet = R"(
name: LiveProbe
array: aira3
agents:
  - name: test_block_probe
  - name: test_doa_source
    params: {period: 0.05}
  - name: test_doa_sink
audio:
  - {from: input, to: test_block_probe.in}
)";

}  // namespace

TEST(LiveExecutor, PlayedFileReachesAgentsAndComesBackOutWhileTopicsFlow) {
  masa::testing::JackDummyServer jack;
  ASSERT_TRUE(jack.ready()) << jack.log();
  rt::Graph g = graph_of(kSet, 3);
  live::LiveOptions opt;
  opt.client_name = "masa_live_test";
  live::LiveExecutor exec(g, opt);
  exec.start(ctx());
  ASSERT_EQ(exec.input_ports().size(), 3u);
  ASSERT_EQ(exec.output_ports().size(), 3u);
  EXPECT_EQ(exec.output_ports()[0], "masa_live_test:test_block_probe_out_1");
  masa::test::watch_thread_allocations(static_cast<pthread_t>(exec.process_thread()));

  live::PortRecorder rec("masa_rec_test", exec.output_ports(), ::testing::TempDir() + "/live_out.wav");
  rec.start();
  live::FilePlayer player("masa_play_test", tone(2.0, 3, 0.5));
  player.start();
  for (size_t k = 0; k < 3; ++k) ASSERT_EQ(player.connect(player.ports()[k], exec.input_ports()[k]), "");
  while (!player.finished()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  rec.stop();
  const long process_thread_allocations = masa::test::unwatch_thread_allocations();
  exec.stop();

  const auto st = exec.statistics();
  const uint64_t periods = st["periods"];
  EXPECT_GT(periods, 90u);  // ≥ 2 s at 21.3 ms
  // Every period reached the probe's worker (none dropped), and the tone's ~94 periods had sound.
  EXPECT_GE(counter(st, "test_block_probe", "blocks") + 1, periods);
  EXPECT_GE(counter(st, "test_block_probe", "nonzero_blocks"), 88u);
  EXPECT_LE(counter(st, "test_block_probe", "nonzero_blocks"), 97u);
  EXPECT_EQ(st["agents"][0]["dropped_periods"], 0);
  // Topics between worker threads: 20 messages/s for ≥ 2 s.
  EXPECT_GE(counter(st, "test_doa_sink", "theta_est_received"), 35u);
  EXPECT_GE(counter(st, "test_doa_sink", "theta_received"), 35u);
  EXPECT_EQ(process_thread_allocations, 0) << "the JACK process callback allocated";
  std::printf("live test: %llu periods, %llu xruns\n", static_cast<unsigned long long>(periods),
              static_cast<unsigned long long>(st["xruns"].get<uint64_t>()));

  // What came back out of JACK is the tone, channel by channel (0.5 amplitude → RMS 0.354).
  const auto out = audio_io::read_audio(::testing::TempDir() + "/live_out.wav");
  ASSERT_EQ(out.channels, 3);
  ASSERT_GT(out.frames(), 48000);
  for (int c = 0; c < 3; ++c) {
    double sum = 0;
    int64_t n = 0;
    double peak_c = 0;
    for (int64_t f = 0; f < out.frames(); ++f) {
      const double v = out.at(f, c);
      peak_c = std::max(peak_c, std::abs(v));
      sum += v * v;
      n += std::abs(v) > 0.0 ? 1 : 0;
    }
    EXPECT_NEAR(peak_c, 0.5, 0.01) << c;
    EXPECT_NEAR(std::sqrt(sum / static_cast<double>(n)), 0.5 / std::sqrt(2.0), 0.02) << c;
  }
}

TEST(LiveExecutor, WithoutJackATickerDrivesAFeedbackLoopAcrossThreads) {
  rt::Graph g = graph_of(R"(
name: Loop
agents:
  - {name: a, type: test_loop_a}
  - {name: b, type: test_loop_b}
)",
                         0);
  live::LiveOptions opt;
  opt.use_jack = false;
  live::LiveExecutor exec(g, opt);
  exec.start(ctx());
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  exec.stop();
  auto& a = dynamic_cast<test::LoopA&>(g.find_agent("a")->agent());
  ASSERT_GT(a.published.size(), 20u);
  // x = 0.5 b + 1 with b = an earlier x: the loop converges towards 2 and never exceeds it.
  EXPECT_GT(a.published.back(), 1.9f);
  EXPECT_LE(a.published.back(), 2.0f);
  EXPECT_FALSE(a.received_at.empty());
}

TEST(LiveExecutor, JackProblemsAreReportedForTheUser) {
  {
    setenv("JACK_DEFAULT_SERVER", "masa-no-such-server", 1);
    rt::Graph g = graph_of(kSet, 3);
    live::LiveExecutor exec(g, {});
    try {
      exec.start(ctx());
      FAIL();
    } catch (const rt::ConfigError& e) {
      EXPECT_STREQ(e.what(), "cannot connect to the JACK server 'masa-no-such-server': is jackd running (e.g. jackd -d alsa -r 48000 -p 1024)?");
    }
  }
  {
    masa::testing::Child server({"jackd", "-r", "-n", "masa-test-44k", "-d", "dummy", "-r", "44100", "-p", "512"});
    setenv("JACK_DEFAULT_SERVER", "masa-test-44k", 1);
    jack_client_t* c = nullptr;
    for (int i = 0; i < 200 && c == nullptr; ++i) {
      jack_status_t st{};
      c = jack_client_open("probe", JackNoStartServer, &st);
      if (c == nullptr) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_NE(c, nullptr);
    jack_client_close(c);
    try {
      live::open_jack_client("masa_rate_test");
      FAIL();
    } catch (const rt::ConfigError& e) {
      EXPECT_STREQ(e.what(), "the JACK server runs at 44100 Hz with 512-frame periods; MASA needs 48000 Hz and 1024 frames (jackd -r 48000 -p 1024)");
    }
    server.signal(SIGTERM);
    server.wait(5);
  }
}

// The paper's evaluation method, live against offline: the same 8 s scene (white noise from
// +40°, far field, aira3) played in real time through JACK into soundloc gives the same
// direction as the offline executor, within 3°.
TEST(LiveExecutor, SoundlocLiveMatchesOffline) {
  const char* set = R"(
name: SoundLocProbe
array: aira3
agents:
  - name: soundloc
    params: {max_sources: 1}
  - name: test_doa_recorder
audio:
  - {from: input, to: soundloc.mics}
)";
  // The scene: integer-sample far-field delays (both executors get the very same samples).
  const double az = 40.0;
  rt::Graph probe = graph_of(set, 3);
  const auto& geo = *probe.array;
  const int n = 8 * 48000;
  std::vector<float> src(static_cast<size_t>(n + 200));
  uint32_t seed = 12345;
  for (auto& v : src) {
    seed = seed * 1664525u + 1013904223u;
    v = 0.3f * (static_cast<float>(seed >> 8) / static_cast<float>(1u << 24) * 2.0f - 1.0f);
  }
  audio_io::AudioData scene;
  scene.sample_rate = 48000;
  scene.channels = 3;
  scene.samples.resize(static_cast<size_t>(n) * 3);
  std::vector<std::vector<float>> planar(3, std::vector<float>(static_cast<size_t>(n)));
  for (int c = 0; c < 3; ++c) {
    const auto d = static_cast<int>(std::lround((geo.arrival_time(c, az) - geo.arrival_time(0, az)) * 48000.0)) + 50;
    for (int i = 0; i < n; ++i) {
      planar[static_cast<size_t>(c)][static_cast<size_t>(i)] = src[static_cast<size_t>(i + 100 - d)];
      scene.samples[static_cast<size_t>(i) * 3 + static_cast<size_t>(c)] = src[static_cast<size_t>(i + 100 - d)];
    }
  }
  auto median_tail = [](std::vector<float> v) -> double {
    if (v.empty()) return NAN;
    v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return static_cast<double>(v[v.size() / 2]);
  };

  rt::Graph off = graph_of(set, 3);
  rt::OfflineExecutor oexec(off);
  oexec.start(ctx());
  oexec.run(planar);
  oexec.stop();
  const double offline = median_tail(dynamic_cast<test::DoaRecorder&>(off.find_agent("test_doa_recorder")->agent()).first_doa);

  masa::testing::JackDummyServer jack;
  ASSERT_TRUE(jack.ready());
  rt::Graph g = graph_of(set, 3);
  live::LiveOptions opt;
  opt.client_name = "masa_soundloc_test";
  live::LiveExecutor exec(g, opt);
  exec.start(ctx());
  live::FilePlayer player("masa_scene", scene);
  player.start();
  for (size_t k = 0; k < 3; ++k) ASSERT_EQ(player.connect(player.ports()[k], exec.input_ports()[k]), "");
  while (!player.finished()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  exec.stop();
  const auto& rec = dynamic_cast<test::DoaRecorder&>(g.find_agent("test_doa_recorder")->agent());
  const double live_doa = median_tail(rec.first_doa);
  const auto st = exec.statistics();
  std::printf("soundloc: offline %.2f deg (%zu msgs), live %.2f deg (%zu msgs), xruns %llu, dropped periods %llu\n", offline,
              dynamic_cast<test::DoaRecorder&>(off.find_agent("test_doa_recorder")->agent()).first_doa.size(), live_doa,
              rec.first_doa.size(), static_cast<unsigned long long>(st["xruns"].get<uint64_t>()),
              static_cast<unsigned long long>(st["agents"][0]["dropped_periods"].get<uint64_t>()));
  ASSERT_FALSE(std::isnan(offline));
  ASSERT_FALSE(std::isnan(live_doa));
  EXPECT_NEAR(offline, az, 5.0);
  EXPECT_NEAR(live_doa, offline, 3.0);
  EXPECT_EQ(st["agents"][0]["dropped_periods"], 0);
}
