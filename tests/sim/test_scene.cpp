// Scene rendering: determinism, composition (mixture = images + noise, image = response *
// dry), 1/r levels, repetition, the output ceiling, provider requests and clear errors.
#include <gtest/gtest.h>

#include <cmath>

#include "masa/sim/convolution.hpp"
#include "masa/sim/image_source.hpp"
#include "masa/sim/scene.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

using testing::base_scene;
using testing::channel;
using testing::noise_source;

// A provider that stands in for the speech corpus and urban synthesizers: seeded noise
// bursts, with the requests it saw.
struct FakeProvider {
  std::shared_ptr<std::vector<SignalRequest>> seen = std::make_shared<std::vector<SignalRequest>>();
  SourceSignal operator()(const SignalRequest& r) const {
    seen->push_back(r);
    if (r.voice == "ru" && r.cls == "speech" && missing_ru) {
      throw std::runtime_error("voice ru is not installed: apt install asterisk-core-sounds-ru-g722");
    }
    SourceSignal s;
    const size_t n = static_cast<size_t>(std::llround(r.duration_s * r.sample_rate));
    s.samples.assign(n, 0.0f);
    uint64_t x = r.seed | 1;
    for (size_t i = n / 4; i < n / 2; ++i) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      s.samples[i] = static_cast<float>(static_cast<double>(x % 2001) / 1000.0 - 1.0) * 0.1f;
    }
    s.activity = {{r.duration_s / 4, r.duration_s / 2}};
    return s;
  }
  bool missing_ru = false;
};

SceneSpec reverberant_scene() {
  SceneSpec s = base_scene(3.0);
  s.room.anechoic = false;
  s.room.rt60 = 0.3;
  SourceSpec t;
  t.id = "target";
  t.role = "target";
  t.cls = "speech";
  t.voice = "ru";
  t.distance = 1.2;
  s.sources.push_back(t);
  SourceSpec horn = noise_source("horn", -120.0, 1.5, "car_horn");
  s.sources.push_back(horn);
  SourceSpec mover = noise_source("mover", 60.0, 1.3, "chirp");
  mover.azimuth = {{0.0, 60.0}, {3.0, 100.0}};
  mover.level_db = -6.0;
  s.sources.push_back(mover);
  s.diffuse.type = "pink";
  s.diffuse.snr_db = 20.0;
  s.sensor_snr_db = 40.0;
  return s;
}

TEST(Scene, SameSpecGivesIdenticalResults) {
  const SceneSpec s = reverberant_scene();
  const RenderedScene a = render_scene(s, FakeProvider{}), b = render_scene(s, FakeProvider{});
  EXPECT_EQ(a.mixture, b.mixture);
  for (size_t i = 0; i < a.sources.size(); ++i) {
    EXPECT_EQ(a.sources[i].image, b.sources[i].image);
    EXPECT_EQ(a.sources[i].dry, b.sources[i].dry);
  }
  EXPECT_EQ(a.rt60_measured.t30, b.rt60_measured.t30);
  SceneSpec other = s;
  other.seed = 8;
  const RenderedScene c = render_scene(other, FakeProvider{});
  EXPECT_NE(a.mixture, c.mixture);
}

TEST(Scene, RequestsCarryVoiceDurationRateAndDerivedSeeds) {
  FakeProvider p;
  SceneSpec s = reverberant_scene();
  s.speech_subset = "validation";
  const RenderedScene r = render_scene(s, p);
  ASSERT_EQ(p.seen->size(), 2u);  // the chirp is built in
  EXPECT_EQ((*p.seen)[0].cls, "speech");
  EXPECT_EQ((*p.seen)[0].voice, "ru");
  EXPECT_EQ((*p.seen)[0].speech_subset, "validation");
  EXPECT_EQ((*p.seen)[0].sample_rate, 48000);
  EXPECT_DOUBLE_EQ((*p.seen)[0].duration_s, 3.0);
  EXPECT_EQ((*p.seen)[0].seed, derived_seed(7, 0, "signal"));
  EXPECT_EQ((*p.seen)[1].cls, "car_horn");
  EXPECT_NE((*p.seen)[0].seed, (*p.seen)[1].seed);
  EXPECT_EQ(r.sources[0].signal_seed, (*p.seen)[0].seed);
}

