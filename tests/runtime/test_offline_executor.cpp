#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/run_recorder.hpp"
#include "test_agents.hpp"

using namespace masa;
using namespace masa::rt;

namespace {

Graph make_graph(const std::string& yaml, int channels = 1) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = channels;
  return build_graph(parse_set(yaml, "test.yaml"), o);
}

template <class T>
T& agent_of(Graph& g, const std::string& name) {
  return dynamic_cast<T&>(g.find_agent(name)->agent());
}

void run_blocks(OfflineExecutor& exec, int channels, int blocks) {
  std::vector<std::vector<float>> in(static_cast<size_t>(channels), std::vector<float>(kBlockFrames, 0.0f));
  std::vector<const float*> p;
  for (auto& c : in) p.push_back(c.data());
  for (int b = 0; b < blocks; ++b) exec.step(p);
}

// The loop value x_k = g·x_{k−D} + c (x_k = c while nothing has come back), with the round
// trip D = 2 + ⌈La/B⌉ + ⌈Lb/B⌉ blocks: one block per hop by default, plus each topic's latency
// rounded up to whole blocks (a message is handed over at the start of a block).
std::vector<float> loop_by_hand(int blocks, int round_trip, double g, double c) {
  std::vector<float> x;
  for (int k = 0; k < blocks; ++k) {
    const float b = k >= round_trip ? x[static_cast<size_t>(k - round_trip)] : 0.0f;
    x.push_back(static_cast<float>(g * b + c));
  }
  return x;
}

}  // namespace

TEST(OfflineExecutor, FeedbackLoopSettlesAsComputedByHand) {
  Graph g = make_graph("agents: [{name: a, type: test_loop_a}, {name: b, type: test_loop_b}]\n");
  OfflineExecutor exec(g);
  exec.start({});
  run_blocks(exec, 1, 40);
  auto& a = agent_of<test::LoopA>(g, "a");
  EXPECT_EQ(a.published, loop_by_hand(40, 2, 0.5, 1.0));
  EXPECT_NEAR(a.published.back(), 2.0f, 1e-4);  // fixed point c / (1 − g)
  // The first /b arrives at the start of block 2.
  ASSERT_FALSE(a.received_at.empty());
  EXPECT_EQ(a.received_at.front(), 2 * kBlockFrames);
}

TEST(OfflineExecutor, TopicLatencyDelaysDeliveryByWholeBlocks) {
  // 0.05 s = 2400 samples → 3 blocks more on /a; 1024 samples exactly → 1 block more on /b.
  Graph g = make_graph(R"(
agents: [{name: a, type: test_loop_a, params: {gain: 0.8, offset: 0.5}}, {name: b, type: test_loop_b}]
topics:
  /a: {latency: 0.05}
  /b: {latency: 0.021333333333333333}
)");
  OfflineExecutor exec(g);
  exec.start({});
  run_blocks(exec, 1, 60);
  auto& a = agent_of<test::LoopA>(g, "a");
  EXPECT_EQ(a.published, loop_by_hand(60, 2 + 3 + 1, 0.8, 0.5));
  EXPECT_EQ(a.received_at.front(), 6 * kBlockFrames);
}

TEST(OfflineExecutor, TimersFireOnTheSimulatedClock) {
  Graph g = make_graph("agents: [{name: t, type: test_timer, params: {period: 0.1}}, {name: f, type: test_timer, params: {period: 0.01}}]\n");
  OfflineExecutor exec(g);
  exec.start({});
  run_blocks(exec, 1, 100);
  const auto& slow = agent_of<test::TimerProbe>(g, "t").fired;
  // Due at n·4800 samples; fired at the start of the first block that begins at or after it.
  ASSERT_EQ(slow.size(), 99u * 1024 / 4800);
  for (size_t n = 1; n <= slow.size(); ++n) {
    const int64_t due = static_cast<int64_t>(n) * 4800;
    EXPECT_EQ(slow[n - 1], (due + kBlockFrames - 1) / kBlockFrames * kBlockFrames) << n;
  }
  // A period shorter than a block fires several times in one block, none lost.
  const auto& fast = agent_of<test::TimerProbe>(g, "f").fired;
  EXPECT_EQ(fast.size(), 99u * 1024 / 480);
  EXPECT_EQ(g.find_agent("f")->stats().timer_fires, fast.size());
}

