// Geometry as the signals carry it: GCC-PHAT time differences on anechoic scenes match the
// exact geometry (near field) within 0.25 samples, a distant source at 24 azimuths matches
// the far-field model of docs/design.md §2.2, and a moving source follows its azimuth track.
#include <gtest/gtest.h>

#include <cmath>

#include "masa/dsp/real_fft.hpp"
#include "masa/core/angles.hpp"
#include "masa/sim/scene.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

using testing::base_scene;
using testing::channel;
using testing::gcc_phat_delay;
using testing::noise_source;

constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};

TEST(Tdoa, AnechoicPairsMatchTheExactGeometry) {
  double worst = 0.0;
  for (const auto& [az, dist, h] : std::vector<std::tuple<double, double, double>>{
           {0, 1.2, 0.0}, {90, 1.3, 0.0}, {-135, 1.5, 0.2}, {33, 0.8, -0.3}}) {
    SceneSpec s = base_scene(1.0);
    s.sources.push_back(noise_source("src", az, dist));
    s.sources[0].height = h;
    const RenderedScene r = render_scene(s, {});
    const Vec3 p = source_position(s, s.sources[0], 0.0);
    for (const auto& pr : kPairs) {
      const double expected = (norm(p - r.mic_positions[static_cast<size_t>(pr[1])]) -
                               norm(p - r.mic_positions[static_cast<size_t>(pr[0])])) /
                              s.array.speed_of_sound * r.sample_rate;
      const double got = gcc_phat_delay(channel(r, pr[0]), channel(r, pr[1]), 8);
      worst = std::max(worst, std::abs(got - expected));
      EXPECT_NEAR(got, expected, 0.25) << "azimuth " << az << ", pair " << pr[0] << "-" << pr[1];
    }
  }
  std::printf("near field: worst GCC-PHAT TDOA error %.3f samples\n", worst);
}

TEST(Tdoa, TwentyFourAzimuthsMatchTheFarFieldModel) {
  // A source 100 m away in a very large anechoic space: the near-field curvature over the
  // 0.18 m array is d^2 / 2r = 0.16 mm, 0.02 samples.
  double worst = 0.0;
  for (int i = 0; i < 24; ++i) {
    const double az = wrap180(15.0 * i);
    SceneSpec s = base_scene(0.5);
    s.room.size = {300.0, 300.0, 30.0};
    s.array_position = {150.0, 150.0, 15.0};
    s.sources.push_back(noise_source("far", az, 100.0));
    const RenderedScene r = render_scene(s, {});
    for (const auto& pr : kPairs) {
      const double expected = (s.array.arrival_time(pr[1], az) - s.array.arrival_time(pr[0], az)) * r.sample_rate;
      const double got = gcc_phat_delay(channel(r, pr[0]), channel(r, pr[1]), 8);
      worst = std::max(worst, std::abs(got - expected));
      EXPECT_NEAR(got, expected, 0.25) << "azimuth " << az << ", pair " << pr[0] << "-" << pr[1];
    }
  }
  std::printf("far field, 24 azimuths: worst TDOA error vs arrival_time() %.3f samples\n", worst);
}

TEST(Tdoa, TurnedArrayKeepsAzimuthsInTheArrayFrame) {
  SceneSpec s = base_scene(0.5);
  s.room.size = {300.0, 300.0, 30.0};
  s.array_position = {150.0, 150.0, 15.0};
  s.array_yaw_deg = 70.0;
  s.sources.push_back(noise_source("far", 40.0, 100.0));
  const RenderedScene r = render_scene(s, {});
  for (const auto& pr : kPairs) {
    const double expected = (s.array.arrival_time(pr[1], 40.0) - s.array.arrival_time(pr[0], 40.0)) * r.sample_rate;
    EXPECT_NEAR(gcc_phat_delay(channel(r, pr[0]), channel(r, pr[1])), expected, 0.25);
  }
}

