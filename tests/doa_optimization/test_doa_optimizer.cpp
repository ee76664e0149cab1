// Algorithms 1 and 2 on hand-made quality sequences and noiseless synthetic landscapes.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>

#include "masa/core/angles.hpp"
#include "masa/doa_optimization/doa_optimizer.hpp"

using namespace masa::doaopt;

namespace {

OptimizerParams stoi_params(bool merge = false) {
  OptimizerParams p;
  p.q_max = quality_max(QualityType::Stoi);
  p.merge = merge;
  return p;
}

// A concave peak: 0.72 far away, 0.88 at θ*, 10° wide; flat beyond `plateau`.
double concave(double theta, double peak_at, double plateau = 180.0) {
  const double e = std::min(std::abs(masa::angular_difference(theta, peak_at)), plateau);
  return 0.72 + 0.16 * std::exp(-0.5 * (e / 10.0) * (e / 10.0));
}

// Runs `windows` windows where the quality is that of the θ_corr just published.
double run(DoaOptimizer& opt, double start, int windows, const std::function<double(double, int)>& quality) {
  double theta = opt.start(start);
  for (int k = 0; k < windows; ++k) theta = opt.update(quality(theta, k));
  return theta;
}

}  // namespace

TEST(DoaOptimizer, FirstStepByHand) {
  DoaOptimizer opt;
  opt.configure(stoi_params());
  EXPECT_DOUBLE_EQ(opt.start(10.0), 10.0);
  // θ_p = 0, Q_p = 0 (all variables start at 0): ∇Q = (1 − 0.8 − 0)/(10 − 0 + ε).
  const double g = 0.2 / (10.0 + 1e-8);
  const double m = 0.1 * g, v = 0.001 * g * g;
  const double expected = 10.0 - 0.3 * m / (std::sqrt(v) + 1e-8);
  EXPECT_NEAR(opt.update(0.8), expected, 1e-9);
  EXPECT_NEAR(opt.state().q_c, 0.2, 1e-12);
  EXPECT_NEAR(opt.state().gradient, g, 1e-15);
  EXPECT_DOUBLE_EQ(opt.state().theta_p, 10.0);
}

TEST(DoaOptimizer, QualityNormUsesQMax) {
  EXPECT_EQ(quality_max(QualityType::Stoi), 1.0);
  EXPECT_EQ(quality_max(QualityType::Sdr), 100.0);
  OptimizerParams p;
  p.q_max = quality_max(QualityType::Sdr);
  p.merge = false;
  DoaOptimizer opt;
  opt.configure(p);
  opt.start(5.0);
  opt.update(15.0);
  EXPECT_DOUBLE_EQ(opt.state().q_c, 85.0);
  opt.update(17.5);
  EXPECT_DOUBLE_EQ(opt.state().q_p, 85.0);
  EXPECT_DOUBLE_EQ(opt.state().q_c, 82.5);
}

