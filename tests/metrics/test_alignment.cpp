// estimate_delay finds where an estimate's content sits: the beamformer's one-hop shift seen by
// scoring (341 samples at 16 kHz), through filtering and noise, and never outside its range.
#include <gtest/gtest.h>

#include "masa/metrics/alignment.hpp"
#include "signals.hpp"

using masa::metrics::estimate_delay;

namespace {
std::vector<float> to_float(const std::vector<double>& v) { return {v.begin(), v.end()}; }
}  // namespace

TEST(EstimateDelay, FindsTheContentShiftThroughNoiseAndFiltering) {
  const auto s = masa::metrics::test::speech_like(16000, 6.0, 3);
  for (size_t d : {0u, 1u, 341u, 2730u}) {
    auto y = masa::metrics::test::add_at_snr(masa::metrics::test::delayed(s, d), masa::metrics::test::white_noise(s.size() + d, 9), 0.0);
    // A mild low-pass, as an enhancer's output differs from its reference.
    for (size_t i = y.size() - 1; i > 0; --i) y[i] = 0.6 * y[i] + 0.4 * y[i - 1];
    EXPECT_EQ(estimate_delay(to_float(s), to_float(y), 9101), static_cast<int64_t>(d)) << d;
  }
}

TEST(EstimateDelay, StaysWithinItsRangeAndRefusesBadInput) {
  const auto s = to_float(masa::metrics::test::speech_like(16000, 2.0, 4));
  std::vector<float> y(s.size() + 500, 0.0f);
  std::copy(s.begin(), s.end(), y.begin() + 500);
  const int64_t d = estimate_delay(s, y, 100);
  EXPECT_GE(d, 0);
  EXPECT_LE(d, 100) << "a delay beyond max_delay must not be returned";
  EXPECT_EQ(estimate_delay(s, std::vector<float>(s.size(), 0.0f), 1000), 0);
  EXPECT_THROW(estimate_delay({}, y, 10), std::invalid_argument);
  EXPECT_THROW(estimate_delay(s, y, -1), std::invalid_argument);
}
