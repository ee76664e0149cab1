// freqselect's real-time path — process() and its timers (classification included) — allocates
// nothing once running: global operator new is counted in this binary. libsvm itself is not on
// this path: the agent evaluates the loaded model's decision functions from dense copies.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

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
  allocations = 0;
  counting = true;
  for (size_t b = 10; b < blocks; ++b) step(b);
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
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
  allocations = 0;
  counting = true;
  auto* v = new std::vector<int>(10);
  counting = false;
  delete v;
  EXPECT_GE(allocations.load(), 2);
}