TEST(DoaOptimizer, RemembersBestAfterTheHistoryFillsAndResetsAfterINcmWindows) {
  DoaOptimizer opt;
  opt.configure(stoi_params());
  opt.start(12.0);  // i_calc = 1
  for (int k = 0; k < 3; ++k) opt.update(0.80);
  EXPECT_EQ(opt.state().i_calc, 4);
  EXPECT_FALSE(opt.state().theta_best);
  EXPECT_DOUBLE_EQ(opt.state().q_best, 1.0);  // Q_best ← Q_MAX
  const double theta_at_best = opt.update(0.85);  // i_calc = 5 = length(θ_hist): evaluated
  ASSERT_TRUE(opt.state().theta_best);
  EXPECT_DOUBLE_EQ(*opt.state().theta_best, theta_at_best);  // θ_best ← θ_c
  EXPECT_NEAR(opt.state().q_best, 0.15, 1e-12);
  // Nine worse windows: no reset yet; the tenth (i_ncm = 10) resets to θ_best.
  for (int k = 0; k < 9; ++k) opt.update(0.70);
  EXPECT_EQ(opt.state().i_nocorr, 9);
  EXPECT_EQ(opt.state().resets, 0);
  const double after = opt.update(0.70);
  EXPECT_EQ(opt.state().resets, 1);
  EXPECT_DOUBLE_EQ(after, theta_at_best);
  EXPECT_EQ(opt.state().i_calc, 0);
  EXPECT_EQ(opt.state().i_nocorr, 0);
  EXPECT_DOUBLE_EQ(opt.state().theta_p, 0.0);
  EXPECT_DOUBLE_EQ(opt.state().q_c, 0.0);
  EXPECT_FALSE(opt.state().theta_best);   // θ_best ← None
  EXPECT_FALSE(opt.state().q_best_set);  // the next evaluated window becomes the best
  for (int k = 0; k < 4; ++k) opt.update(0.70);
  EXPECT_EQ(opt.state().i_calc, 4);
  opt.update(0.60);  // worse than the old best, but the first evaluated one since the reset
  ASSERT_TRUE(opt.state().theta_best);
  EXPECT_NEAR(opt.state().q_best, 0.40, 1e-12);
}

TEST(DoaOptimizer, WarmupWindowsDelayTheFirstBestWithoutChangingTheHistory) {
  OptimizerParams p = stoi_params();
  p.warmup_windows = 8;  // the reference's current code
  DoaOptimizer opt;
  opt.configure(p);
  opt.start(12.0);  // i_calc = 1
  for (int k = 0; k < 6; ++k) opt.update(0.80);
  EXPECT_EQ(opt.state().i_calc, 7);
  EXPECT_FALSE(opt.state().theta_best);  // the paper's 5 would have evaluated two windows ago
  const double theta_at_best = opt.update(0.85);
  ASSERT_TRUE(opt.state().theta_best);
  EXPECT_DOUBLE_EQ(*opt.state().theta_best, theta_at_best);
  // After a reset the warm-up is 8 again.
  for (int k = 0; k < 10; ++k) opt.update(0.70);
  EXPECT_EQ(opt.state().resets, 1);
  for (int k = 0; k < 7; ++k) opt.update(0.70);
  EXPECT_FALSE(opt.state().theta_best);
  opt.update(0.70);
  EXPECT_TRUE(opt.state().theta_best);
}

TEST(DoaOptimizer, LiteralReadingKeepsTheBestQualityAcrossResets) {
  OptimizerParams p = stoi_params();
  p.keep_best_quality_on_reset = true;
  DoaOptimizer opt;
  opt.configure(p);
  opt.start(12.0);
  for (int k = 0; k < 3; ++k) opt.update(0.80);
  const double theta_at_best = opt.update(0.85);
  for (int k = 0; k < 10; ++k) opt.update(0.70);
  ASSERT_EQ(opt.state().resets, 1);
  EXPECT_FALSE(opt.state().theta_best);
  EXPECT_TRUE(opt.state().q_best_set);
  EXPECT_NEAR(opt.state().q_best, 0.15, 1e-12);
  // No window beats 0.15 again: the next reset returns to the θ that gave it.
  for (int k = 0; k < 14; ++k) opt.update(0.70);
  EXPECT_EQ(opt.state().resets, 2);
  EXPECT_DOUBLE_EQ(opt.theta(), theta_at_best);
}

