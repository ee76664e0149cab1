// The assessment window's pieces shared by onlinesqa and onlinesqa_brute: the hop schedule and
// time order of SpeechWindower, the level checks, the smoothing.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "masa/quality_estimation/speech_windower.hpp"
#include "masa/quality_estimation/window_checks.hpp"

using namespace masa::quality;

TEST(SpeechWindower, CompletesAWindowEveryHopInTimeOrder) {
  SpeechWindower w;
  masa::vad::VoiceActivityParams vp;
  vp.sample_rate = 16000;
  w.configure(1000, 400, vp);
  std::vector<float> x(2600);
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(i);
  std::vector<size_t> ends;
  std::vector<float> win(1000);
  // Fed in uneven pieces: completions are sample-accurate whatever the message size.
  size_t at = 0;
  for (size_t piece : {333u, 1000u, 7u, 1260u}) {
    w.push({x.data() + at, piece}, [&](size_t i) {
      ends.push_back(at + i + 1);
      w.copy_window(win);
      EXPECT_EQ(win.front(), static_cast<float>(at + i + 1 - 1000));  // the oldest sample first
      EXPECT_EQ(win.back(), static_cast<float>(at + i));
    });
    at += piece;
  }
  EXPECT_EQ(ends, (std::vector<size_t>{1000, 1400, 1800, 2200, 2600}));
  EXPECT_EQ(w.frames_decided(), 2600u / static_cast<unsigned>(w.frame_samples()));
  w.reset();
  EXPECT_EQ(w.frames_decided(), 0u);
  EXPECT_EQ(w.speech_share(), 0.0f);
}

TEST(WindowChecks, NonFiniteSilentClippedOrAssessed) {
  const WindowCheckParams p;  // −60 dBFS, clip 0.99, at most 0.1 % clipped
  std::vector<float> w(16000, 0.1f);
  EXPECT_EQ(check_window_levels(w, p), WindowVerdict::Assess);
  w[5] = std::nanf("");
  EXPECT_EQ(check_window_levels(w, p), WindowVerdict::NonFinite);
  std::vector<float> quiet(16000, 1e-4f);  // −80 dBFS
  EXPECT_EQ(check_window_levels(quiet, p), WindowVerdict::Silent);
  EXPECT_EQ(check_window_levels(std::vector<float>(16000, 0.0f), p), WindowVerdict::Silent);
  std::vector<float> hot(16000, 0.1f);
  for (int i = 0; i < 17; ++i) hot[static_cast<size_t>(i * 100)] = 1.0f;  // 0.106 % clipped
  EXPECT_EQ(check_window_levels(hot, p), WindowVerdict::Clipped);
  hot[1600] = 0.1f;  // 16: exactly 0.1 %, allowed
  EXPECT_EQ(check_window_levels(hot, p), WindowVerdict::Assess);
}

TEST(QualitySmoother, TheFirstEstimateStartsThenEachMetricItsOwnAlpha) {
  QualitySmoother s;
  s.configure(0.65, 0.1);
  s.update(0.5, 10.0);
  EXPECT_DOUBLE_EQ(s.stoi(), 0.5);
  EXPECT_DOUBLE_EQ(s.sdr(), 10.0);
  s.update(1.0, 0.0);
  EXPECT_DOUBLE_EQ(s.stoi(), 0.65 * 1.0 + 0.35 * 0.5);
  EXPECT_DOUBLE_EQ(s.sdr(), 0.9 * 10.0);
  s.reset();
  s.update(0.2, 3.0);
  EXPECT_DOUBLE_EQ(s.stoi(), 0.2);
}
