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
const DoaFitParams kFarField{false};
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

// Exact spherical-wave lags of a source `range` from the centre, `elev` above the plane.
static std::vector<double> source_lags(const std::vector<MicPair>& pairs, double az, double range, double elev_deg) {
  const double w = std::cos(deg_to_rad(elev_deg)), rho = 1.0 / range;
  std::vector<double> l;
  for (const auto& p : pairs) l.push_back(source_to_lag(p, deg_to_rad(az), w, rho));
  return l;
}

TEST(Coherence, ElevationDoesNotTurnTheFarFieldAzimuth) {
  // A planar array hears elevation as shorter lags, never as another azimuth.
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs, kFarField);
  for (double elev : {10.0, 20.0, 35.0, -30.0}) {
    for (double az = -180.0; az < 180.0; az += 7.5) {
      std::vector<double> l;
      for (const auto& p : pairs) l.push_back(source_to_lag(p, deg_to_rad(az), std::cos(deg_to_rad(elev)), 0.0));
      const auto r = c.from_lags(l, 15.0);
      ASSERT_TRUE(r.valid) << az << " " << elev;
      EXPECT_LT(angular_distance(r.azimuth_deg, az), 1e-6) << az << " " << elev;
      EXPECT_NEAR(r.elevation_deg, std::abs(elev), 1e-6);
    }
  }
}

TEST(Coherence, NearFieldRefinementHoldsTheAzimuthFrom0_8To3MetresAndUpTo35Degrees) {
  // The far-field fit of a talker 0.8 m from the centre is up to 1.9° off (curvature); the
  // refinement for the assumed 1.5 m leaves at most ~(1/r - 1/1.5) of that, at any elevation.
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa far, near;
  far.configure(pairs, kFarField);
  near.configure(pairs, DoaFitParams{});
  double worst_far = 0.0, worst_near = 0.0;
  for (double dist : {0.8, 1.5, 3.0}) {
    for (double elev : {0.0, 20.0, 35.0}) {
      for (double az = -180.0; az < 180.0; az += 7.5) {
        const auto l = source_lags(pairs, az, dist, elev);
        const auto rf = far.from_lags(l, 15.0);
        const auto rn = near.from_lags(l, 15.0);
        ASSERT_TRUE(rf.valid && rn.valid) << az << " " << dist << " " << elev;
        worst_far = std::max(worst_far, angular_distance(rf.azimuth_deg, az));
        worst_near = std::max(worst_near, angular_distance(rn.azimuth_deg, az));
        if (dist == 1.5) {
          EXPECT_LT(angular_distance(rn.azimuth_deg, az), 0.05) << az << " " << elev;
        }
      }
    }
  }
  EXPECT_GT(worst_far, 1.5);
  EXPECT_LT(worst_near, 1.0);
}

TEST(Coherence, ATalkerAboveTheAllowedElevationIsNotCoherent) {
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  PairLagsToDoa c;
  c.configure(pairs, DoaFitParams{true, 1.5, 30.0});
  EXPECT_TRUE(c.from_lags(source_lags(pairs, 40.0, 1.5, 25.0), 15.0).valid);
  const auto r = c.from_lags(source_lags(pairs, 40.0, 1.5, 70.0), 15.0);
  EXPECT_FALSE(r.valid) << r.worst_deg;
  EXPECT_NEAR(r.elevation_deg, 30.0, 1e-9);
}

TEST(Coherence, ParallelPairsAreRefusedAtConfigure) {
  ArrayGeometry line{"line", {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}}, 343.0};
  PairLagsToDoa c;
  try {
    c.configure(geometry_to_pairs(line, 48000.0));
    FAIL() << "collinear mics were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
  }
}

TEST(Coherence, SourceToLagMatchesTheGeometry) {
  // Lags from the mics' own distances to the source, the source placed from the array centre.
  const auto g = test::aira3();
  const MicPosition c = g.centre();
  for (const auto& p : geometry_to_pairs(g, 48000.0)) {
    const auto& ma = g.mics[static_cast<size_t>(p.a)];
    const auto& mb = g.mics[static_cast<size_t>(p.b)];
    for (double az : {-120.0, 0.0, 70.0}) {
      for (double elev : {0.0, 30.0}) {
        const double w = std::cos(deg_to_rad(elev));
        EXPECT_NEAR(source_to_lag(p, deg_to_rad(az), w, 0.0), w * azimuth_to_lag(p, az, 48000.0, 343.0), 1e-9);
        const double r = 1.3, a = deg_to_rad(az);
        const double sx = c.x + r * w * std::cos(a), sy = c.y + r * w * std::sin(a), sz = r * std::sin(deg_to_rad(elev));
        const double da = std::sqrt((sx - ma.x) * (sx - ma.x) + (sy - ma.y) * (sy - ma.y) + sz * sz);
        const double db = std::sqrt((sx - mb.x) * (sx - mb.x) + (sy - mb.y) * (sy - mb.y) + sz * sz);
        EXPECT_NEAR(source_to_lag(p, a, w, 1.0 / r), (da - db) * 48000.0 / 343.0, 1e-9);
      }
    }
  }
}