// The reference's current code zeroes Adam's moments at a reset; by default (the paper's listing,
// which says nothing) they are kept.
TEST(DoaOptimizer, ResetMomentsZeroesMAndVAtAResetOnlyWhenAsked) {
  for (bool zero : {false, true}) {
    OptimizerParams p = stoi_params();
    p.reset_moments = zero;
    DoaOptimizer opt;
    opt.configure(p);
    opt.start(12.0);
    for (int k = 0; k < 3; ++k) opt.update(0.80);
    opt.update(0.85);
    for (int k = 0; k < 9; ++k) opt.update(0.70 - 0.01 * k);
    const double m = opt.state().m, v = opt.state().v;
    ASSERT_NE(m, 0.0);
    opt.update(0.60);
    ASSERT_EQ(opt.state().resets, 1);
    if (zero) {
      EXPECT_EQ(opt.state().m, 0.0);
      EXPECT_EQ(opt.state().v, 0.0);
    } else {
      EXPECT_NE(opt.state().m, 0.0);  // kept (and updated by the window that caused the reset)
      EXPECT_GT(opt.state().v, 0.0);
      EXPECT_NE(opt.state().m, m);
      EXPECT_NE(opt.state().v, v);
    }
  }
}

TEST(DoaOptimizer, AnImprovementRestartsTheCountOfWindowsWithout) {
  DoaOptimizer opt;
  opt.configure(stoi_params());
  opt.start(12.0);
  for (int k = 0; k < 4; ++k) opt.update(0.80);  // best = 0.20
  for (int k = 0; k < 6; ++k) opt.update(0.75);
  EXPECT_EQ(opt.state().i_nocorr, 6);
  opt.update(0.82);  // better: count back to 0
  EXPECT_EQ(opt.state().i_nocorr, 0);
  for (int k = 0; k < 9; ++k) opt.update(0.75);
  EXPECT_EQ(opt.state().resets, 0);
}

TEST(DoaOptimizer, OptCorrectionOffNeverResets) {
  OptimizerParams p = stoi_params();
  p.opt_correction = false;
  DoaOptimizer opt;
  opt.configure(p);
  opt.start(12.0);
  for (int k = 0; k < 4; ++k) opt.update(0.80);
  for (int k = 0; k < 40; ++k) opt.update(0.70);
  EXPECT_EQ(opt.state().resets, 0);
  EXPECT_FALSE(opt.state().theta_best);
}

// The paper's criterion for a good run: RMS error of the last 3/4 of θ_corr within 5°.
double rms_last_3_4(DoaOptimizer& opt, double start, int windows, const std::function<double(double, int)>& quality,
                    const std::function<double(int)>& truth) {
  double theta = opt.start(start), s = 0.0;
  int n = 0;
  for (int k = 0; k < windows; ++k) {
    theta = opt.update(quality(theta, k));
    if (k >= windows / 4) {
      const double e = masa::angular_difference(theta, truth(k));
      s += e * e;
      ++n;
    }
  }
  return std::sqrt(s / n);
}

TEST(DoaOptimizer, ConvergesOnAConcavePeakFromErrorsOf1To25Degrees) {
  for (double err : {1.0, 5.0, 10.0, 15.0, 20.0, 25.0}) {
    for (double sign : {-1.0, 1.0}) {
      DoaOptimizer opt;
      opt.configure(stoi_params());
      const double rms = rms_last_3_4(opt, sign * err, 80, [](double th, int) { return concave(th, 0.0); }, [](int) { return 0.0; });
      EXPECT_LT(rms, 5.0) << "start error " << sign * err;
    }
  }
  // Away from 0° too, when the start lies on the far side of the peak from 0° (see
  // TheFirstStepAfterAStartPointsToZero for the other side).
  for (double peak_at : {30.0, -120.0}) {
    for (double err : {1.0, 5.0, 10.0, 15.0, 20.0, 25.0}) {
      const double start = peak_at + (peak_at > 0 ? err : -err);
      DoaOptimizer opt;
      opt.configure(stoi_params());
      const double rms = rms_last_3_4(opt, start, 80, [&](double th, int) { return concave(th, peak_at); }, [&](int) { return peak_at; });
      EXPECT_LT(rms, 5.0) << "peak " << peak_at << " start " << start;
    }
  }
}

