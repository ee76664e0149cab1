// process() and the /theta callback of every beamformer agent allocate nothing: the tests'
// allocation counter (operator new and malloc), armed only around those calls after warm-up.
#include <gtest/gtest.h>

#include <cstdlib>

#include "allocation_counter.hpp"
#include "far_field_scene.hpp"
#include "masa/runtime/array_config.hpp"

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
      // Warm-up: the first blocks may touch lazily created state. libsoxr (the 16 kHz stream)
      // grows its internal FIFOs with realloc in the 4th and 5th block after configure or
      // reset (measured with this counter, which sees malloc); from then on nothing.
      const bool arm = b >= 6;
      if (arm) masa::test::start_counting_allocations();
      if (b % 5 == 0) d.send_theta(static_cast<float>(b));
      if (b == 12) d.send_theta(NAN);
      d.step(p);
      if (arm) counted += masa::test::stop_counting_allocations();
    }
    EXPECT_EQ(counted, 0) << type;
    EXPECT_GT(d.sizes.size(), 5u) << type;
  }
}
