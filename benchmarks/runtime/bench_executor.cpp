// The offline executor's own cost per block: 8 pass-through agents in a chain (3 channels,
// 48 kHz), so the figure is the runtime's overhead plus eight 3×1024-sample copies.
// Target (spine issue): under 5 µs per agent per block on one core.
#include <benchmark/benchmark.h>

#include <string>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"

using namespace masa::rt;

namespace {

std::string chain_set(int agents, bool with_messages) {
  std::string y = "agents:\n";
  for (int i = 0; i < agents; ++i) y += "  - {name: p" + std::to_string(i) + ", type: test_passthrough}\n";
  if (with_messages) y += "  - {name: a, type: test_loop_a}\n  - {name: b, type: test_loop_b}\n";
  y += "audio:\n  - {from: input, to: p0.in}\n";
  for (int i = 1; i < agents; ++i) y += "  - {from: p" + std::to_string(i - 1) + ".out, to: p" + std::to_string(i) + ".in}\n";
  return y;
}

void run(benchmark::State& state, bool with_messages) {
  const int agents = static_cast<int>(state.range(0));
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 3;
  Graph g = build_graph(parse_set(chain_set(agents, with_messages), "bench.yaml"), o);
  OfflineExecutor exec(g);
  exec.start({});
  std::vector<std::vector<float>> in(3, std::vector<float>(kBlockFrames, 0.25f));
  std::vector<const float*> p;
  for (auto& c : in) p.push_back(c.data());
  for (auto _ : state) exec.step(p);
  // items = agent-blocks, so items_per_second inverts to the time per agent per block.
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * agents);
}

void BM_ExecutorPassthroughChain(benchmark::State& s) { run(s, false); }
void BM_ExecutorChainWithFeedbackLoop(benchmark::State& s) { run(s, true); }

}  // namespace

BENCHMARK(BM_ExecutorPassthroughChain)->Arg(1)->Arg(8)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ExecutorChainWithFeedbackLoop)->Arg(8)->Unit(benchmark::kMicrosecond);
