// The offline executor's block step — message delivery, timers, audio edges (with rate
// conversion) and process() of real agents — allocates nothing once running.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace masa::rt;

TEST(RealtimeAllocation, ExecutorStepAndAgentsAllocateNothing) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 3;
  Graph g = build_graph(parse_set(R"(
array: aira3
agents:
  - {name: p, type: test_passthrough}
  - {name: lm, type: level_meter, params: {interval: 0.05}}
  - {name: a, type: test_loop_a}
  - {name: b, type: test_loop_b}
  - {name: tone, type: test_tone}
  - {name: p2, type: test_passthrough}
audio:
  - {from: input, to: p.in}
  - {from: p.out, to: lm.in}
  - {from: tone.out, to: p2.in}
topics:
  /a: {latency: 0.1}
)",
                                  "alloc.yaml"),
                        o);
  OfflineExecutor exec(g);
  exec.start({});
  std::vector<std::vector<float>> in(3, std::vector<float>(kBlockFrames, 0.1f));
  std::vector<const float*> ptrs;
  for (auto& c : in) ptrs.push_back(c.data());
  for (int i = 0; i < 20; ++i) exec.step(ptrs);  // warm-up
  allocations = 0;
  counting = true;
  for (int i = 0; i < 500; ++i) exec.step(ptrs);
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
  // The steps did real work: messages moved and timers fired.
  EXPECT_GT(g.find_agent("lm")->stats().timer_fires, 200u);
  EXPECT_GT(g.find_agent("b")->stats().messages_received, 400u);
}

TEST(RealtimeAllocation, CounterSeesAllocations) {
  allocations = 0;
  counting = true;
  auto* v = new std::vector<int>(10);
  counting = false;
  delete v;
  EXPECT_GE(allocations.load(), 2);
}