TEST(Scene, MixtureIsTheSumOfImagesWithoutNoise) {
  SceneSpec s = reverberant_scene();
  s.diffuse.type = "none";
  s.sensor_snr_db.reset();
  const RenderedScene r = render_scene(s, FakeProvider{});
  const auto x = channel(r, 0);
  double worst = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    double sum = 0.0;
    for (const auto& src : r.sources) sum += src.image[i];
    worst = std::max(worst, std::abs(sum - x[i]));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Scene, ImageIsTheResponseConvolvedWithTheDrySignal) {
  SceneSpec s = base_scene(1.0);
  s.room.anechoic = false;
  s.room.absorption = WallArray{0.4, 0.4, 0.4, 0.4, 0.4, 0.4};
  s.sources.push_back(noise_source("src", 30.0, 1.1));
  s.sources[0].level_db = 30.0;  // loud enough that the output ceiling scales everything
  const RenderedScene r = render_scene(s, {});
  EXPECT_LT(r.output_gain, 1.0);
  double peak = 0.0;
  for (float v : r.mixture) peak = std::max(peak, static_cast<double>(std::abs(v)));
  EXPECT_LE(peak, 0.95 + 1e-6);
  // Recompute the image from the dry signal and a fresh response.
  const auto mics = mic_positions(s);
  ImageSourceOptions o;
  o.length_s = static_cast<double>(r.rir_length - 22) / 48000.0;
  const auto h = image_source_rirs(r.room, source_position(s, s.sources[0], 0.0), mics, o);
  const auto y = convolve(r.sources[0].dry, {h[0]}, r.frames);
  double err = 0.0, e = 0.0;
  for (size_t i = 0; i < r.frames; ++i) {
    err += (y[0][i] - r.sources[0].image[i]) * (y[0][i] - r.sources[0].image[i]);
    e += y[0][i] * y[0][i];
  }
  EXPECT_LT(err / e, 1e-8);
}

TEST(Scene, LevelsFallAsOneOverDistance) {
  // The image is taken at mic0, which sits off the array centre the distance is measured from.
  double p[2], dm[2];
  int k = 0;
  for (double d : {1.0, 2.0}) {
    SceneSpec s = base_scene(1.0);
    // Pink, not white: a fractional delay's windowed sinc loses ~0.1 dB of white noise near Nyquist.
    s.sources.push_back(noise_source("src", 0.0, d, "pink_noise"));
    const RenderedScene r = render_scene(s, {});
    double acc = 0.0, dry = 0.0;
    for (size_t i = 0; i < r.frames; ++i) {
      acc += static_cast<double>(r.sources[0].image[i]) * r.sources[0].image[i];
      dry += static_cast<double>(r.sources[0].dry[i]) * r.sources[0].dry[i];
    }
    p[k] = acc;
    dm[k] = norm(source_position(s, s.sources[0], 0.0) - r.mic_positions[0]);
    // The image carries the dry level less 1/r spreading (bar the few samples of delay at the edges).
    EXPECT_NEAR(10.0 * std::log10(acc / dry), -20.0 * std::log10(dm[k]), 0.05);
    ++k;
  }
  EXPECT_NEAR(10.0 * std::log10(p[0] / p[1]), 20.0 * std::log10(dm[1] / dm[0]), 0.05);
}

TEST(Scene, RepeatTilesThePeriodAndTheTruth) {
  SceneSpec s = reverberant_scene();
  s.repeat = 3;
  const RenderedScene r = render_scene(s, FakeProvider{});
  const size_t n = 3 * 48000;
  ASSERT_EQ(r.frames, 3 * n);
  for (size_t i = 0; i < n * 3; i += 997) {
    ASSERT_EQ(r.mixture[i * 3], r.mixture[((i + n) % (3 * n)) * 3]);
  }
  ASSERT_EQ(r.sources[0].activity.size(), 3u);
  EXPECT_DOUBLE_EQ(r.sources[0].activity[2].first, 0.75 + 6.0);
  EXPECT_DOUBLE_EQ(r.sources[1].azimuth.back().t, 9.0);
  // The moving source jumps back at each period start.
  const auto& k = r.sources[2].azimuth;
  EXPECT_DOUBLE_EQ(k.front().deg, 60.0);
  EXPECT_DOUBLE_EQ(k.back().deg, 100.0);
  // The reverberant tail of one period wraps into the next: period 2 starts with sound.
  double e = 0.0;
  for (size_t i = n; i < n + 2400; ++i) e += std::abs(r.sources[2].image[i]);
  EXPECT_GT(e, 0.0);
}