TEST(DoaOptimizer, TheFirstStepAfterAStartPointsToZero) {
  // θ_p = 0 and Q_p = 0 at the start ("all variables are initialised at 0"): the first gradient
  // is quality_norm(Q)/θ_c > 0 for θ_c > 0, so the first step always heads for 0°, whatever
  // the landscape. A documented property of the paper's Algorithm 1.
  for (double start : {20.0, -35.0, 100.0}) {
    DoaOptimizer opt;
    opt.configure(stoi_params());
    opt.start(start);
    const double next = opt.update(0.8);
    EXPECT_LT(std::abs(next), std::abs(start)) << start;
  }
}

TEST(DoaOptimizer, ProbeStartMeasuresBeforeItSteps) {
  // probe_start (not the paper): the first window steps by the probe, whatever Q is; the second
  // window's gradient is the difference of the two measured qualities over the probe.
  OptimizerParams p = stoi_params();
  p.probe_start_deg = 2.0;
  p.merge = false;
  DoaOptimizer opt;
  opt.configure(p);
  opt.start(40.0);
  EXPECT_DOUBLE_EQ(opt.update(0.80), 42.0);
  EXPECT_EQ(opt.state().gradient, 0.0);
  // Quality fell at 42°: the peak is the other way, so the step goes back below 42° (toward
  // the measured better side, not toward 0° by default: a peak above 42 would go up).
  const double next = opt.update(0.78);
  EXPECT_NEAR(opt.state().gradient, ((1 - 0.78) - (1 - 0.80)) / 2.0, 1e-9);
  EXPECT_LT(next, 42.0);
  DoaOptimizer up;
  up.configure(p);
  up.start(40.0);
  up.update(0.78);
  EXPECT_GT(up.update(0.80), 42.0);  // better at 42°: keep going up
  // Against the paper's start: on a peak at 60° from 50°, the paper's first step heads down
  // (toward 0°), the probe's heads up toward the peak.
  for (double probe : {0.0, 2.0}) {
    OptimizerParams q = stoi_params();
    q.probe_start_deg = probe;
    q.merge = false;
    DoaOptimizer o;
    o.configure(q);
    double th = o.start(50.0);
    th = o.update(concave(th, 60.0));
    th = o.update(concave(th, 60.0));
    if (probe == 0.0) EXPECT_LT(th, 50.0);
    else EXPECT_GT(th, 52.0);
  }
  OptimizerParams bad = stoi_params();
  bad.probe_start_deg = 45.0;
  EXPECT_NE(bad.validate().find("probe_start_deg"), std::string::npos);
}

TEST(DoaOptimizer, ResetsAfterOvershooting) {
  // A large η overshoots the peak; the windows past it are worse than the best, so after i_ncm
  // of them the optimizer returns to the best direction seen.
  OptimizerParams p = stoi_params();
  p.eta = 1.5;
  DoaOptimizer opt;
  opt.configure(p);
  double worst_overshoot = 0.0;
  bool returned = false;
  double theta = opt.start(20.0);
  for (int k = 0; k < 60; ++k) {
    const long resets = opt.state().resets;
    const auto best = opt.state().theta_best;
    theta = opt.update(concave(theta, 0.0));
    worst_overshoot = std::min(worst_overshoot, theta);
    if (opt.state().resets > resets && best) {
      EXPECT_DOUBLE_EQ(theta, *best);  // back to the best direction seen
      EXPECT_LT(std::abs(theta), std::abs(worst_overshoot));
      returned = true;
    }
  }
  EXPECT_LT(worst_overshoot, -5.0);  // it did overshoot the peak at 0°
  EXPECT_GE(opt.state().resets, 1);
  EXPECT_TRUE(returned);
}

