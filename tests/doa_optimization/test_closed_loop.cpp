// DoaCorrector in the synthetic closed loop (onlinesqa window, smoothing, noise; soundloc jitter).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "closed_loop.hpp"
#include "masa/core/angles.hpp"

using namespace masa::doaopt;
using namespace masa::doaopt::test;

TEST(ClosedLoop, ConvergesFromInitialErrorsOf1To25Degrees) {
  // θ_est only starts the optimizer (as with initial_doa); STOI landscape with noise.
  for (double err : {1.0, 5.0, 10.0, 15.0, 20.0, 25.0}) {
    int good = 0;
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      ClosedLoopConfig c;
      c.est_stream = false;
      c.est_error_deg = (seed % 2 ? 1 : -1) * err;
      c.seed = seed;
      c.duration_s = 180.0;
      good += run_closed_loop(c).good ? 1 : 0;
    }
    EXPECT_GE(good, 2) << "initial error " << err;  // measurement noise makes some runs wander
  }
}

TEST(ClosedLoop, WithoutQualityItKeepsPublishingTheLastTheta) {
  ClosedLoopConfig c;
  c.sqa_window_s = 1e9;  // onlinesqa never reports
  c.duration_s = 30.0;
  c.est_jitter_deg = 0.0;
  const auto r = run_closed_loop(c);
  EXPECT_EQ(r.quality.size(), 0u);
  ASSERT_GE(r.theta_corr.size(), 19u);  // the first DOA, then every t_h = 1.5 s
  for (double th : r.theta_corr) EXPECT_DOUBLE_EQ(th, r.theta_corr.front());
  EXPECT_EQ(r.counters.windows, 0u);
  EXPECT_GE(r.counters.republished, 18u);
}

TEST(DoaCorrector, NaNQualityAndThetaEstAreIgnoredAndCounted) {
  DoaCorrector corr;
  CorrectorParams p;
  corr.configure(p);
  corr.reset(0.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Quality before any DOA: ignored.
  EXPECT_FALSE(corr.on_quality(0.8, 0.1));
  EXPECT_EQ(corr.counters().quality_before_doa, 1u);
  // A θ_est message that is all NaN: nothing starts.
  float d[2] = {nan, 10.0f}, cf[2] = {9.0f, nan};
  EXPECT_FALSE(corr.on_estimates(d, cf, 0.2));
  EXPECT_EQ(corr.counters().estimates_non_finite, 2u);
  EXPECT_FALSE(corr.started());
  float d1[1] = {10.0f}, c1[1] = {9.0f};
  auto first = corr.on_estimates(d1, c1, 0.4);
  ASSERT_TRUE(first);
  EXPECT_FLOAT_EQ(*first, 10.0f);
  // NaN / Inf quality: no window, θ unchanged.
  EXPECT_FALSE(corr.on_quality(std::numeric_limits<double>::quiet_NaN(), 2.0));
  EXPECT_FALSE(corr.on_quality(std::numeric_limits<double>::infinity(), 2.1));
  EXPECT_EQ(corr.counters().quality_non_finite, 2u);
  EXPECT_EQ(corr.counters().windows, 0u);
  EXPECT_DOUBLE_EQ(corr.theta(), 10.0);
  // A good one closes a window.
  auto w = corr.on_quality(0.8, 2.2);
  ASSERT_TRUE(w);
  EXPECT_TRUE(std::isfinite(*w));
  EXPECT_EQ(corr.counters().windows, 1u);
  // A second one inside t_h/2 is not used.
  EXPECT_FALSE(corr.on_quality(0.8, 2.5));
  EXPECT_EQ(corr.counters().quality_early, 1u);
}

TEST(DoaCorrector, InitialDoaStartsAtOnce) {
  DoaCorrector corr;
  CorrectorParams p;
  p.initial_doa = -20.0;
  corr.configure(p);
  auto t = corr.reset(0.0);
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, -20.0);
  EXPECT_TRUE(corr.started());
  // Later θ_est are tracking estimates (15° gate around −20).
  float d[1] = {-30.0f}, c[1] = {9.0f};
  EXPECT_FALSE(corr.on_estimates(d, c, 0.5));
  EXPECT_EQ(corr.counters().estimates_accepted, 1u);
  p.initial_doa = 200.0;
  try {
    corr.configure(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("initial_doa"), std::string::npos) << e.what();
  }
}