TEST(Scene, StartAndEndSilenceTheSource) {
  SceneSpec s = base_scene(2.0);
  s.sources.push_back(noise_source("src", 0.0, 1.0));
  s.sources[0].start_s = 0.5;
  s.sources[0].end_s = 1.5;
  const RenderedScene r = render_scene(s, {});
  ASSERT_EQ(r.sources[0].activity.size(), 1u);
  EXPECT_DOUBLE_EQ(r.sources[0].activity[0].first, 0.5);
  EXPECT_DOUBLE_EQ(r.sources[0].activity[0].second, 1.5);
  EXPECT_EQ(r.sources[0].dry[100], 0.0f);
  EXPECT_EQ(r.sources[0].dry[80000], 0.0f);
  EXPECT_NE(r.sources[0].dry[48000], 0.0f);
}

void expect_error(const SceneSpec& s, const std::vector<std::string>& parts, const FakeProvider& p = {}) {
  try {
    render_scene(s, p);
    ADD_FAILURE() << "expected an error";
  } catch (const SceneError& e) {
    for (const auto& part : parts) EXPECT_THAT_TEXT(e.what(), part);
  }
}

TEST(SceneErrors, SourceOutsideTheRoom) {
  SceneSpec s = base_scene(1.0);
  s.sources.push_back(noise_source("far", 0.0, 4.0));
  expect_error(s, {"sources[0] 'far'", "outside the room", "6 x 5 x 3 m"});
}

TEST(SceneErrors, MovingSourceLeavingTheRoom) {
  SceneSpec s = base_scene(2.0);
  s.sources.push_back(noise_source("mover", 0.0, 2.7));
  s.sources[0].azimuth = {{0.0, 0.0}, {2.0, 180.0}};  // both ends fit; at 90 deg it passes the y = 5 m wall
  expect_error(s, {"sources[0] 'mover'", "at t = ", "outside the room"});
}

TEST(SceneErrors, MicOutsideTheRoom) {
  SceneSpec s = base_scene(1.0);
  s.array_position = {0.1, 2.0, 1.2};  // mic2 sits 0.156 m behind the origin
  s.sources.push_back(noise_source("src", 0.0, 1.0));
  expect_error(s, {"array: mic 2", "outside the room"});
}

TEST(SceneErrors, UnreachableRt60) {
  SceneSpec s = base_scene(1.0);
  s.room.anechoic = false;
  s.room.size = {3.0, 3.0, 2.5};
  s.array_position = {1.5, 1.5, 1.2};
  s.room.rt60 = 0.04;
  s.sources.push_back(noise_source("src", 0.0, 1.0));
  expect_error(s, {"room.rt60", "unreachable", "shortest"});
}

TEST(SceneErrors, UnknownVoiceAndClass) {
  SceneSpec s = base_scene(1.0);
  SourceSpec t;
  t.id = "talker";
  t.voice = "de";
  s.sources.push_back(t);
  expect_error(s, {"sources[0] 'talker'", "unknown voice 'de'", "en, es, fr, it, ru"});
  s.sources[0].cls = "trumpet";
  expect_error(s, {"unknown class 'trumpet'", "car_horn"});
}

TEST(SceneErrors, ProviderFailuresNameTheSource) {
  SceneSpec s = reverberant_scene();
  FakeProvider p;
  p.missing_ru = true;
  expect_error(s, {"sources[0] 'target'", "asterisk-core-sounds-ru-g722"}, p);
}

TEST(SceneErrors, RoomSpecMistakes) {
  SceneSpec s = base_scene(1.0);
  s.sources.push_back(noise_source("src", 0.0, 1.0));
  s.room.anechoic = false;
  expect_error(s, {"room: give rt60"});
  s.room.rt60 = 0.3;
  s.room.absorption = WallArray{0.3, 0.3, 0.3, 0.3, 0.3, 0.3};
  expect_error(s, {"not both"});
  s.room.rt60.reset();
  (*s.room.absorption)[4] = 1.5;
  expect_error(s, {"room.absorption", "floor"});
}

TEST(SceneErrors, RolesAndIds) {
  SceneSpec s = base_scene(1.0);
  s.sources.push_back(noise_source("a", 0.0, 1.0));
  s.sources.push_back(noise_source("a", 90.0, 1.0));
  expect_error(s, {"id used twice"});
  s.sources[1].id = "b";
  s.sources[0].role = s.sources[1].role = "target";
  expect_error(s, {"at most one"});
  s.sources[1].role = "boss";
  expect_error(s, {"role must be"});
  s.sources[1].role = "interferer";
  s.sources[1].id = "../x";
  expect_error(s, {"id must be"});
}

}  // namespace
}  // namespace masa::sim