TEST(DoaOptimizer, PlateauNeverProducesNaNAndTheDriftDiesOut) {
  // A flat landscape: only the first window has a gradient (Q_p = 0 at the start); then the
  // momentum decays by β_m per window. Without resets (opt_correction off) the walk stops.
  OptimizerParams p = stoi_params();
  p.opt_correction = false;
  DoaOptimizer opt;
  opt.configure(p);
  const double start = 40.0;
  double prev = start, last_step = 0.0;
  const double end = run(opt, start, 200, [&](double th, int) {
    last_step = std::abs(th - prev);
    prev = th;
    return 0.75;
  });
  for (double x : {end, opt.state().m, opt.state().v}) EXPECT_TRUE(std::isfinite(x));
  EXPECT_LT(last_step, 1e-3);
  EXPECT_LT(std::abs(end - start), 15.0);
}

TEST(DoaOptimizer, OnAPlateauEveryResetStepsTowardZero) {
  // With resets, each one sets θ_p = Q_p = 0 again, so the first gradient after it is
  // quality_norm(Q)/θ_c once more: the walk creeps toward 0°, never away, never NaN.
  DoaOptimizer opt;
  opt.configure(stoi_params());
  const double start = 40.0;
  double farthest = 0.0;
  const double end = run(opt, start, 300, [&](double th, int) {
    farthest = std::max(farthest, std::abs(th));
    return 0.75;
  });
  EXPECT_TRUE(std::isfinite(end));
  EXPECT_LE(farthest, start + 1e-9);
  EXPECT_LT(std::abs(end), start);
  EXPECT_GE(opt.state().resets, 5);
}

TEST(DoaOptimizer, ConvergesFromThePlateauEdge) {
  // The peak at 0° is 15° wide and flat beyond 15°: from 12° the slope is still felt.
  for (double start : {12.0, -12.0}) {
    DoaOptimizer opt;
    opt.configure(stoi_params());
    const double rms = rms_last_3_4(opt, start, 80, [](double th, int) { return concave(th, 0.0, 15.0); }, [](int) { return 0.0; });
    EXPECT_LT(rms, 5.0) << start;
  }
}

TEST(DoaOptimizer, NoisyQualityStillConverges) {
  // Deterministic pseudo-noise of ±0.004 (a fifth of the peak's height over 5°).
  DoaOptimizer opt;
  opt.configure(stoi_params());
  uint32_t state = 12345;
  auto noise = [&] {
    state = state * 1664525u + 1013904223u;
    return (static_cast<double>(state >> 8) / 16777216.0 - 0.5) * 0.008;
  };
  double sum_sq = 0.0;
  int n = 0;
  run(opt, 12.0, 120, [&](double th, int k) {
    if (k >= 60) {
      sum_sq += th * th;
      ++n;
    }
    return concave(th, 0.0) + noise();
  });
  EXPECT_LT(std::sqrt(sum_sq / n), 5.0);
}

// The peak drifts 0.1° per window from 0° to 15°, then stays.
double moving_peak(int k) { return 0.1 * std::min(k, 150); }

TEST(DoaOptimizer, FollowsAMovingPeak) {
  DoaOptimizer opt;
  opt.configure(stoi_params());
  double theta = opt.start(8.0), during = 0.0, after = 0.0;
  for (int k = 0; k < 350; ++k) {
    theta = opt.update(concave(theta, moving_peak(k)));
    const double e = masa::angular_difference(theta, moving_peak(k));
    (k < 200 ? during : after) = std::max(k < 200 ? during : after, std::abs(e)) * (k >= 40 ? 1.0 : 0.0);
  }
  EXPECT_LT(during, 8.0);
  EXPECT_LT(after, 2.0);
}

TEST(DoaOptimizer, LiteralReadingCannotFollowAMovedPeak) {
  // Why the reference code's reading is the default: with Q_best kept across resets, nothing
  // near the moved peak beats the quality measured at its old place, so every i_ncm windows
  // it returns there.
  OptimizerParams p = stoi_params();
  p.keep_best_quality_on_reset = true;
  DoaOptimizer opt;
  opt.configure(p);
  double theta = opt.start(8.0), s = 0.0;
  for (int k = 0; k < 350; ++k) {
    theta = opt.update(concave(theta, moving_peak(k)));
    if (k >= 250) s += std::pow(masa::angular_difference(theta, moving_peak(k)), 2);
  }
  EXPECT_GT(std::sqrt(s / 100), 5.0);
}

