// The soundloc agent through the offline executor: what it publishes, its statistics, and the
// errors it gives for bad input.
#include <gtest/gtest.h>

#include <cmath>

#include "far_field.hpp"
#include "masa/core/angles.hpp"
#include "masa/runtime/set_config.hpp"
#include "soundloc_harness.hpp"

using namespace masa;
using namespace masa::rt;

namespace {
GraphOptions options(int channels) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = channels;
  return o;
}
uint64_t counter(AgentHost& h, const std::string& name) {
  for (auto& c : h.declaration().counters())
    if (c.name() == name) return c.value();
  return ~0ull;
}
uint64_t warning(AgentHost& h, const std::string& name) {
  for (auto& w : h.declaration().warnings())
    if (w.name() == name) return w.count();
  return ~0ull;
}
std::string configure_error(Graph& g) {
  OfflineExecutor exec(g);
  try {
    exec.start({});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
const std::vector<double> kHorn = {999, 1229, 1485, 1630, 2005, 2478, 2844, 2985, 3257, 3486, 3670, 3976};
}  // namespace

TEST(SoundLocAgent, PublishesAFilteredTrackAndThetaEstAtMost5Hz) {
  Graph g = build_graph(parse_set(test::soundloc_set(), "t.yaml"), options(3));
  test::SoundLocRun rec;
  OfflineExecutor exec(g);
  exec.set_observer(&rec);
  exec.start({});
  auto x = test::point_source(test::aira3(), test::bursty_noise(3.0, 0.4, 0.1, 0.05, 4), 75.0, 1.2);
  test::add_sensor_noise(x, 0.0005, 9);
  exec.run(x);
  exec.stop();
  ASSERT_FALSE(rec.tracks.empty());
  const auto& last = rec.tracks.back().tracks;
  ASSERT_EQ(last.tracks.size(), 1u);
  EXPECT_LT(angular_distance(last.tracks[0].azimuth, 75.0), 1.0);
  EXPECT_GT(last.tracks[0].confidence, 3.0f);
  EXPECT_GT(last.tracks[0].age, 2.0f);
  ASSERT_GT(rec.theta.size(), 5u);
  // Timers fire at block starts: gaps are 0.2 s to within one block, and 5 Hz on average.
  for (size_t i = 1; i < rec.theta.size(); ++i) EXPECT_GE(rec.theta[i].first - rec.theta[i - 1].first, 0.2 - 1024.0 / 48000);
  EXPECT_GE((rec.theta.back().first - rec.theta.front().first) / static_cast<double>(rec.theta.size() - 1), 0.2 - 1e-9);
  const auto& d = rec.theta.back().second;
  ASSERT_EQ(d.size, 1);
  EXPECT_LT(angular_distance(d.doas[0], 75.0), 1.0);
  // Same confidence as the track published at the same time.
  for (const auto& s : rec.tracks) {
    if (s.t == rec.theta.back().first) {
      ASSERT_EQ(s.tracks.tracks.size(), 1u);
      EXPECT_EQ(d.confs[0], s.tracks.tracks[0].confidence);
    }
  }
  // One id for the whole run.
  for (const auto& s : rec.tracks)
    for (const auto& t : s.tracks.tracks) EXPECT_EQ(t.id, last.tracks[0].id);
}

TEST(SoundLocAgent, WorksWithAnotherArrayFile) {
  Graph g = build_graph(parse_set(test::soundloc_set("testbench"), "t.yaml"), options(3));
  test::SoundLocRun rec;
  OfflineExecutor exec(g);
  exec.set_observer(&rec);
  exec.start({});
  exec.run(test::point_source(*g.array, test::bursty_noise(2.0, 0.4, 0.1, 0.05, 5), -140.0, 1.5));
  exec.stop();
  ASSERT_FALSE(rec.tracks.empty());
  ASSERT_EQ(rec.tracks.back().tracks.tracks.size(), 1u);
  EXPECT_LT(angular_distance(rec.tracks.back().tracks.tracks[0].azimuth, -140.0), 1.0);
}

TEST(SoundLocAgent, NonFiniteBlocksAreSkippedAndCounted) {
  Graph g = build_graph(parse_set(test::soundloc_set(), "t.yaml"), options(3));
  OfflineExecutor exec(g);
  exec.start({});
  std::vector<std::vector<float>> in(3, std::vector<float>(kBlockFrames, 0.01f));
  const float* p[3] = {in[0].data(), in[1].data(), in[2].data()};
  exec.step(p);
  in[2][17] = NAN;
  exec.step(p);
  in[2][17] = 0.0f;
  in[0][3] = -INFINITY;
  exec.step(p);
  in[0][3] = 0.0f;
  exec.step(p);
  EXPECT_EQ(counter(*g.find_agent("soundloc"), "skipped_nonfinite_blocks"), 2u);
}

TEST(SoundLocAgent, BadFrequenciesAreIgnoredWithOneWarning) {
  Graph g = build_graph(parse_set(test::soundloc_set(), "t.yaml"), options(3));
  std::vector<std::string> warnings;
  OfflineExecutor exec(g, [&](const std::string& w) { warnings.push_back(w); });
  exec.start({});
  auto& h = *g.find_agent("soundloc");
  test::send_frequencies(h, {1500.0f, NAN, -10.0f, 30000.0f});
  test::send_frequencies(h, {2000.0f, INFINITY});
  test::send_frequencies(h, {2000.0f});
  std::vector<std::vector<float>> in(3, std::vector<float>(kBlockFrames, 0.0f));
  const float* p[3] = {in[0].data(), in[1].data(), in[2].data()};
  exec.step(p);
  EXPECT_EQ(warning(h, "bad_frequencies"), 2u);  // counted per message that held bad entries
  ASSERT_EQ(warnings.size(), 1u);                 // logged once
  EXPECT_NE(warnings[0].find("NaN, negative or above the Nyquist"), std::string::npos) << warnings[0];
}

TEST(SoundLocAgent, MaskedFrequenciesAreIgnoredInEveryChannel) {
  // A loud tone complex at -100° over broadband bursts at 30°: unmasked, the tones win;
  // masked at their frequencies, the track moves to the bursts.
  const auto arr = test::aira3();
  std::vector<std::vector<float>> x;
  test::add_point_source(x, arr, test::bursty_noise(3.0, 0.3, 0.1, 0.02, 6), [](double) { return 30.0; }, 1.5);
  auto horn = test::tone_complex(3.0, kHorn, 0.1);
  for (size_t n = 0; n < horn.size(); ++n) {  // honks: 0.6 s on, 0.4 s off
    const double t = std::fmod(static_cast<double>(n) / 48000.0, 1.0);
    horn[n] *= static_cast<float>(t < 0.6 ? std::min(1.0, std::min(t, 0.6 - t) / 0.02) : 0.0);
  }
  test::add_point_source(x, arr, horn, [](double) { return -100.0; }, 2.0);
  test::add_sensor_noise(x, 0.002, 7);
  for (bool masked : {false, true}) {
    Graph g = build_graph(parse_set(test::soundloc_set(), "t.yaml"), options(3));
    test::SoundLocRun rec;
    OfflineExecutor exec(g);
    exec.set_observer(&rec);
    exec.start({});
    if (masked) test::send_frequencies(*g.find_agent("soundloc"), std::vector<float>(kHorn.begin(), kHorn.end()));
    exec.run(x);
    exec.stop();
    ASSERT_FALSE(rec.tracks.empty());
    int on_horn = 0, on_source = 0;
    for (const auto& s : rec.tracks) {
      for (const auto& t : s.tracks.tracks) {
        on_horn += angular_distance(t.azimuth, -100.0) < 10.0;
        on_source += angular_distance(t.azimuth, 30.0) < 10.0;
      }
    }
    if (masked) {
      EXPECT_EQ(on_horn, 0);
      EXPECT_GT(on_source, static_cast<int>(rec.tracks.size()) / 2);
    } else {
      EXPECT_GT(on_horn, static_cast<int>(rec.tracks.size()) / 2);
    }
  }
}

TEST(SoundLocAgent, ConfigureRejectsArraysWithFewerThan3Mics) {
  Graph g = build_graph(parse_set(test::soundloc_set("binaural"), "t.yaml"), options(2));
  const std::string e = configure_error(g);
  EXPECT_NE(e.find("soundloc"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 3 mics"), std::string::npos) << e;
}

TEST(SoundLocAgent, ConfigureRejectsCoincidentMics) {
  Graph g = build_graph(parse_set(test::soundloc_set(), "t.yaml"), options(3));
  g.array->mics[2] = g.array->mics[0];  // past the array loader's own check
  const std::string e = configure_error(g);
  EXPECT_NE(e.find("mics 0 and 2 coincide"), std::string::npos) << e;
}

TEST(SoundLocAgent, ConfigureRejectsCollinearMicsAndAMissingArray) {
  Graph g = build_graph(parse_set(test::soundloc_set(), "t.yaml"), options(3));
  g.array->mics = {{0, 0, 0}, {0.1, 0, 0}, {0.25, 0, 0}};
  EXPECT_NE(configure_error(g).find("collinear"), std::string::npos);
  Graph g2 = build_graph(parse_set("name: t\nagents:\n  - {name: soundloc}\naudio:\n  - {from: input, to: soundloc.mics}\n", "t.yaml"),
                         options(3));
  EXPECT_NE(configure_error(g2).find("needs the set's microphone array"), std::string::npos);
}

TEST(SoundLocAgent, ConfigureRejectsAnEmptyBand) {
  Graph g = build_graph(parse_set(test::soundloc_set("aira3", "{freq_min: 4000, freq_max: 3000}"), "t.yaml"), options(3));
  const std::string e = configure_error(g);
  EXPECT_NE(e.find("freq_max"), std::string::npos) << e;
}

TEST(SoundLocAgent, AzimuthOffsetTurnsEveryPublishedDirection) {
  // A source at 170° with a +25° offset is published at -165° (wrapped), on both topics.
  auto x = test::point_source(test::aira3(), test::bursty_noise(3.0, 0.4, 0.1, 0.05, 4), 170.0, 1.2);
  test::add_sensor_noise(x, 0.0005, 9);
  auto run = [&](const std::string& params) {
    Graph g = build_graph(parse_set(test::soundloc_set("aira3", params), "t.yaml"), options(3));
    test::SoundLocRun rec;
    OfflineExecutor exec(g);
    exec.set_observer(&rec);
    exec.start({});
    exec.run(x);
    exec.stop();
    return rec;
  };
  const auto plain = run("{}");
  const auto turned = run("{azimuth_offset: 25.0}");
  ASSERT_FALSE(plain.theta.empty());
  ASSERT_EQ(turned.theta.size(), plain.theta.size());
  for (size_t i = 0; i < plain.theta.size(); ++i) {
    ASSERT_EQ(turned.theta[i].second.size, plain.theta[i].second.size);
    for (size_t k = 0; k < plain.theta[i].second.doas.size(); ++k) {
      const double expected = wrap180(plain.theta[i].second.doas[k] + 25.0);
      EXPECT_NEAR(turned.theta[i].second.doas[k], expected, 1e-4);
      EXPECT_GT(turned.theta[i].second.doas[k], -180.0f);
      EXPECT_LE(turned.theta[i].second.doas[k], 180.0f);
    }
  }
  EXPECT_LT(angular_distance(turned.theta.back().second.doas[0], -165.0), 1.5);
  ASSERT_FALSE(turned.tracks.back().tracks.tracks.empty());
  EXPECT_LT(angular_distance(turned.tracks.back().tracks.tracks[0].azimuth, -165.0), 1.5);
  // Out of range is a configuration error naming the parameter.
  std::string error;
  try {
    Graph g = build_graph(parse_set(test::soundloc_set("aira3", "{azimuth_offset: 270.0}"), "t.yaml"), options(3));
    error = configure_error(g);
  } catch (const ConfigError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("azimuth_offset"), std::string::npos) << error;
}
