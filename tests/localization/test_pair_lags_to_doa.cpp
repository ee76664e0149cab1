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
const NearFieldParams kFarField{false};
}  // namespace

TEST(Coherence, ExactLagsGiveTheAzimuthEverywhere) {
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs, kFarField);
  for (double az = -180.0; az < 180.0; az += 2.5) {
    const auto l = exact_lags(pairs, az);
    const auto r = c.from_lags(l, 15.0);
    EXPECT_TRUE(r.valid) << az;
    EXPECT_LT(angular_distance(r.azimuth_deg, az), 1e-3) << az;
    EXPECT_LT(r.worst_deg, 1e-3);
  }
}

TEST(Coherence, IntegerLagsStayWithinTheSpecOracle) {
  // docs/design.md §9.4: integer lags (no interpolation) give errors of 0–1.6°; the fit over all three
  // pairs must do no worse than ±2° at the 24 test angles.
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs, kFarField);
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
  c.configure(pairs, kFarField);
  // Each pair sees a different source: no direction fits all three.
  std::vector<double> l = {azimuth_to_lag(pairs[0], 20.0, 48000, 343), azimuth_to_lag(pairs[1], 140.0, 48000, 343),
                           azimuth_to_lag(pairs[2], -100.0, 48000, 343)};
  EXPECT_FALSE(c.from_lags(l, 15.0).valid);
  // One pair off by the delay that a 5° turn makes at broadside: accepted at 15°; rejected
  // below the disagreement it reports.
  auto m = exact_lags(pairs, 40.0);
  m[1] += std::sin(deg_to_rad(5.0)) * pairs[1].max_lag;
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
  c.configure(pairs, kFarField);
  for (double az = -175.0; az < 180.0; az += 25.0) {
    const auto r = c.from_lags(exact_lags(pairs, az), 15.0);
    EXPECT_TRUE(r.valid);
    EXPECT_LT(angular_distance(r.azimuth_deg, az), 1e-3) << az;
  }
}

TEST(Coherence, NearFieldFitGivesTheAzimuthSeenFromTheOrigin) {
  // A source 1.5 m from mic0: each pair sees it from its own midpoint, a few cm away, so the
  // far-field fit is off by up to ~4° (parallax); the near-field fit recovers it.
  const auto g = test::aira3();
  const auto pairs = geometry_to_pairs(g, 48000.0);
  PairLagsToDoa far, near;
  far.configure(pairs, kFarField);
  near.configure(pairs, NearFieldParams{});
  double worst_far = 0.0, worst_near = 0.0;
  for (double az = -180.0; az < 180.0; az += 15.0) {
    std::vector<double> l;
    for (const auto& p : pairs) l.push_back(source_to_lag(p, deg_to_rad(az), 1.0 / 1.5));
    const auto rf = far.from_lags(l, 15.0);
    const auto rn = near.from_lags(l, 15.0);
    ASSERT_TRUE(rf.valid && rn.valid) << az;
    worst_far = std::max(worst_far, angular_distance(rf.azimuth_deg, az));
    worst_near = std::max(worst_near, angular_distance(rn.azimuth_deg, az));
  }
  EXPECT_GT(worst_far, 2.0);
  EXPECT_LT(worst_near, 1.0);  // where the delays say little about range, the prior decides
  EXPECT_LT(worst_near, worst_far / 3);
}

TEST(Coherence, SourceToLagMatchesTheGeometry) {
  const auto g = test::aira3();
  for (const auto& p : geometry_to_pairs(g, 48000.0)) {
    for (double az : {-120.0, 0.0, 70.0}) {
      EXPECT_NEAR(source_to_lag(p, deg_to_rad(az), 0.0), azimuth_to_lag(p, az, 48000.0, 343.0), 1e-9);
      const double r = 1.3, a = deg_to_rad(az);
      const double sx = r * std::cos(a), sy = r * std::sin(a);
      const double expect = (std::hypot(sx - p.ax, sy - p.ay) - std::hypot(sx - p.bx, sy - p.by)) * 48000.0 / 343.0;
      EXPECT_NEAR(source_to_lag(p, a, 1.0 / r), expect, 1e-9);
    }
  }
}
