// Reverberation time: the measurement on known decays, and the fit of wall absorption to a
// target RT60 (within 5 % at 0.25, 0.5 and 1.0 s), and unreachable targets.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "masa/sim/decay.hpp"
#include "masa/sim/image_source.hpp"
#include "masa/sim/rt60_fit.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

TEST(Decay, MeasuresAnExponentialDecayExactly) {
  const int fs = 48000;
  for (double t60 : {0.2, 0.6, 1.5}) {
    std::vector<double> e(static_cast<size_t>(t60 * 1.5 * fs));
    for (size_t i = 0; i < e.size(); ++i) e[i] = std::pow(10.0, -6.0 * (static_cast<double>(i) / fs) / t60);
    const DecayMeasurement m = measure_decay_energy(e, fs);
    // The truncation of the tail bends the curve slightly near its end; T30 is barely touched.
    EXPECT_NEAR(m.t20, t60, 0.005 * t60);
    EXPECT_NEAR(m.t30, t60, 0.01 * t60);
  }
}

TEST(Decay, ShortRangeGivesNoT30) {
  std::vector<double> e(4800);
  for (size_t i = 0; i < e.size(); ++i) e[i] = std::pow(10.0, -3.0 * i / 4800.0);  // 30 dB only
  const DecayMeasurement m = measure_decay_energy(e, 48000);
  EXPECT_FALSE(std::isfinite(m.t30));
}

class Rt60Target : public ::testing::TestWithParam<double> {};

TEST_P(Rt60Target, FitWithinFivePercentOfTarget) {
  const double target = GetParam();
  const std::array<double, 3> size{6.0, 4.5, 3.0};
  const Vec3 mic{2.3, 1.9, 1.2};
  const std::vector<Vec3> probes{{3.5, 2.1, 1.3}, {2.1, 3.2, 1.1}};
  ImageSourceOptions o;
  const auto t0 = std::chrono::steady_clock::now();
  const Rt60Fit fit = fit_absorption_to_rt60(size, target, probes, mic, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NEAR(fit.measured.rt60(), target, 0.05 * target);
  EXPECT_TRUE(std::isfinite(fit.measured.t30));
  // An independent measurement on a fresh response at another position.
  ShoeboxRoom room{size, fit.absorption};
  const Vec3 mics[1] = {mic};
  const auto rir = image_source_rirs(room, {4.2, 3.0, 1.6}, mics, o)[0];
  const DecayMeasurement m = measure_decay(rir, o.sample_rate);
  EXPECT_NEAR(m.rt60(), target, 0.05 * target) << "T20 " << m.t20 << " T30 " << m.t30;
  // A specular shoebox decays more slowly than Sabine predicts: the fit needs more absorption.
  EXPECT_LT(fit.absorption[0], 1.0);
  EXPECT_GT(fit.absorption[0], fit.sabine_absorption * 0.9);
  std::printf("rt60 %.2f: alpha %.3f (Sabine %.3f), T20 %.3f T30 %.3f, %d iterations, %.2f s\n", target,
              fit.absorption[0], fit.sabine_absorption, fit.measured.t20, fit.measured.t30, fit.iterations, secs);
}

INSTANTIATE_TEST_SUITE_P(Targets, Rt60Target, ::testing::Values(0.25, 0.5, 1.0));

TEST(Rt60Fit, TooDryForTheRoomIsAClearError) {
  const std::array<double, 3> size{3.0, 3.0, 2.5};
  const std::vector<Vec3> probes{{2.0, 1.5, 1.2}};
  try {
    fit_absorption_to_rt60(size, 0.05, probes, {1.0, 1.4, 1.2}, {});
    FAIL() << "expected an error";
  } catch (const SceneError& e) {
    EXPECT_THAT_TEXT(e.what(), "unreachable");
    EXPECT_THAT_TEXT(e.what(), "shortest");
  }
}

TEST(Rt60Fit, LowMaxOrderCannotReachALongRt60) {
  const std::array<double, 3> size{6.0, 5.0, 3.0};
  const std::vector<Vec3> probes{{4.0, 2.0, 1.4}};
  ImageSourceOptions o;
  o.max_order = 2;
  EXPECT_THROW(fit_absorption_to_rt60(size, 1.0, probes, {2.0, 2.5, 1.2}, o), SceneError);
}

}  // namespace
}  // namespace masa::sim
