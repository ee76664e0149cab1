#include <gtest/gtest.h>

#include <cmath>

#include "masa/metrics/doa_error.hpp"

namespace m = masa::metrics;

TEST(DoaError, ConstantOffset) {
  const std::vector<m::TimedAngle> est{{0.0, 40.0}}, truth{{0.0, 30.0}};
  const auto r = m::doa_error(est, truth, {.t0 = 0.0, .t1 = 10.0});
  EXPECT_NEAR(r.mean_abs_deg, 10.0, 1e-12);
  EXPECT_NEAR(r.median_abs_deg, 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.within_share, 0.0);
  EXPECT_DOUBLE_EQ(r.coverage, 1.0);
  EXPECT_EQ(r.points, 10000);
}

TEST(DoaError, ErrorIsCircular) {
  const std::vector<m::TimedAngle> est{{0.0, 177.0}}, truth{{0.0, -179.0}};
  const auto r = m::doa_error(est, truth, {.t0 = 0.0, .t1 = 1.0});
  EXPECT_NEAR(r.mean_abs_deg, 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.within_share, 1.0);
}

TEST(DoaError, PiecewiseConstantHold) {
  // 0-4 s exact, 4-6 s 20° off, 6-10 s 3° off: mean (0*4 + 20*2 + 3*4)/10 = 5.2, median 3.
  const std::vector<m::TimedAngle> est{{0.0, 10.0}, {4.0, 30.0}, {6.0, 13.0}};
  const std::vector<m::TimedAngle> truth{{0.0, 10.0}};
  const auto r = m::doa_error(est, truth, {.t0 = 0.0, .t1 = 10.0});
  EXPECT_NEAR(r.mean_abs_deg, 5.2, 1e-9);
  EXPECT_NEAR(r.median_abs_deg, 3.0, 1e-9);
  EXPECT_NEAR(r.within_share, 0.8, 1e-9);
  // Window over the last 5 s only: 1 s at 20°, 4 s at 3°.
  const auto w = m::doa_error(est, truth, {.t0 = 5.0, .t1 = 10.0});
  EXPECT_NEAR(w.mean_abs_deg, (20.0 + 12.0) / 5.0, 1e-9);
}

TEST(DoaError, NothingBeforeTheFirstMessage) {
  const std::vector<m::TimedAngle> est{{2.5, 0.0}}, truth{{0.0, 0.0}};
  const auto r = m::doa_error(est, truth, {.t0 = 0.0, .t1 = 10.0});
  EXPECT_NEAR(r.coverage, 0.75, 1e-9);
  EXPECT_NEAR(r.within_share, 0.75, 1e-9);
  EXPECT_NEAR(r.mean_abs_deg, 0.0, 1e-12);
  const auto none = m::doa_error({}, truth, {.t0 = 0.0, .t1 = 1.0});
  EXPECT_TRUE(std::isnan(none.mean_abs_deg));
  EXPECT_EQ(none.points, 0);
}

TEST(DoaError, MovingTruthInterpolatesAlongTheShortArc) {
  const std::vector<m::TimedAngle> truth{{0.0, 170.0}, {10.0, -170.0}};
  EXPECT_NEAR(m::truth_azimuth_at(truth, 5.0), 180.0, 1e-9);
  EXPECT_NEAR(m::truth_azimuth_at(truth, 7.5), -175.0, 1e-9);
  EXPECT_NEAR(m::truth_azimuth_at(truth, -1.0), 170.0, 1e-12);
  EXPECT_NEAR(m::truth_azimuth_at(truth, 11.0), -170.0, 1e-12);
  // An estimate fixed at 180° is off by |10 - 2t| over 0…10 s: mean 5°, half the time within 5°.
  const std::vector<m::TimedAngle> est{{0.0, 180.0}};
  const auto r = m::doa_error(est, truth, {.t0 = 0.0, .t1 = 10.0});
  EXPECT_NEAR(r.mean_abs_deg, 5.0, 1e-6);
  EXPECT_NEAR(r.median_abs_deg, 5.0, 1e-3);
  EXPECT_NEAR(r.within_share, 0.5, 1e-3);
}

TEST(DoaError, RejectsBadInput) {
  const std::vector<m::TimedAngle> est{{1.0, 0.0}, {0.5, 0.0}}, truth{{0.0, 0.0}};
  EXPECT_THROW(m::doa_error(est, truth, {.t0 = 0.0, .t1 = 1.0}), m::MetricError);
  EXPECT_THROW(m::doa_error({}, {}, {.t0 = 0.0, .t1 = 1.0}), m::MetricError);
  try {
    m::doa_error({}, truth, {.t0 = 2.0, .t1 = 1.0});
    FAIL();
  } catch (const m::MetricError& e) {
    EXPECT_NE(std::string(e.what()).find("t1 > t0"), std::string::npos);
  }
}
