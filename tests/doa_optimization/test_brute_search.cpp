// BruteSearch (libs/doa_optimization): requests, the best candidate, the shrinking range, stale and
// lost answers, and the merge with soundloc that the reference computed and discarded.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "masa/doa_optimization/brute_search.hpp"

using namespace masa::doaopt;

namespace {

BruteSearchParams params(double initial = 10.0) {
  BruteSearchParams p;
  p.initial_doa = initial;
  p.merge = false;
  return p;
}

// Candidates of a request, as onlinesqa_brute spreads them.
std::vector<float> candidates(const BruteRequestOut& r) {
  std::vector<float> t;
  for (int s = 0; s < r.steps; ++s)
    t.push_back(static_cast<float>(r.theta_deg + (r.steps == 1 ? 0.0 : (-1.0 + 2.0 * s / (r.steps - 1)) * r.range_deg)));
  return t;
}

// Quality peaking at `target` (degrees).
std::vector<float> quality_peaking_at(const std::vector<float>& thetas, double target) {
  std::vector<float> q;
  for (float t : thetas) q.push_back(static_cast<float>(1.0 - std::abs(t - target) / 100.0));
  return q;
}

}  // namespace

TEST(BruteSearch, MovesToTheBestCandidateAndAsksAroundIt) {
  BruteSearch s;
  s.configure(params());
  const auto r = s.next_request(0.0);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->theta_deg, 10.0);
  EXPECT_DOUBLE_EQ(r->range_deg, 15.0);
  EXPECT_EQ(r->steps, 5);
  EXPECT_FALSE(s.next_request(0.25)) << "one request at a time";
  const auto c = candidates(*r);
  const auto theta = s.on_answer(r->id, c, quality_peaking_at(c, 30.0));
  ASSERT_TRUE(theta);
  EXPECT_DOUBLE_EQ(*theta, 25.0);  // 10 + 15: the best of −5, 2.5, 10, 17.5, 25
  // The grid slides: the next search is centred on it and reaches the target.
  for (int k = 0; k < 5; ++k) {
    const auto n = s.next_request(0.5 + k);
    ASSERT_TRUE(n);
    const auto cn = candidates(*n);
    s.on_answer(n->id, cn, quality_peaking_at(cn, 30.0));
  }
  EXPECT_NEAR(s.current_deg(), 32.5, 1e-9);  // the grid point nearest 30 (7.5° spacing)
  EXPECT_EQ(s.counters().answers, 6u);
}

TEST(BruteSearch, TheRangeShrinksGeometricallyOverACycleAndStartsOver) {
  auto p = params();
  p.range_initial_deg = 8.0;
  p.range_final_deg = 1.0;
  p.max_iterations = 4;
  BruteSearch s;
  s.configure(p);
  std::vector<double> ranges;
  for (int k = 0; k < 6; ++k) {
    const auto r = s.next_request(k);
    ASSERT_TRUE(r);
    ranges.push_back(r->range_deg);
    const auto c = candidates(*r);
    s.on_answer(r->id, c, quality_peaking_at(c, 10.0));
  }
  const std::vector<double> want = {8.0, 4.0, 2.0, 1.0, 8.0, 4.0};
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(ranges[i], want[i], 1e-9) << i;
}

TEST(BruteSearch, AnEvenStepCountGetsTheCentre) {
  auto p = params();
  p.steps = 4;
  BruteSearch s;
  s.configure(p);
  EXPECT_EQ(s.next_request(0)->steps, 5);
}

