// freqselect's real-time path — process() and its timers (classification included) — allocates
// nothing once running (the tests' allocation counter: operator new and malloc). libsvm itself is not on
// this path: the agent evaluates the loaded model's decision functions from dense copies.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "allocation_counter.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

using namespace masa;
using namespace masa::rt;

namespace {
ConfigureContext context() {
  ConfigureContext c;
  c.data_dir = MASA_SOURCE_DIR;
  return c;
}
}  // namespace

TEST(FreqSelectAllocation, ProcessAndTimersAllocateNothing) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 1;
  Graph g = build_graph(parse_set("name: t\nagents:\n  - {name: freqselect}\naudio:\n  - {from: input, to: freqselect.mic}\n", "a.yaml"), o);
  OfflineExecutor exec(g);
  exec.start(context());
  // Horn, silence, siren: predictions, class changes, silent windows and republications all run.
  auto horn = urban::synthesize(urban::UrbanClass::car_horn, 4.0, 48000, 3).samples;
  auto siren = urban::synthesize(urban::UrbanClass::siren, 4.0, 48000, 3).samples;
  std::vector<float> x = horn;
  x.resize(x.size() + 3 * 48000, 0.0f);
  x.insert(x.end(), siren.begin(), siren.end());
  const size_t blocks = x.size() / kBlockFrames;
  auto step = [&](size_t b) {
    const float* p = x.data() + b * kBlockFrames;
    exec.step(std::span<const float* const>(&p, 1));
  };
  for (size_t b = 0; b < 10; ++b) step(b);  // warm-up (no prediction yet: the window is not full)
  masa::test::start_counting_allocations();
  for (size_t b = 10; b < blocks; ++b) step(b);
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  auto& h = *g.find_agent("freqselect");
  uint64_t predictions = 0, silent = 0, changes = 0;
  for (auto& c : h.declaration().counters()) {
    if (c.name() == "predictions") predictions = c.value();
    if (c.name() == "silent_windows") silent = c.value();
    if (c.name() == "class_changes") changes = c.value();
  }
  EXPECT_GE(predictions, 10u);
  EXPECT_GE(silent, 1u);
  EXPECT_GE(changes, 2u);
}

TEST(FreqSelectAllocation, CounterSeesAllocations) {
  masa::test::start_counting_allocations();
  std::vector<int>* volatile v = new std::vector<int>(10);  // volatile: the pair may not be elided
  const long n = masa::test::stop_counting_allocations();
  delete v;
  EXPECT_GE(n, 2);
}
