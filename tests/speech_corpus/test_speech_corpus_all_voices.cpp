// Decodes every installed voice (a few seconds each the first time; then cached) and reports
// what the corpus holds — docs/signals.md quotes these numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "masa/speech_corpus/speech_corpus.hpp"

using masa::speech::SpeechCorpus;

// One test per voice, so each stays well under a minute even on a busy machine.
class SpeechCorpusVoice : public ::testing::TestWithParam<std::string> {};

TEST_P(SpeechCorpusVoice, DecodesIntoHoursOfPrompts) {
  masa::speech::CorpusOptions o;
  o.cache_dir = MASA_TEST_CACHE_DIR;
  SpeechCorpus corpus(o);
  const std::string v = GetParam();
  const auto infos = corpus.prompts(v);
  double speech_s = 0.0;
  for (const auto& p : infos) {
    for (const auto& [a, b] : p.activity) speech_s += b - a;
  }
  const auto n_val = std::count_if(infos.begin(), infos.end(), [](const auto& p) { return p.validation; });
  std::printf("voice %s: %zu files, %zu prompts (%ld validation), %.3f h trimmed, %.3f h active speech\n", v.c_str(),
              corpus.prompt_files(v).size(), infos.size(), static_cast<long>(n_val), corpus.total_hours(v),
              speech_s / 3600.0);
  EXPECT_GT(infos.size(), 400u) << v;
  EXPECT_GT(corpus.total_hours(v), 0.2) << v;
  const auto s = corpus.make_stream(v, 10.0, 48000, 1);
  EXPECT_EQ(s.samples.size(), 480000u);
  EXPECT_FALSE(s.activity.empty());
}

INSTANTIATE_TEST_SUITE_P(Installed, SpeechCorpusVoice, ::testing::Values("en", "es", "fr", "it", "ru"));

TEST(SpeechCorpusAllVoices, TrainValidationSplitIsStable) {
  masa::speech::CorpusOptions o;
  o.cache_dir = MASA_TEST_CACHE_DIR;
  SpeechCorpus corpus(o);
  const auto infos = corpus.prompts("en");
  ASSERT_GT(infos.size(), 400u);
  const auto n_val = std::count_if(infos.begin(), infos.end(), [](const auto& p) { return p.validation; });
  EXPECT_GT(n_val, static_cast<long>(infos.size() * 5 / 100));
  EXPECT_LT(n_val, static_cast<long>(infos.size() * 16 / 100));
  // The split depends on the prompt's name only, so a second corpus object agrees.
  SpeechCorpus again(o);
  const auto infos2 = again.prompts("en");
  ASSERT_EQ(infos.size(), infos2.size());
  for (size_t i = 0; i < infos.size(); ++i) EXPECT_EQ(infos[i].validation, infos2[i].validation);
  const auto val = corpus.make_stream("en", 30.0, 16000, 11, masa::speech::PromptSubset::validation);
  const auto train = corpus.make_stream("en", 30.0, 16000, 11, masa::speech::PromptSubset::train);
  EXPECT_EQ(val.samples.size(), 480000u);
  EXPECT_NE(val.samples, train.samples);
}

// Every talker of klettres-data and ktuberling-data (short words, letters, syllables): a row
// per voice for docs/signals.md, and the totals the enhancers train on.
TEST(SpeechCorpusAllVoices, EveryWidebandTalkerDecodes) {
  masa::speech::CorpusOptions o;
  o.cache_dir = MASA_TEST_CACHE_DIR;
  SpeechCorpus corpus(o);
  double train_h = 0, held_h = 0;
  int train_voices = 0;
  for (const auto& v : corpus.voices()) {
    const auto infos = corpus.prompts(v);
    EXPECT_FALSE(infos.empty()) << v;
    const double h = corpus.total_hours(v);
    const bool held = masa::speech::is_held_out_voice(v);
    (held ? held_h : train_h) += h;
    if (!held) ++train_voices;
    std::printf("voice %-22s %-28s %4zu prompts %.3f h %s\n", v.c_str(), masa::speech::package_for_voice(v).c_str(),
                infos.size(), h,
                masa::speech::is_evaluation_voice(v)   ? "evaluation"
                : masa::speech::is_validation_voice(v) ? "validation"
                : held                                 ? "held out (Russian)"
                                                       : "training");
  }
  std::printf("training: %d voices, %.3f h; held out: %.3f h\n", train_voices, train_h, held_h);
  EXPECT_GE(train_voices, 30);
  EXPECT_GT(train_h, 2.0);
}
