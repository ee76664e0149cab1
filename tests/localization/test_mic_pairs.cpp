#include <gtest/gtest.h>

#include <cmath>

#include "far_field.hpp"
#include "masa/core/angles.hpp"
#include "masa/localization/mic_pairs.hpp"

using namespace masa;
using namespace masa::localization;

TEST(MicPairs, Aira3GivesThreePairsWithTheReferenceRotations) {
  const auto pairs = geometry_to_pairs(test::aira3(), 48000.0);
  ASSERT_EQ(pairs.size(), 3u);
  for (const auto& p : pairs) {
    EXPECT_NEAR(p.distance_m, 0.18, 0.001);
    EXPECT_NEAR(p.max_lag, 0.18 * 48000 / 343.0, 0.2);
  }
  // Baselines 120° apart (up to direction), as the reference's ±120° pair rotations.
  EXPECT_NEAR(angular_distance(pairs[0].baseline_deg, -90.0), 0.0, 1e-9);  // mic0 → mic1 points to -y
  EXPECT_NEAR(std::fmod(angular_distance(pairs[0].baseline_deg, pairs[1].baseline_deg), 60.0), 0.0, 0.2);
}

TEST(MicPairs, PositionsAreRelativeToTheArrayCentre) {
  // The same triangle written with another origin gives the same pairs.
  const auto g = test::aira3();
  ArrayGeometry shifted = g;
  for (auto& m : shifted.mics) {
    m.x += 0.4;
    m.y -= 1.1;
  }
  const auto a = geometry_to_pairs(g, 48000.0), b = geometry_to_pairs(shifted, 48000.0);
  ASSERT_EQ(a.size(), b.size());
  double sx = 0.0, sy = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].ax, b[i].ax, 1e-12);
    EXPECT_NEAR(a[i].by, b[i].by, 1e-12);
    sx += a[i].ax + a[i].bx;
    sy += a[i].ay + a[i].by;
  }
  EXPECT_NEAR(sx, 0.0, 1e-12);  // each mic appears twice among aira3's three pairs
  EXPECT_NEAR(sy, 0.0, 1e-12);
}

TEST(MicPairs, LagMatchesArrivalTimes) {
  const auto g = test::aira3();
  for (const auto& p : geometry_to_pairs(g, 48000.0)) {
    for (double az : {-150.0, -30.0, 10.0, 95.0}) {
      const double expect = (g.arrival_time(p.a, az) - g.arrival_time(p.b, az)) * 48000.0;
      EXPECT_NEAR(azimuth_to_lag(p, az, 48000.0, g.speed_of_sound), expect, 1e-9);
    }
  }
}

TEST(MicPairs, RejectsArraysThatCannotGiveAzimuth) {
  ArrayGeometry two{"two", {{0, 0, 0}, {0, -0.18, 0}}, 343.0};
  auto e = check_array_for_azimuth(two);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("at least 3 mics"), std::string::npos) << *e;
  ArrayGeometry same{"same", {{0, 0, 0}, {0, -0.18, 0}, {0, 0, 0}}, 343.0};
  e = check_array_for_azimuth(same);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("coincide"), std::string::npos) << *e;
  ArrayGeometry line{"line", {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}}, 343.0};
  e = check_array_for_azimuth(line);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("collinear"), std::string::npos) << *e;
  EXPECT_FALSE(check_array_for_azimuth(test::aira3()));
}
