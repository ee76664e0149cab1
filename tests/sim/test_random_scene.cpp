// The random scene generator: seeded, valid, restricted to the voices asked for.
#include <gtest/gtest.h>

#include <set>

#include "masa/core/angles.hpp"
#include "masa/sim/random_scene.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

RandomSceneOptions options() {
  RandomSceneOptions o;
  o.array = testing::aira3();
  return o;
}

bool same(const SceneSpec& a, const SceneSpec& b) {
  if (a.room.size != b.room.size || a.room.rt60 != b.room.rt60 || a.sources.size() != b.sources.size()) return false;
  for (size_t i = 0; i < a.sources.size(); ++i) {
    if (a.sources[i].voice != b.sources[i].voice || a.sources[i].azimuth[0].deg != b.sources[i].azimuth[0].deg ||
        a.sources[i].distance != b.sources[i].distance || a.sources[i].cls != b.sources[i].cls)
      return false;
  }
  return a.diffuse.type == b.diffuse.type && a.sensor_snr_db == b.sensor_snr_db;
}

TEST(RandomScene, SameSeedSameScene) {
  const auto o = options();
  EXPECT_TRUE(same(random_scene(o, 5), random_scene(o, 5)));
  EXPECT_FALSE(same(random_scene(o, 5), random_scene(o, 6)));
}

TEST(RandomScene, ManySeedsGiveValidVariedScenes) {
  auto o = options();
  std::set<std::string> classes, voices, diffuse;
  int moving = 0, anechoic = 0;
  for (uint64_t seed = 1; seed <= 300; ++seed) {
    const SceneSpec s = random_scene(o, seed);
    ASSERT_NO_THROW(validate_scene(s)) << "seed " << seed;
    ASSERT_EQ(s.sources[0].role, "target");
    for (const auto& src : s.sources) {
      classes.insert(src.cls);
      if (src.cls == "speech") voices.insert(src.voice);
      for (const Vec3& m : mic_positions(s)) EXPECT_TRUE(inside(s.room.size, m, o.wall_margin));
    }
    // Static sources keep their separation.
    for (size_t i = 0; i < s.sources.size(); ++i)
      for (size_t j = i + 1; j < s.sources.size(); ++j)
        EXPECT_GE(angular_distance(s.sources[i].azimuth[0].deg, s.sources[j].azimuth[0].deg),
                  o.min_separation_deg - 1e-9);
    diffuse.insert(s.diffuse.type);
    moving += is_moving(s.sources[0].azimuth);
    anechoic += s.room.anechoic;
    if (s.room.rt60) {
      EXPECT_GE(*s.room.rt60, o.rt60.first);
      EXPECT_LE(*s.room.rt60, o.rt60.second);
    }
  }
  EXPECT_EQ(voices, (std::set<std::string>{"en", "es", "fr", "it"}));  // never ru by default
  EXPECT_GE(classes.size(), 7u);
  EXPECT_EQ(diffuse.size(), 4u);
  EXPECT_GT(moving, 20);
  EXPECT_GT(anechoic, 3);
}

TEST(RandomScene, VoicesOptionRestricts) {
  auto o = options();
  o.voices = {"fr"};
  for (uint64_t seed = 1; seed <= 50; ++seed)
    for (const auto& src : random_scene(o, seed).sources)
      if (src.cls == "speech") {
        EXPECT_EQ(src.voice, "fr");
      }
}

TEST(RandomScene, BadOptionsAreClearErrors) {
  auto o = options();
  o.voices = {"de"};
  EXPECT_THROW(random_scene(o, 1), SceneError);
  o = options();
  o.voices.clear();
  EXPECT_THROW(random_scene(o, 1), SceneError);
  o = options();
  o.distance = {3.0, 1.0};
  EXPECT_THROW(random_scene(o, 1), SceneError);
  o = options();
  o.room_size = {Range{1.0, 1.2}, Range{1.0, 1.2}, Range{2.0, 2.2}};
  o.distance = {2.0, 3.0};
  EXPECT_THROW(random_scene(o, 1), SceneError);
}

TEST(RandomScene, RenderedScenesReachTheirRt60) {
  // Rooms from 3 x 3 x 2.4 to 10 x 8 x 4 m, RT60 0.15-0.9 s: every fit converges.
  auto o = options();
  o.duration_s = 1.0;
  double worst = 0.0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    SceneSpec s = random_scene(o, seed);
    for (auto& src : s.sources) src.cls = "pink_noise";
    if (s.diffuse.type == "babble") s.diffuse.type = "white";
    const RenderedScene r = render_scene(s, {});
    if (!r.rt60_target) continue;
    const double err = std::abs(r.rt60_measured.rt60() - *r.rt60_target) / *r.rt60_target;
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.05) << "seed " << seed;
  }
  std::printf("random scenes 1-12: worst RT60 error %.1f %%\n", 100.0 * worst);
}

}  // namespace
}  // namespace masa::sim
