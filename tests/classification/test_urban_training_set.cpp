// The seeded training set: what it gives, in which order, at which levels, and that it is
// deterministic and keeps the held-out voice out of training.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "masa/classification/urban_classifier.hpp"
#include "masa/classification/urban_training_set.hpp"

using namespace masa::classification;

namespace {
const masa::speech::SpeechCorpus& corpus() {
  static masa::speech::SpeechCorpus c;
  return c;
}
struct Collected {
  std::vector<std::vector<float>> windows;
  std::vector<ExampleInfo> info;
};
Collected collect(const TrainingSetParams& p) {
  Collected c;
  generate_training_set(p, corpus(), [&](std::span<const float> w, const ExampleInfo& i) {
    c.windows.emplace_back(w.begin(), w.end());
    c.info.push_back(i);
  });
  return c;
}
TrainingSetParams small(SetRole role, uint64_t seed) {
  TrainingSetParams p;
  p.per_class = 3;
  p.role = role;
  p.seed = seed;
  p.speech_stream_s = 20.0;
  return p;
}
}  // namespace

TEST(UrbanTrainingSet, LabelledWindowsAtTheirLevelsAndDeterministic) {
  const auto a = collect(small(SetRole::train, 7));
  ASSERT_EQ(a.windows.size(), 21u);  // 3 per urban class, 2 x 3 "other" (other_factor)
  for (size_t i = 0; i < a.windows.size(); ++i) {
    EXPECT_EQ(a.info[i].label, std::min(5, static_cast<int>(i / 3)));
    ASSERT_EQ(a.windows[i].size(), 93u * 1024u);
    const double db = 20 * std::log10(rms(a.windows[i]));
    EXPECT_NEAR(db, a.info[i].level_db, 0.01) << a.info[i].kind;
    EXPECT_LE(a.info[i].level_db, -12.0 + 1e-9);
    EXPECT_GE(a.info[i].level_db, -60.0);
    float peak = 0;
    for (float v : a.windows[i]) peak = std::max(peak, std::abs(v));
    EXPECT_LE(peak, 0.99f + 1e-6f);
    if (a.info[i].label < 5) {
      EXPECT_EQ(a.info[i].kind.rfind(kUrbanClassNames[static_cast<size_t>(a.info[i].label)], 0), 0u) << a.info[i].kind;
    }
    if (!a.info[i].voice.empty()) {
      EXPECT_NE(a.info[i].voice.substr(0, 2), "ru");
    }
  }
  const auto b = collect(small(SetRole::train, 7));
  EXPECT_EQ(a.windows, b.windows);
  const auto c = collect(small(SetRole::train, 8));
  EXPECT_NE(a.windows[0], c.windows[0]);
}

TEST(UrbanTrainingSet, HeldOutUsesTheEvaluationVoiceAndOtherSignals) {
  const auto t = collect(small(SetRole::train, 7));
  const auto h = collect(small(SetRole::heldout, 7));
  std::set<std::string> voices;
  for (const auto& i : h.info)
    if (!i.voice.empty()) voices.insert(i.voice);
  EXPECT_EQ(voices, std::set<std::string>{"ru"});
  ASSERT_EQ(h.windows.size(), 18u);  // balanced
  for (size_t i = 0; i < h.windows.size(); ++i) EXPECT_NE(t.windows[i], h.windows[i]);
}