TEST(DoaCorrector, WaitingDoaGoesOutUntilTheFirstAcceptedDoaAndTheWaitIsMeasured) {
  DoaCorrector corr;
  CorrectorParams p;
  p.waiting_doa = 15.0;
  corr.configure(p);
  auto t = corr.reset(1.0);
  ASSERT_TRUE(t);
  EXPECT_DOUBLE_EQ(*t, 15.0);
  EXPECT_FALSE(corr.started());
  // Every tick while waiting sends it again; an estimate behind the array changes nothing.
  float behind[1] = {120.0f}, c[1] = {9.0f};
  EXPECT_FALSE(corr.on_estimates(behind, c, 2.0));
  for (double now : {2.5, 4.0, 5.5}) {
    auto r = corr.tick(now);
    ASSERT_TRUE(r);
    EXPECT_DOUBLE_EQ(*r, 15.0);
  }
  EXPECT_EQ(corr.counters().waiting, 3u);
  EXPECT_DOUBLE_EQ(corr.waited_s(6.0), 5.0);
  float front[1] = {-8.0f};
  auto first = corr.on_estimates(front, c, 6.5);
  ASSERT_TRUE(first);
  EXPECT_FLOAT_EQ(*first, -8.0f);
  EXPECT_DOUBLE_EQ(corr.waited_s(100.0), 5.5);
  EXPECT_FALSE(corr.tick(7.0));  // published since the last tick
  EXPECT_EQ(corr.counters().waiting, 3u);
  p.waiting_doa = -190.0;
  try {
    corr.configure(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("waiting_doa"), std::string::npos) << e.what();
  }
}

TEST(ClosedLoop, GetsExcitedWhenThetaEstJumpsAboutAndCalmsDownAgain) {
  // soundloc is 10° off (truth 0°): the merge first holds θ_corr near θ_est, boredom sets in.
  // From 80 s to 95 s soundloc jumps between 10° either side of the steered direction (two
  // reflections, both inside the 15° gate): the detrended spread of θ_est exceeds 6° →
  // excited, Algorithm 1 suspended. Then it is steady again → bored, Algorithm 1 restarted.
  // (A single clean jump is seen by at most one window: 5 θ_est at 5 Hz span 1 s < t_h.)
  ClosedLoopConfig c;
  c.duration_s = 150.0;
  int n = 0;
  double held = 0.0;
  c.est_override = [&](double t, double steered) {
    const double jitter = 0.3 * std::sin(t * 7.0);
    if (t < 80.0) return 10.0 + jitter;
    if (t < 95.0) {
      held = steered;
      return steered + (n++ % 2 == 0 ? 10.0 : -10.0) + jitter;
    }
    return held + jitter;
  };
  const auto r = run_closed_loop(c);
  bool bored_before = false, suspended = false;
  double excited_at = -1.0;
  for (size_t k = 0; k < r.states.size(); ++k) {
    const double t = r.publish_t[k];
    if (t > 60.0 && t < 80.0 && r.states[k].bored) bored_before = true;
    if (excited_at < 0 && r.states[k].excitements > 0) excited_at = t;
    if (t > 80.0 && t < 95.0 && !r.states[k].alg1_active) suspended = true;
  }
  EXPECT_TRUE(bored_before);
  EXPECT_GE(excited_at, 80.0);
  EXPECT_LT(excited_at, 83.0);
  EXPECT_TRUE(suspended);
  EXPECT_GE(r.final_state.restarts, 1);
  EXPECT_TRUE(r.final_state.bored);
  EXPECT_TRUE(r.final_state.alg1_active);
}

TEST(ClosedLoop, StaysBoredOnASteadyThetaEst) {
  ClosedLoopConfig c;
  c.est_error_deg = 0.0;
  c.est_jitter_deg = 1.0;
  c.duration_s = 120.0;
  const auto r = run_closed_loop(c);
  EXPECT_EQ(r.excitements, 0);
  int bored = 0, late = 0;
  for (size_t k = 0; k < r.states.size(); ++k) {
    if (r.publish_t[k] < 60.0) continue;
    ++late;
    bored += r.states[k].bored ? 1 : 0;
  }
  EXPECT_EQ(bored, late);
  EXPECT_TRUE(r.good);
}