// Azimuth whose exact (near-field, distance r) time differences best fit the measured ones.
double fit_azimuth(const SceneSpec& s, const SourceSpec& src, const std::vector<Vec3>& mics, const double measured[3]) {
  double best = 0.0, best_err = INFINITY;
  for (int k = -1800; k < 1800; ++k) {
    SourceSpec probe = src;
    probe.azimuth = {{0.0, k * 0.1}};
    const Vec3 p = source_position(s, probe, 0.0);
    double err = 0.0;
    for (int q = 0; q < 3; ++q) {
      const double e =
          (norm(p - mics[static_cast<size_t>(kPairs[q][1])]) - norm(p - mics[static_cast<size_t>(kPairs[q][0])])) /
              s.array.speed_of_sound * s.sample_rate -
          measured[q];
      err += e * e;
    }
    if (err < best_err) {
      best_err = err;
      best = k * 0.1;
    }
  }
  return best;
}

TEST(MovingSource, FollowsItsAzimuthTrack) {
  SceneSpec s = base_scene(4.0);
  SourceSpec src = noise_source("mover", 0.0, 1.2);
  src.azimuth = {{0.5, -30.0}, {3.5, 30.0}};  // 20 deg/s
  s.sources.push_back(src);
  const RenderedScene r = render_scene(s, {});
  ASSERT_TRUE(r.sources[0].moving);
  // Truth knots: start, the two knots, end.
  const auto& knots = r.sources[0].azimuth;
  ASSERT_GE(knots.size(), 4u);
  EXPECT_DOUBLE_EQ(knots.front().deg, -30.0);
  EXPECT_DOUBLE_EQ(knots.back().deg, 30.0);
  const std::vector<float> c[3] = {channel(r, 0), channel(r, 1), channel(r, 2)};
  const size_t win = 4800;  // 0.1 s
  double worst = 0.0;
  for (size_t a = 0; a + win <= r.frames; a += win) {
    double tdoa[3];
    for (int q = 0; q < 3; ++q) {
      tdoa[q] = gcc_phat_delay(std::span<const float>(c[kPairs[q][0]]).subspan(a, win),
                               std::span<const float>(c[kPairs[q][1]]).subspan(a, win), 8);
    }
    const double t_mid = (static_cast<double>(a) + win / 2.0) / r.sample_rate;
    const double truth = azimuth_at(src.azimuth, t_mid);
    const double est = fit_azimuth(s, src, r.mic_positions, tdoa);
    worst = std::max(worst, angular_distance(est, truth));
    EXPECT_NEAR(angular_difference(est, truth), 0.0, 1.5) << "t = " << t_mid;
  }
  std::printf("moving source: worst azimuth error %.2f deg over 0.1 s windows\n", worst);
}

TEST(MovingSource, ReverberantSweepHasNoClicks) {
  // A 1 kHz tone swept around the array in a reverberant room: the cross-fade between
  // responses changes only its amplitude and phase slowly, so nothing lands far from 1 kHz.
  SceneSpec s = base_scene(3.0);
  s.room.anechoic = false;
  s.room.rt60 = 0.3;
  SourceSpec src = noise_source("mover", -60.0, 1.4, "tone");
  src.azimuth = {{0.0, -60.0}, {3.0, 60.0}};
  s.sources.push_back(src);
  const RenderedScene r = render_scene(s, {});
  const auto x = channel(r, 0);
  // Welch spectrum over the steady part (after the onset, before the fade-out).
  const size_t frame = 4096;
  std::vector<double> psd(frame / 2 + 1, 0.0);
  masa::dsp::RealFftDouble fft(frame);
  double* buf = fft.time();
  const std::complex<double>* spec = fft.freq();
  for (size_t a = 24000; a + frame <= x.size() - 24000; a += frame / 2) {
    for (size_t i = 0; i < frame; ++i) buf[i] = x[a + i] * (0.5 - 0.5 * std::cos(2.0 * 3.14159265358979 * i / frame));
    fft.forward();
    for (size_t k = 0; k < fft.bins(); ++k) psd[k] += std::norm(spec[k]);
  }
  double total = 0.0, far = 0.0;
  for (size_t k = 0; k < psd.size(); ++k) {
    const double f = static_cast<double>(k) * r.sample_rate / frame;
    total += psd[k];
    if (f < 700.0 || f > 1300.0) far += psd[k];
  }
  const double db = 10.0 * std::log10(far / total);
  std::printf("moving tone: energy away from 1 kHz %.1f dB\n", db);
  EXPECT_LT(db, -50.0);
}

}  // namespace
}  // namespace masa::sim
