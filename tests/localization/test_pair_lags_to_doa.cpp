#include <gtest/gtest.h>

#include "far_field.hpp"
#include "masa/core/angles.hpp"
#include "masa/localization/pair_lags_to_doa.hpp"

using namespace masa;
using namespace masa::localization;

namespace {
std::vector<double> exact_lags(const std::vector<MicPair>& pairs, double az) {
  std::vector<double> l;
  for (const auto& p : pairs) l.push_back(azimuth_to_lag(p, az, 48000.0, 343.0));
  return l;
}
}  // namespace

TEST(Coherence, ExactLagsGiveTheAzimuthEverywhere) {
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs);
  for (double az = -180.0; az < 180.0; az += 2.5) {
    const auto l = exact_lags(pairs, az);
    const auto r = c.from_lags(l, 15.0);
    EXPECT_TRUE(r.valid) << az;
    EXPECT_LT(angular_distance(r.azimuth_deg, az), 1e-3) << az;
    EXPECT_LT(r.worst_deg, 1e-3);
  }
}

TEST(Coherence, IntegerLagsStayWithinTheSpecOracle) {
  // Spec §1.10: integer lags (no interpolation) give errors of 0–1.6°; the fit over all three
  // pairs must do no worse than ±2° at the 24 test angles.
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs);
  for (double az = -180.0; az < 180.0; az += 15.0) {
    auto l = exact_lags(pairs, az);
    for (double& v : l) v = std::round(v);
    const auto r = c.from_lags(l, 15.0);
    EXPECT_TRUE(r.valid) << az;
    EXPECT_LT(angular_distance(r.azimuth_deg, az), 2.0) << az;
  }
}

TEST(Coherence, DisagreeingPairsAreRejectedAtTheThreshold) {
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs);
  // Each pair sees a different source: no direction fits all three.
  std::vector<double> l = {azimuth_to_lag(pairs[0], 20.0, 48000, 343), azimuth_to_lag(pairs[1], 140.0, 48000, 343),
                           azimuth_to_lag(pairs[2], -100.0, 48000, 343)};
  EXPECT_FALSE(c.from_lags(l, 15.0).valid);
  // One pair off by a delay that a 10° turn makes at broadside: accepted at 15°, not at 5°.
  auto m = exact_lags(pairs, 40.0);
  m[1] += std::sin(deg_to_rad(10.0)) * pairs[1].max_lag;
  const auto r15 = c.from_lags(m, 15.0);
  EXPECT_TRUE(r15.valid);
  EXPECT_LT(r15.worst_deg, 15.0);
  EXPECT_GT(r15.worst_deg, 2.0);
  EXPECT_FALSE(c.from_lags(m, r15.worst_deg * 0.9).valid);
}

TEST(Coherence, WorksForAFourMicArray) {
  ArrayGeometry sq{"square", {{0.05, 0.05, 0}, {-0.05, 0.05, 0}, {-0.05, -0.05, 0}, {0.05, -0.05, 0}}, 343.0};
  const auto pairs = geometry_to_pairs(sq, 48000.0);
  ASSERT_EQ(pairs.size(), 6u);
  PairLagsToDoa c;
  c.configure(pairs);
  for (double az = -175.0; az < 180.0; az += 25.0) {
    const auto r = c.from_lags(exact_lags(pairs, az), 15.0);
    EXPECT_TRUE(r.valid);
    EXPECT_LT(angular_distance(r.azimuth_deg, az), 1e-3) << az;
  }
}