TEST(BruteSearch, StaleEmptyAndLostAnswersDoNotMoveTheSearch) {
  BruteSearch s;
  auto p = params();
  p.answer_timeout_s = 2.0;
  s.configure(p);
  const auto r = s.next_request(0.0);
  const auto c = candidates(*r);
  EXPECT_FALSE(s.on_answer(r->id + 7, c, quality_peaking_at(c, 30.0)));  // not the awaited one
  EXPECT_EQ(s.counters().stale_answers, 1u);
  EXPECT_FALSE(s.on_answer(r->id, {}, {}));  // the window was not assessed
  EXPECT_EQ(s.counters().empty_answers, 1u);
  EXPECT_DOUBLE_EQ(s.current_deg(), 10.0);
  // Asked again; the answer never comes: asked once more after the timeout.
  const auto again = s.next_request(0.25);
  ASSERT_TRUE(again);
  EXPECT_FALSE(s.next_request(1.0));
  const auto late = s.next_request(2.5);
  ASSERT_TRUE(late);
  EXPECT_NE(late->id, again->id);
  EXPECT_EQ(s.counters().timeouts, 1u);
  // NaN qualities are skipped, not chosen.
  auto lc = candidates(*late);
  std::vector<float> q = quality_peaking_at(lc, 30.0);
  q.back() = std::nanf("");
  EXPECT_DOUBLE_EQ(*s.on_answer(late->id, lc, q), 17.5);
  EXPECT_EQ(s.counters().non_finite, 1u);
}

TEST(BruteSearch, StartsAtSoundlocsFirstAcceptedEstimate) {
  auto p = params();
  p.initial_doa.reset();
  BruteSearch s;
  s.configure(p);
  EXPECT_FALSE(s.next_request(0.0)) << "nothing to search around yet";
  const std::vector<float> doas = {100.0f}, confs = {9.0f};
  EXPECT_FALSE(s.on_estimates(doas, confs)) << "behind the array: not a start";
  const std::vector<float> front = {20.0f}, conf = {9.0f};
  const auto start = s.on_estimates(front, conf);
  ASSERT_TRUE(start);
  EXPECT_DOUBLE_EQ(*start, 20.0);
  EXPECT_DOUBLE_EQ(s.next_request(0.25)->theta_deg, 20.0);
}

TEST(BruteSearch, TheMergePullsAWanderingSearchTowardsASteadySoundloc) {
  auto p = params(0.0);
  p.merge = true;
  BruteSearch merged, alone;
  merged.configure(p);
  p.merge = false;
  alone.configure(p);
  const std::vector<float> est = {2.0f}, conf = {9.0f};
  // The quality's peak jumps around (a noisy estimator); soundloc says 2° every time.
  const double peaks[] = {14.0, -12.0, 15.0, -14.0, 13.0, -11.0};
  for (double peak : peaks) {
    for (BruteSearch* s : {&merged, &alone}) {
      s->on_estimates(est, conf);
      const auto r = s->next_request(0);
      const auto c = candidates(*r);
      s->on_answer(r->id, c, quality_peaking_at(c, peak));
    }
  }
  EXPECT_LT(std::abs(merged.current_deg() - 2.0), std::abs(alone.current_deg() - 2.0));
  EXPECT_LT(std::abs(merged.current_deg() - 2.0), 5.0);
}

TEST(BruteSearch, BadParametersAreRefusedByName) {
  struct Case {
    void (*edit)(BruteSearchParams&);
    const char* message;
  };
  const Case cases[] = {
      {[](BruteSearchParams& p) { p.range_initial_deg = 0; }, "range_initial: must be in (0, 90] degrees"},
      {[](BruteSearchParams& p) { p.range_final_deg = 20; }, "range_final: must be in (0, range_initial] degrees"},
      {[](BruteSearchParams& p) { p.steps = 0; }, "steps: must be 1 to 31"},
      {[](BruteSearchParams& p) { p.max_iterations = -1; }, "max_iterations: must not be negative"},
      {[](BruteSearchParams& p) { p.history_length = 1; }, "history_length: must be 2 to 100"},
  };
  for (const auto& c : cases) {
    auto p = params();
    c.edit(p);
    BruteSearch s;
    try {
      s.configure(p);
      ADD_FAILURE() << c.message;
    } catch (const std::invalid_argument& e) {
      EXPECT_STREQ(e.what(), c.message);
    }
  }
}
