// QeSmall::process allocates nothing after configure (operator new and malloc both counted),
// for the configured maximum and for shorter inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "allocation_counter.hpp"
#include "masa/quality_estimation/qe_small.hpp"

using namespace masa;

TEST(QeSmallAllocation, ProcessAllocatesNothing) {
  nn::SafeTensors st;
  st.mutable_tensors() = quality::qe_small_random_state(1);
  st.mutable_metadata() = quality::qe_small_metadata();
  const auto w = quality::QeSmallWeights::load(st);
  quality::QeSmall qe;
  qe.configure(w, 48128);
  std::vector<float> x(48128);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 0.1f * std::sin(0.01f * static_cast<float>(i));
  const std::span<const float> all(x), part = all.first(17777);
  (void)qe.process(all);  // warm-up outside the count is not needed, but mirrors the agent's first call

  masa::test::start_counting_allocations();
  const auto a = qe.process(all);
  const auto b = qe.process(part);
  const auto c = qe.process(all.first(400));
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  EXPECT_TRUE(std::isfinite(a.stoi + b.stoi + c.stoi));
}
