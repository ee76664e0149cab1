// The variability measures of Algorithm 2, against values worked out by hand.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "masa/core/angles.hpp"
#include "masa/doa_optimization/merge_statistics.hpp"

using namespace masa::doaopt;

namespace {
double sig(double x) { return 1.0 / (1.0 + std::exp(-x)); }
}  // namespace

TEST(MergeStatistics, SigmoidWeightsArePapersOneToN) {
  std::array<double, 5> w{};
  sigmoid_weights(w);
  // [1 … 5] − 5/2 = −1.5 … 2.5
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(w[static_cast<size_t>(i)], sig(i + 1 - 2.5), 1e-12);
  EXPECT_NEAR(w[0], 0.18242552, 1e-8);
  EXPECT_NEAR(w[4], 0.92414182, 1e-8);
}

TEST(MergeStatistics, DetrendedStdIgnoresALinearRamp) {
  std::array<double, 5> w{}, scratch{};
  sigmoid_weights(w);
  const std::array<double, 5> ramp = {10, 12, 14, 16, 18};
  EXPECT_NEAR(detrended_weighted_std(ramp, w, scratch), 0.0, 1e-9);
  const std::array<double, 5> flat = {7, 7, 7, 7, 7};
  EXPECT_NEAR(detrended_weighted_std(flat, w, scratch), 0.0, 1e-12);
}

TEST(MergeStatistics, DetrendedStdOfAStepByHand) {
  // [0, 0, 0, 0, J]: the least-squares line is −J/5 + J/5·i, residuals J·[1, 0, −1, −2, 2]/5;
  // their plain mean is 0, so σ² = Σ w_i r_i² / (N − 1).
  std::array<double, 5> w{}, scratch{};
  sigmoid_weights(w);
  const double J = 10.0;
  const std::array<double, 5> step = {0, 0, 0, 0, J};
  const std::array<double, 5> r = {J / 5, 0, -J / 5, -2 * J / 5, 2 * J / 5};
  double s = 0;
  for (int i = 0; i < 5; ++i) s += w[static_cast<size_t>(i)] * r[static_cast<size_t>(i)] * r[static_cast<size_t>(i)];
  EXPECT_NEAR(detrended_weighted_std(step, w, scratch), std::sqrt(s / 4.0), 1e-9);
  EXPECT_NEAR(detrended_weighted_std(step, w, scratch), 2.7877, 1e-3);
}

TEST(MergeStatistics, HistoriesAcrossPlusMinus180BehaveLikeNearZero) {
  std::array<double, 5> w{}, scratch{};
  sigmoid_weights(w);
  const std::array<double, 5> near0 = {-2, 1, -1, 3, 0};
  std::array<double, 5> near180{};
  for (size_t i = 0; i < 5; ++i) near180[i] = masa::wrap180(near0[i] + 180.0);
  EXPECT_NEAR(detrended_weighted_std(near180, w, scratch), detrended_weighted_std(near0, w, scratch), 1e-9);
  EXPECT_NEAR(sample_std(near180), sample_std(near0), 1e-9);
}

TEST(MergeStatistics, SampleStdUsesNMinusOne) {
  const std::array<double, 4> x = {1, 2, 3, 4};
  EXPECT_NEAR(sample_std(x), std::sqrt(5.0 / 3.0), 1e-12);
  const std::array<double, 1> one = {5};
  EXPECT_EQ(sample_std(one), 0.0);
}

TEST(MergeStatistics, MergeWeightNeverDividesByZero) {
  EXPECT_EQ(merge_weight(0.0, 0.0), 0.0);
  EXPECT_NEAR(merge_weight(1.0, 0.0), 1.0, 1e-12);  // θ_est perfectly steady: all θ_est
  EXPECT_NEAR(merge_weight(0.0, 3.0), 0.0, 1e-12);  // θ_corr steady: all θ_corr
  EXPECT_NEAR(merge_weight(2.0, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(merge_weight(3.0, 1.0), std::atan(3.0) / (masa::kPi / 2), 1e-12);
}
