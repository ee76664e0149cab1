// Which θ_est the optimizer takes (docs/design.md §12.2).
#include <gtest/gtest.h>

#include <array>
#include <limits>

#include "masa/doa_optimization/estimate_intake.hpp"

using namespace masa::doaopt;

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
}

TEST(EstimateIntake, FirstTakesTheMostConfidentWhenInFront) {
  const IntakeParams p;
  const std::array<float, 3> doas = {-100, 20, 40};
  const std::array<float, 3> confs = {3, 9, 5};
  auto r = pick_first_estimate(doas, confs, p);
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, 20.0);
  // The most confident behind the array: nothing (the second best is not taken instead).
  const std::array<float, 3> confs_back = {10, 9, 5};
  EXPECT_FALSE(pick_first_estimate(doas, confs_back, p).theta);
  const std::array<float, 1> edge = {60};
  const std::array<float, 1> c1 = {5};
  EXPECT_FALSE(pick_first_estimate(edge, c1, p).theta);  // |θ| < 60 strictly
  // Low confidence is fine for the first DOA (as in the reference).
  const std::array<float, 1> d1 = {-30};
  const std::array<float, 1> low = {1};
  EXPECT_TRUE(pick_first_estimate(d1, low, p).theta);
}

TEST(EstimateIntake, TrackingTakesTheNearestIfCloseAndConfident) {
  IntakeParams p;
  p.min_confidence = 4.0;  // the reference's gate
  const std::array<float, 3> doas = {-60, 22, 5};
  const std::array<float, 3> confs = {9, 9, 4};
  auto r = pick_tracking_estimate(doas, confs, 10.0, p);
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, 5.0);
  // Nearest is 22 (12° away) when the current DOA is 20 … but too little confidence rejects it.
  const std::array<float, 3> confs_low = {9, 3.9f, 9};
  EXPECT_FALSE(pick_tracking_estimate(doas, confs_low, 20.0, p).theta);
  // 15° or more away: rejected.
  const std::array<float, 1> far = {25};
  const std::array<float, 1> c = {9};
  EXPECT_FALSE(pick_tracking_estimate(far, c, 10.0, p).theta);
  EXPECT_TRUE(pick_tracking_estimate(far, c, 10.5, p).theta);
}

TEST(EstimateIntake, NoConfidenceGateByDefault) {
  // soundloc's confidence is a cluster size, never below its min_cluster_size: the gate is upstream.
  const IntakeParams p;
  const std::array<float, 1> doas = {12};
  const std::array<float, 1> low = {1};
  ASSERT_TRUE(pick_tracking_estimate(doas, low, 10.0, p).theta);
}

TEST(EstimateIntake, DistancesAreCircular) {
  const IntakeParams p;
  const std::array<float, 1> doas = {-178};
  const std::array<float, 1> confs = {9};
  auto r = pick_tracking_estimate(doas, confs, 175.0, p);  // 7° apart across ±180
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, -178.0);
}

TEST(EstimateIntake, NonFiniteEntriesAreSkippedAndCounted) {
  const IntakeParams p;
  const std::array<float, 3> doas = {kNaN, 12, 30};
  const std::array<float, 3> confs = {100, 5, kNaN};
  auto r = pick_first_estimate(doas, confs, p);
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, 12.0);
  EXPECT_EQ(r.non_finite, 2);
  // 30 would be nearest to 28 but its confidence is NaN; 12 is 16° away → nothing.
  r = pick_tracking_estimate(doas, confs, 28.0, p);
  EXPECT_EQ(r.non_finite, 2);
  EXPECT_FALSE(r.theta);
  r = pick_tracking_estimate(doas, confs, 20.0, p);
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, 12.0);
}

TEST(EstimateIntake, MostConfidentForTheDummyHasNoFrontRule) {
  const std::array<float, 2> doas = {-150, 10};
  const std::array<float, 2> confs = {9, 3};
  auto r = pick_most_confident(doas, confs);
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, -150.0);
  const std::array<float, 2> nan_doas = {kNaN, kNaN};
  r = pick_most_confident(nan_doas, confs);
  EXPECT_FALSE(r.theta);
  EXPECT_EQ(r.non_finite, 2);
  // Arrays of different length: only the common prefix counts.
  const std::array<float, 1> one_conf = {1};
  r = pick_most_confident(doas, one_conf);
  ASSERT_TRUE(r.theta);
  EXPECT_FLOAT_EQ(*r.theta, -150.0);
}
