#include <gtest/gtest.h>

#include <random>

#include "masa/core/angles.hpp"
#include "masa/localization/circular_kalman.hpp"

using namespace masa;
using namespace masa::localization;

TEST(CircularKalman, SmoothsAStaticSourceAcrossTheWrap) {
  CircularKalman k;
  k.init({}, 178.0, 0.0);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 3.0);
  double t = 0.0;
  double worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    t += 0.0213;
    k.update(wrap180(179.0 + n(rng)), t);
    if (i > 100) worst = std::max(worst, angular_distance(k.azimuth_deg(), 179.0));
  }
  EXPECT_LT(worst, 2.5);
}

TEST(CircularKalman, FollowsConstantAngularVelocityOnRealElapsedTime) {
  // The reference's constants (sa2 = 1, r = 0.005): a fast turn on the circle is centripetal
  // acceleration, which the process noise must allow.
  CircularKalman k;
  k.init({1.0, 0.005, 0.05}, 0.0, 0.0);
  // 30°/s, measured at irregular times.
  double t = 0.0;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> dt(0.02, 0.12);
  for (int i = 0; i < 150; ++i) {
    t += dt(rng);
    k.update(wrap180(30.0 * t), t);
  }
  EXPECT_LT(angular_distance(k.azimuth_deg(), wrap180(30.0 * t)), 1.0);
  EXPECT_NEAR(k.angular_speed_deg_s(), 30.0, 3.0);
  k.predict_to(t + 0.5);
  EXPECT_LT(angular_distance(k.azimuth_deg(), wrap180(30.0 * (t + 0.5))), 2.0);
}
