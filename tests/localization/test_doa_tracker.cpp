#include <gtest/gtest.h>

#include <map>
#include <random>

#include "masa/core/angles.hpp"
#include "masa/localization/doa_tracker.hpp"

using namespace masa;
using namespace masa::localization;

namespace {
std::vector<const TrackSlot*> active(const DoaTracker& t) {
  std::vector<const TrackSlot*> v;
  for (const auto& s : t.slots())
    if (s.state == TrackSlot::State::Active) v.push_back(&s);
  return v;
}
const TrackSlot* near(const DoaTracker& t, double az, double tol = 5.0) {
  for (const auto* s : active(t))
    if (angular_distance(s->azimuth_deg(), az) < tol) return s;
  return nullptr;
}
constexpr double kDt = 1024.0 / 48000.0;
}  // namespace

TEST(DoaTracker, OneSourceIsOneTrackNotMaxSources) {
  DoaTracker t;
  t.configure({});
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 2.0);
  for (int i = 0; i < 100; ++i) t.add(40.0 + n(rng), i * kDt);
  ASSERT_EQ(active(t).size(), 1u);
  EXPECT_LT(angular_distance(active(t)[0]->azimuth_deg(), 40.0), 1.5);
  EXPECT_EQ(active(t)[0]->size, t.history_size());  // confidence = cluster size
}

TEST(DoaTracker, InterleavedSourcesGetStableIdsAndSizesAsConfidence) {
  DoaTracker t;
  t.configure({});
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 2.0);
  std::map<int, uint32_t> ids;
  for (int i = 0; i < 300; ++i) {
    const double az = (i % 3 == 0) ? -120.0 : 175.0;  // the second straddles ±180
    t.add(wrap180(az + n(rng)), i * kDt);
    if (i > 60) {
      const auto* a = near(t, -120.0);
      const auto* b = near(t, 175.0);
      ASSERT_TRUE(a && b) << i;
      if (!ids.count(0)) {
        ids[0] = a->id;
        ids[1] = b->id;
      }
      EXPECT_EQ(a->id, ids[0]);
      EXPECT_EQ(b->id, ids[1]);
      EXPECT_GT(b->size, a->size);
    }
  }
  EXPECT_EQ(active(t).size(), 2u);
  EXPECT_NE(ids[0], ids[1]);
}

TEST(DoaTracker, IdSurvivesAPauseShorterThanTheHoldTime) {
  TrackerParams p;
  p.hold_time_s = 3.0;
  p.history_max_age_s = 1.5;
  DoaTracker t;
  t.configure(p);
  double time = 0.0;
  for (int i = 0; i < 50; ++i) t.add(60.0, time += kDt);
  const uint32_t id = active(t).at(0)->id;
  // 2.5 s of silence: the history empties, the track is held (unpublished).
  for (int i = 0; i < static_cast<int>(2.5 / kDt); ++i) t.advance(time += kDt);
  EXPECT_TRUE(active(t).empty());
  for (int i = 0; i < 20; ++i) t.add(63.0, time += kDt);
  ASSERT_EQ(active(t).size(), 1u);
  EXPECT_EQ(active(t)[0]->id, id);
  // A pause longer than the hold time: a new id.
  for (int i = 0; i < static_cast<int>((1.5 + 3.5) / kDt); ++i) t.advance(time += kDt);
  for (int i = 0; i < 20; ++i) t.add(63.0, time += kDt);
  ASSERT_EQ(active(t).size(), 1u);
  EXPECT_NE(active(t)[0]->id, id);
}

TEST(DoaTracker, NeverMoreClustersThanMaxSources) {
  TrackerParams p;
  p.max_sources = 2;
  DoaTracker t;
  t.configure(p);
  const double az[] = {-100.0, 0.0, 100.0};
  for (int i = 0; i < 300; ++i) t.add(az[i % 3], i * kDt);
  EXPECT_EQ(active(t).size(), 2u);
}

TEST(DoaTracker, OutliersMakeNoTrack) {
  // One DOA in ten anywhere on the circle, over a 1.5 s history.
  TrackerParams p;
  p.history_max_age_s = 1.5;
  DoaTracker t;
  t.configure(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-180.0, 180.0);
  int tracks = 0;
  for (int i = 0; i < 200; ++i) {
    t.add(i % 10 == 0 ? u(rng) : -30.0, i * kDt);
    tracks = std::max(tracks, static_cast<int>(active(t).size()));
  }
  EXPECT_EQ(tracks, 1);
}

TEST(DoaTracker, KalmanFollowsAMovingSource) {
  DoaTracker t;
  t.configure({});
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {
    const double time = i * kDt;
    t.add(wrap180(-60.0 + 20.0 * time), time);
    if (i > 100) {
      ASSERT_EQ(active(t).size(), 1u) << i;
      worst = std::max(worst, angular_distance(active(t)[0]->azimuth_deg(), -60.0 + 20.0 * time));
    }
  }
  EXPECT_LT(worst, 1.5);  // 20°/s, noise-free DOAs
}
