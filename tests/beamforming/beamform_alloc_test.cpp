// process() and the /theta callback of every beamformer agent allocate nothing: the global
// operator new is replaced by a counting one, armed only around those calls after warm-up.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "far_field_scene.hpp"
#include "masa/runtime/array_config.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_armed.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (std::getenv("MASA_ALLOC_ABORT") != nullptr) std::abort();  // for a backtrace in gdb
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t al) {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t al) { return operator new(n, al); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

TEST(BeamformAllocation, ProcessAndThetaCallbackAllocateNothing) {
  const auto array = masa::rt::load_array("aira3", MASA_SOURCE_DIR);
  std::vector<float> s(1024 * 40);
  for (size_t i = 0; i < s.size(); ++i) s[i] = 0.1f * static_cast<float>(std::sin(0.05 * i) + std::sin(0.31 * i + 1.0));
  auto mics = masa::test::far_field(array, s, 20.0);
  mics[1][1024 * 30 + 7] = NAN;  // the sanitising path too
  for (const char* type : {"beamformphase", "beamformphasemix", "beamformmvdr", "beamformmvdrmix"}) {
    masa::test::AgentDriver d(type, 3, &array);
    d.stream.reserve(2);
    for (auto& c : d.stream) c.reserve(1 << 16);
    d.stamps.reserve(1024);
    d.sizes.reserve(1024);
    d.stream.resize(type == std::string("beamformphase") || type == std::string("beamformmvdr") ? 1 : 2);
    for (auto& c : d.stream) c.reserve(1 << 16);
    std::vector<const float*> p(3);
    long counted = 0;
    for (int b = 0; b < 38; ++b) {
      for (int c = 0; c < 3; ++c) p[static_cast<size_t>(c)] = mics[static_cast<size_t>(c)].data() + b * 1024;
      const bool arm = b >= 4;  // warm-up: the first blocks may touch lazily created state
      g_allocations = 0;
      g_armed = arm;
      if (b % 5 == 0) d.send_theta(static_cast<float>(b));
      if (b == 12) d.send_theta(NAN);
      d.step(p);
      g_armed = false;
      counted += g_allocations.load();
    }
    EXPECT_EQ(counted, 0) << type;
    EXPECT_GT(d.sizes.size(), 5u) << type;
  }
}