TEST(OfflineExecutor, EdgeBetweenRatesResamples) {
  Graph g = make_graph(R"(
agents: [{name: tone, type: test_tone, params: {frequency: 1000}}, {name: sink, type: test_sink16k}]
audio: [{from: tone.out, to: sink.in}]
)");
  OfflineExecutor exec(g);
  exec.start({});
  const int blocks = 150;  // 3.2 s
  run_blocks(exec, 1, blocks);
  const auto& y = agent_of<test::Sink16k>(g, "sink").received;
  // One third of the samples, less what the converter holds (its delay plus one burst, < 600).
  EXPECT_LE(static_cast<double>(y.size()), blocks * 1024 / 3.0);
  EXPECT_GE(static_cast<double>(y.size()), blocks * 1024 / 3.0 - 600.0);
  // Still a 1 kHz tone of the same amplitude once settled.
  int crossings = 0;
  double peak = 0;
  for (size_t i = 16000; i + 1 < 16000 + 16000; ++i) {
    if ((y[i] < 0) != (y[i + 1] < 0)) ++crossings;
    peak = std::max(peak, std::abs(static_cast<double>(y[i])));
  }
  EXPECT_NEAR(crossings, 2000, 2);
  EXPECT_NEAR(peak, 0.5, 0.01);
}

TEST(OfflineExecutor, FullQueueDropsTheOldestAndCountsIt) {
  Graph g = make_graph(R"(
agents: [{name: a, type: test_loop_a}, {name: b, type: test_loop_b}]
topics:
  /a: {latency: 1.0, depth: 4}
)");
  OfflineExecutor exec(g);
  exec.start({});
  run_blocks(exec, 1, 20);
  // 1 s of latency holds ~47 messages; only 4 fit, the rest are dropped and counted.
  EXPECT_EQ(g.find_topic("/a")->dropped(), 16u);
  EXPECT_EQ(g.find_agent("b")->stats().messages_dropped, 16u);
  EXPECT_EQ(g.find_agent("b")->stats().messages_received, 0u);
}

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Runs a set with audio, rate conversion, messages and timers, recording everything.
void record_run(const std::filesystem::path& dir) {
  Graph g = make_graph(R"(
agents:
  - {name: p, type: test_passthrough}
  - {name: lm, type: level_meter, params: {interval: 0.1}}
  - {name: a, type: test_loop_a}
  - {name: b, type: test_loop_b}
  - {name: tone, type: test_tone, params: {frequency: 700}}
  - {name: sink, type: test_sink16k}
audio:
  - {from: input, to: p.in}
  - {from: p.out, to: lm.in}
  - {from: tone.out, to: sink.in}
)",
                       2);
  OfflineExecutor exec(g);
  RunRecorder rec(dir, g);
  exec.set_observer(&rec);
  exec.start({});
  std::vector<std::vector<float>> in(2, std::vector<float>(48000 * 2));
  uint32_t state = 12345;
  for (auto& ch : in)
    for (auto& v : ch) {
      state = state * 1664525u + 1013904223u;
      v = static_cast<float>(state >> 8) / static_cast<float>(1 << 24) - 0.5f;
    }
  exec.run(in);
  exec.stop();
  rec.close();
}

}  // namespace

TEST(OfflineExecutor, SameInputAndSetGiveBitIdenticalOutputs) {
  const auto base = std::filesystem::temp_directory_path() / ("masa_det_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  record_run(base / "1");
  record_run(base / "2");
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(base / "1")) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), base / "1");
    EXPECT_EQ(slurp(e.path()), slurp(base / "2" / rel)) << rel;
    EXPECT_GT(std::filesystem::file_size(e.path()), 0u) << rel;
    ++files;
  }
  EXPECT_EQ(files, 2 + 3);  // p.out and tone.out WAVs; /a, /b, /masa/levels JSON lines
  std::filesystem::remove_all(base);
}
