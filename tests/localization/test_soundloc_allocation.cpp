// soundloc's real-time path — process(), its /doafrequencies callback and its publishing
// timers — allocates nothing once running (the tests' allocation counter: operator new and malloc).
#include <gtest/gtest.h>

#include <cstdlib>

#include "allocation_counter.hpp"
#include "far_field.hpp"
#include "masa/runtime/set_config.hpp"
#include "soundloc_harness.hpp"

using namespace masa;
using namespace masa::rt;

TEST(SoundLocAllocation, ProcessCallbacksAndTimersAllocateNothing) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 3;
  Graph g = build_graph(parse_set(test::soundloc_set("aira3", "{max_sources: 4}"), "alloc.yaml"), o);
  OfflineExecutor exec(g);
  exec.start({});
  // Two talkers and silence, so every branch runs: gate closed/open, coherent DOAs, clusters
  // born, merged, held and expired, tracks published.
  const auto arr = test::aira3();
  std::vector<std::vector<float>> x;
  test::add_far_field(x, arr, test::bursty_noise(6.0, 0.3, 0.4, 0.05, 1), [](double t) { return t < 3 ? 20.0 : -60.0; });
  test::add_far_field(x, arr, test::bursty_noise(6.0, 0.3, 0.4, 0.05, 2, 0.35), [](double) { return 150.0; });
  for (size_t n = 2 * 48000; n < 3 * 48000; ++n)
    for (auto& c : x) c[n] = 0.0f;  // a pause
  test::add_sensor_noise(x, 0.0005, 3);
  x[1][5 * 48000 + 100] = NAN;
  auto& h = *g.find_agent("soundloc");
  const size_t blocks = x[0].size() / kBlockFrames;
  std::vector<const float*> ptrs(3);
  auto step = [&](size_t b) {
    for (size_t c = 0; c < 3; ++c) ptrs[c] = x[c].data() + b * kBlockFrames;
    exec.step(ptrs);
  };
  for (size_t b = 0; b < 20; ++b) step(b);  // warm-up
  // Messages built before counting; delivering them is part of what is counted.
  msg::Frequencies f1, f2;
  for (float v : {999.0f, 2005.0f, NAN, -1.0f}) f1.w.push_back(v);
  masa::test::start_counting_allocations();
  for (size_t b = 20; b < blocks; ++b) {
    step(b);
    if (b == 100) {
      for (auto& s : h.declaration().subscriptions()) s->deliver(&f1, MessageInfo{});
    }
    if (b == 200) {
      for (auto& s : h.declaration().subscriptions()) s->deliver(&f2, MessageInfo{});
    }
  }
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  // The run did real work.
  EXPECT_GT(h.stats().messages_published, 50u);
  uint64_t coherent = 0;
  for (auto& c : h.declaration().counters())
    if (c.name() == "coherent_doas") coherent = c.value();
  EXPECT_GT(coherent, 50u);
}

TEST(SoundLocAllocation, CounterSeesAllocations) {
  masa::test::start_counting_allocations();
  std::vector<int>* volatile v = new std::vector<int>(10);  // volatile: the pair may not be elided
  const long n = masa::test::stop_counting_allocations();
  delete v;
  EXPECT_GE(n, 2);
}
