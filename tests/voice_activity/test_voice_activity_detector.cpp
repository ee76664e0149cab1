// WebRTC voice detection through the APM interface: silence, a recorded prompt, noise that grows
// to full voice, and every refused parameter with its message.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/voice_activity/voice_activity_detector.hpp"

using namespace masa::vad;

namespace {

double voiced_share(VoiceActivityDetector& vad, const std::vector<float>& x) {
  const size_t n = static_cast<size_t>(vad.frame_samples());
  size_t frames = 0, voiced = 0;
  for (size_t i = 0; i + n <= x.size(); i += n, ++frames) voiced += vad.process({x.data() + i, n}) ? 1 : 0;
  return frames ? static_cast<double>(voiced) / static_cast<double>(frames) : 0.0;
}

VoiceActivityDetector make(VoiceActivityParams p = {}) {
  VoiceActivityDetector v;
  v.configure(p);
  return v;
}

const std::filesystem::path kHelloWorld = "/usr/share/asterisk/sounds/en_US_f_Allison/hello-world.g722";

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(VoiceActivity, DigitalSilenceHasNoVoice) {
  auto vad = make();
  EXPECT_EQ(vad.frame_samples(), 160);
  EXPECT_EQ(voiced_share(vad, std::vector<float>(5 * 16000, 0.0f)), 0.0);
}

TEST(VoiceActivity, RecordedPromptIsMostlyVoice) {
  ASSERT_TRUE(std::filesystem::exists(kHelloWorld)) << "install asterisk-core-sounds-en-g722";
  const auto x = masa::speech::SpeechCorpus::decode_file(kHelloWorld);
  ASSERT_GT(x.size(), 16000u);
  auto vad = make();
  const double share = voiced_share(vad, x);
  EXPECT_GT(share, 0.80);
  EXPECT_LE(share, 1.0);
  // Silence around the prompt is not voice: 1 s + prompt + 1 s gives a share well below the prompt's.
  std::vector<float> padded(16000, 0.0f);
  padded.insert(padded.end(), x.begin(), x.end());
  padded.insert(padded.end(), 16000, 0.0f);
  vad.reset();
  const double padded_share = voiced_share(vad, padded);
  const double expected = share * static_cast<double>(x.size()) / static_cast<double>(padded.size());
  EXPECT_NEAR(padded_share, expected, 0.08);
}

TEST(VoiceActivity, LoudNoiseIsCalledVoiceQuietNoiseMostlyNot) {
  // The documented limitation (docs/quality_estimation.md §5): no noise detector.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> loud(5 * 16000), quiet(5 * 16000);
  for (auto& s : loud) s = 10000.0f / 32767.0f * u(rng);
  for (auto& s : quiet) s = 100.0f / 32767.0f * u(rng);
  auto a = make();
  EXPECT_GT(voiced_share(a, loud), 0.95);
  auto b = make();
  EXPECT_LT(voiced_share(b, quiet), 0.10);
}

TEST(VoiceActivity, NonFiniteSamplesCountAsSilence) {
  auto vad = make();
  std::vector<float> x(2 * 16000, std::nanf(""));
  EXPECT_EQ(voiced_share(vad, x), 0.0);
}

TEST(VoiceActivity, OtherRatesWork) {
  for (int r : {8000, 32000, 48000}) {
    auto vad = make({r, 10, Likelihood::low});
    EXPECT_EQ(vad.frame_samples(), r / 100);
    EXPECT_EQ(voiced_share(vad, std::vector<float>(static_cast<size_t>(r), 0.0f)), 0.0);
  }
}

TEST(VoiceActivity, BadRateIsRefusedWithTheAcceptedRates) {
  VoiceActivityDetector vad;
  EXPECT_EQ(message_of([&] { vad.configure({44100, 10, Likelihood::low}); }),
            "voice activity sample_rate 44100 Hz: WebRTC's voice detection takes 8000, 16000, 32000 or 48000 Hz");
  EXPECT_FALSE(vad.configured());
}

TEST(VoiceActivity, BadFrameLengthIsRefused) {
  VoiceActivityDetector vad;
  EXPECT_EQ(message_of([&] { vad.configure({16000, 20, Likelihood::low}); }),
            "voice activity frame_ms 20: WebRTC's audio processing module takes 10 ms frames only");
  vad.configure({});
  std::vector<float> x(320, 0.0f);
  EXPECT_EQ(message_of([&] { vad.process(x); }),
            "voice activity: a frame of 320 samples, expected 160 (10 ms at 16000 Hz)");
  VoiceActivityDetector fresh;
  EXPECT_EQ(message_of([&] { fresh.process({x.data(), 160}); }), "voice activity: process() before configure()");
}

TEST(VoiceActivity, LikelihoodNames) {
  for (auto l : {Likelihood::very_low, Likelihood::low, Likelihood::moderate, Likelihood::high}) {
    EXPECT_EQ(likelihood_from_string(to_string(l)), l);
  }
  EXPECT_EQ(message_of([] { likelihood_from_string("maybe"); }),
            "voice activity likelihood 'maybe': expected very_low, low, moderate or high");
}

TEST(VoiceActivity, HigherLikelihoodCallsMoreNoiseVoice) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> x(5 * 16000);
  for (auto& s : x) s = 3000.0f / 32767.0f * u(rng);
  auto low = make({16000, 10, Likelihood::low});
  auto high = make({16000, 10, Likelihood::high});
  EXPECT_LT(voiced_share(low, x), voiced_share(high, x));
}