TEST(DoaOptimizer, StaysBoredOnASteadyThetaEstAndGetsExcitedWhenItJumps) {
  DoaOptimizer opt;
  opt.configure(stoi_params(/*merge=*/true));
  const double jitter[5] = {0.3, -0.2, 0.1, -0.3, 0.2};
  opt.start(5.0);
  for (int k = 0; k < 5; ++k) opt.add_estimate(5.0 + jitter[k]);
  // A quality that does not depend on θ: the steps die out, θ_hist settles → bored.
  for (int k = 0; k < 60; ++k) {
    opt.add_estimate(5.0 + jitter[k % 5]);
    opt.update(0.8);
  }
  EXPECT_TRUE(opt.state().bored);
  EXPECT_EQ(opt.state().excitements, 0);
  EXPECT_LT(opt.state().sigma_est, 6.0);
  const double before = opt.theta();
  // θ_est jumps by 25°: σ_est of the detrended history exceeds 6° → excited, Algorithm 1 suspended.
  opt.add_estimate(30.0);
  opt.update(0.8);
  EXPECT_EQ(opt.state().excitements, 1);
  EXPECT_FALSE(opt.state().bored);
  EXPECT_FALSE(opt.state().alg1_active);
  EXPECT_GT(opt.state().sigma_est, 6.0);
  // θ_est stays at the new place: the merge pulls θ_corr there (it is the less variable one).
  for (int k = 0; k < 10; ++k) {
    opt.add_estimate(30.0 + jitter[k % 5]);
    opt.update(0.8);
  }
  EXPECT_LT(masa::angular_distance(opt.theta(), 30.0), 3.0) << "was at " << before;
  // … and once θ_corr is steady again, boredom restarts Algorithm 1.
  for (int k = 0; k < 60; ++k) {
    opt.add_estimate(30.0 + jitter[k % 5]);
    opt.update(0.8);
  }
  EXPECT_TRUE(opt.state().bored);
  EXPECT_TRUE(opt.state().alg1_active);
  EXPECT_EQ(opt.state().restarts, 1);
}

TEST(DoaOptimizer, WithoutEstimatesTheMergeLeavesThetaAlone) {
  DoaOptimizer a, b;
  a.configure(stoi_params(true));
  b.configure(stoi_params(false));
  const double ea = run(a, 10.0, 30, [](double th, int) { return concave(th, 0.0); });
  const double eb = run(b, 10.0, 30, [](double th, int) { return concave(th, 0.0); });
  EXPECT_DOUBLE_EQ(ea, eb);
}

TEST(DoaOptimizer, AnglesStayWrapped) {
  DoaOptimizer opt;
  opt.configure(stoi_params());
  const double end = run(opt, 175.0, 100, [](double th, int) { return concave(th, -170.0); });
  EXPECT_GT(end, -180.0);
  EXPECT_LE(end, 180.0);
  EXPECT_LT(masa::angular_distance(end, -170.0), 3.0);
}

TEST(DoaOptimizer, BadParametersAreRejectedByName) {
  DoaOptimizer opt;
  OptimizerParams p;
  p.eta = 0.0;
  try {
    opt.configure(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eta"), std::string::npos) << e.what();
  }
  p = OptimizerParams{};
  p.history_length = 1;
  EXPECT_THROW(opt.configure(p), std::invalid_argument);
  p = OptimizerParams{};
  p.beta_v = 1.0;
  EXPECT_THROW(opt.configure(p), std::invalid_argument);
  p = OptimizerParams{};
  p.warmup_windows = -1;
  try {
    opt.configure(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("warmup_windows"), std::string::npos) << e.what();
  }
}
