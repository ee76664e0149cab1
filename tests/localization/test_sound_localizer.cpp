#include <gtest/gtest.h>

#include <cmath>

#include "far_field.hpp"
#include "masa/core/angles.hpp"
#include "masa/localization/sound_localizer.hpp"

using namespace masa;
using namespace masa::localization;

namespace {
// Runs the pipeline over a planar signal; returns the active tracks at the end.
std::vector<TrackSlot> run(SoundLocalizer& loc, const std::vector<std::vector<float>>& x, int* coherent = nullptr) {
  const size_t n = x[0].size();
  std::vector<const float*> ptrs(x.size());
  int coh = 0;
  for (size_t s = 0; s + 1024 <= n; s += 1024) {
    for (size_t c = 0; c < x.size(); ++c) ptrs[c] = x[c].data() + s;
    coh += loc.process(ptrs, 1024, static_cast<double>(s + 1024) / 48000.0).coherent;
  }
  if (coherent) *coherent = coh;
  std::vector<TrackSlot> out;
  for (const auto& t : loc.tracker().slots())
    if (t.state == TrackSlot::State::Active) out.push_back(t);
  return out;
}
}  // namespace

TEST(SoundLocalizer, SingleSourceAt24AzimuthsWithin1Degree) {
  const auto g = test::aira3();
  const auto src = test::bursty_noise(1.2, 0.3, 0.1, 0.05, 11, 0.05);
  for (double az = -180.0; az < 180.0; az += 15.0) {
    SoundLocalizer loc;
    loc.configure({}, g);
    auto x = test::point_source(g, src, az, 1.5);
    test::add_sensor_noise(x, 0.0005, 5);
    const auto tracks = run(loc, x);
    ASSERT_EQ(tracks.size(), 1u) << az;
    EXPECT_LT(angular_distance(tracks[0].azimuth_deg(), az), 1.0) << az;
  }
}

TEST(SoundLocalizer, NonFiniteBlocksAreSkipped) {
  const auto g = test::aira3();
  SoundLocalizer loc;
  loc.configure({}, g);
  std::vector<std::vector<float>> x(3, std::vector<float>(1024, 0.01f));
  x[1][500] = NAN;
  const float* p[3] = {x[0].data(), x[1].data(), x[2].data()};
  EXPECT_FALSE(loc.process(p, 1024, 0.02).finite);
  x[1][500] = INFINITY;
  EXPECT_FALSE(loc.process(p, 1024, 0.04).finite);
  x[1][500] = 0.0f;
  EXPECT_TRUE(loc.process(p, 1024, 0.06).finite);
}

TEST(SoundLocalizer, TwoSimultaneousSources) {
  const auto g = test::aira3();
  std::vector<std::vector<float>> x;
  test::add_point_source(x, g, test::bursty_noise(3.0, 0.25, 0.25, 0.05, 1), [](double) { return 45.0; }, 1.5);
  test::add_point_source(x, g, test::bursty_noise(3.0, 0.25, 0.25, 0.05, 2, 0.25), [](double) { return -110.0; }, 2.5);
  SoundLocalizer loc;
  loc.configure({}, g);
  const auto tracks = run(loc, x);
  ASSERT_GE(tracks.size(), 1u);
  // The last burst is the -110° one; both must have been tracked at some point is checked by
  // the agent tests; here: every live track sits on a true source.
  for (const auto& t : tracks) {
    EXPECT_LT(std::min(angular_distance(t.azimuth_deg(), 45.0), angular_distance(t.azimuth_deg(), -110.0)), 1.5);
  }
}

TEST(SoundLocalizer, ConfigureRejectsBadArraysAndParams) {
  ArrayGeometry two{"two", {{0, 0, 0}, {0, -0.18, 0}}, 343.0};
  SoundLocalizer loc;
  try {
    loc.configure({}, two);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3 mics"), std::string::npos) << e.what();
  }
  SoundLocParams p;
  p.gcc.freq_min = 5000;
  p.gcc.freq_max = 4000;
  EXPECT_THROW(loc.configure(p, test::aira3()), std::invalid_argument);
}

TEST(SoundLocalizer, AzimuthHoldsFrom0_8To3MetresAndUpTo35DegreesElevation) {
  // Talkers seen from the array centre: at 0.8 m the far-field fit would be up to 1.9° off,
  // and a talker 35° above the plane gives lags 18 % short.
  const auto g = test::aira3();
  const auto src = test::bursty_noise(1.0, 0.3, 0.1, 0.05, 12, 0.05);
  struct Case { double dist, height; };
  for (const Case k : {Case{0.8, 0.0}, Case{3.0, 0.0}, Case{1.5, 1.05}, Case{1.2, -0.45}}) {
    for (double az = -157.5; az < 180.0; az += 45.0) {
      SoundLocalizer loc;
      loc.configure({}, g);
      auto x = test::point_source(g, src, az, k.dist, k.height);
      test::add_sensor_noise(x, 0.0005, 5);
      const auto tracks = run(loc, x);
      ASSERT_EQ(tracks.size(), 1u) << az;
      EXPECT_LT(angular_distance(tracks[0].azimuth_deg(), az), 1.2) << az << " at " << k.dist << " m, " << k.height << " m up";
    }
  }
}
