// The doaoptimizer's callbacks and timer, the dummy's, and the library calls allocate nothing
// once running (the tests' allocation counter: operator new and malloc).
#include <gtest/gtest.h>

#include <cstdlib>

#include "allocation_counter.hpp"
#include "doaopt_test_agents.hpp"
#include "masa/doa_optimization/doa_corrector.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"

using namespace masa;
using namespace masa::rt;

TEST(DoaOptimizerAllocation, AgentsInTheClosedLoopAllocateNothing) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 1;
  Graph g = build_graph(parse_set(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 12.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, merge_doas: true, opt_correction: true, wait_for_qual: 0.5}}
  - {name: dummy, type: doaoptimizer_dummy, params: {wait_for_qual: 0.2}}
  - {name: land, type: test_doaopt_landscape, params: {hop: 0.5, topic: stoi}}
)",
                                  "alloc.yaml"),
                        o);
  OfflineExecutor exec(g);
  exec.start({});
  std::vector<float> in(kBlockFrames, 0.0f);
  const float* p = in.data();
  for (int i = 0; i < 500; ++i) exec.step({&p, 1});  // warm-up: ~10 s, windows and merges running
  masa::test::start_counting_allocations();
  for (int i = 0; i < 3000; ++i) exec.step({&p, 1});  // ~64 s
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  // The steps did real work: windows closed, θ went out from both agents.
  EXPECT_GT(g.find_agent("opt")->stats().messages_published, 100u);
  EXPECT_GT(g.find_agent("dummy")->stats().messages_published, 300u);
  EXPECT_GT(g.find_agent("land")->stats().messages_received, 400u);
}

TEST(DoaOptimizerAllocation, LibraryCallsAllocateNothing) {
  doaopt::DoaCorrector corr;
  doaopt::CorrectorParams p;
  corr.configure(p);
  corr.reset(0.0);
  const float d[2] = {10.0f, -40.0f}, c[2] = {8.0f, 3.0f};
  masa::test::start_counting_allocations();
  double t = 0.0;
  for (int k = 0; k < 2000; ++k, t += 0.2) {
    corr.on_estimates(d, c, t);
    if (k % 8 == 0) corr.on_quality(0.8 + 0.01 * (k % 3), t);
    corr.tick(t);
  }
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  EXPECT_GT(corr.counters().windows, 200u);
}

TEST(DoaOptimizerAllocation, CounterSeesAllocations) {
  masa::test::start_counting_allocations();
  std::vector<int>* volatile v = new std::vector<int>(10);  // volatile: the pair may not be elided
  const long n = masa::test::stop_counting_allocations();
  delete v;
  EXPECT_GE(n, 1);
}
