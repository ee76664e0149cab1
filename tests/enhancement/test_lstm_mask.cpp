// LstmMask engine: streaming in any chunking equals one pass, gains of one (dry = 1) give the
// input delayed by latency() exactly, the Mix variant reads its second input, and bad weight
// files are refused with the key named.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "masa/enhancement/lstm_mask.hpp"
#include "masa/nn/safetensors.hpp"

using namespace masa;
using enhancement::LstmMask;
using enhancement::LstmMaskConfig;
using enhancement::LstmMaskWeights;

namespace {

std::filesystem::path scratch(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("masa_lstm_mask_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

LstmMaskConfig small(int inputs = 1, int gains = 1) {
  LstmMaskConfig c;
  c.n_fft = 128;
  c.hidden = 24;
  c.layers = 2;
  c.inputs = inputs;
  c.gains = gains;
  c.max_gain = 1.0;  // gains in [0, 1], around 0.5: the model changes the signal and only takes away
  c.initial_gain = 0.5;
  return c;
}

LstmMaskWeights weights_of(const LstmMaskConfig& c, const std::map<std::string, nn::Tensor>& state,
                           const std::string& name);

LstmMaskWeights weights(const LstmMaskConfig& c, uint64_t seed = 5) {
  // Built piecewise: GCC 12 gives a false -Wrestrict on "w" + std::to_string(...) + ".safetensors".
  std::string name = "w";
  name.append(std::to_string(c.inputs)).append(std::to_string(c.gains)).append(".safetensors");
  return weights_of(c, enhancement::lstm_mask_random_state(c, seed), name);
}

LstmMaskWeights weights_of(const LstmMaskConfig& c, const std::map<std::string, nn::Tensor>& state,
                           const std::string& name) {
  const auto p = scratch(name);
  nn::write_safetensors(p, state, c.to_metadata());
  return LstmMaskWeights::load(nn::SafeTensors::load(p));
}

std::vector<float> noise(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = g(rng) + 0.2f * std::sin(0.05f * static_cast<float>(i));
  return x;
}

std::vector<float> run_chunks(const LstmMaskWeights& w, const std::vector<float>& t, const std::vector<float>& q,
                              const std::vector<size_t>& chunks, float dry = 0.0f) {
  LstmMask m;
  m.configure(w, 1000);
  std::vector<float> out(t.size());
  size_t at = 0, k = 0;
  while (at < t.size()) {
    const size_t n = std::min(chunks[k++ % chunks.size()], t.size() - at);
    m.process(std::span<const float>(t.data() + at, n),
              q.empty() ? std::span<const float>() : std::span<const float>(q.data() + at, n),
              std::span<float>(out.data() + at, n), dry);
    at += n;
  }
  return out;
}

}  // namespace

TEST(LstmMask, StreamingInAnyChunkingEqualsOnePass) {
  for (const auto& [inputs, gains] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{2, 2}}) {
    const auto w = weights(small(inputs, gains));
    const auto t = noise(5000, 1), q = inputs == 2 ? noise(5000, 2) : std::vector<float>{};
    const auto whole = run_chunks(w, t, q, {1000});
    for (const auto& chunks : std::vector<std::vector<size_t>>{{1}, {7, 64, 333}, {64}, {999, 1}}) {
      const auto y = run_chunks(w, t, q, chunks);
      for (size_t i = 0; i < y.size(); ++i) ASSERT_FLOAT_EQ(y[i], whole[i]) << "inputs " << inputs << " at " << i;
    }
  }
}

TEST(LstmMask, DryOneIsTheInputDelayedByTheLatency) {
  const auto c = small();
  const auto w = weights(c);
  const auto t = noise(3000, 3);
  const auto y = run_chunks(w, t, {}, {100}, 1.0f);
  const auto lat = static_cast<size_t>(c.latency());
  EXPECT_EQ(lat, 127u);
  for (size_t i = 0; i < lat; ++i) EXPECT_EQ(y[i], 0.0f) << i;
  for (size_t i = lat; i < y.size(); ++i) ASSERT_NEAR(y[i], t[i - lat], 1e-5) << i;
}

TEST(LstmMask, GainsBelowOneTakeEnergyAwayAndResetRestartsTheStream) {
  const auto w = weights(small());
  const auto t = noise(4000, 4);
  const auto y = run_chunks(w, t, {}, {256});
  double ex = 0, ey = 0;
  for (size_t i = 500; i < t.size() - 200; ++i) {
    ex += static_cast<double>(t[i - 127]) * t[i - 127];
    ey += static_cast<double>(y[i]) * y[i];
  }
  EXPECT_LT(ey, 0.9 * ex);
  EXPECT_GT(ey, 0.01 * ex);
  // reset(): the same stream again gives the same output.
  LstmMask m;
  m.configure(w, 4000);
  std::vector<float> a(t.size()), b(t.size());
  m.process(t, {}, a);
  m.reset();
  m.process(t, {}, b);
  EXPECT_EQ(a, b);
}

TEST(LstmMask, TheMixVariantReadsTheInterferenceBeam) {
  const auto w = weights(small(2));
  const auto t = noise(3000, 5);
  const auto a = run_chunks(w, t, noise(3000, 6), {300});
  const auto b = run_chunks(w, t, noise(3000, 7), {300});
  double d = 0;
  for (size_t i = 0; i < a.size(); ++i) d += std::abs(a[i] - b[i]);
  EXPECT_GT(d, 1e-3);
}

TEST(LstmMask, TwoGainsOfOneGiveTargetPlusInterferenceDelayed) {
  // Output weights zero and every bias at the gain 1: y = T + I, i.e. mic 0 under the complement rule.
  auto c = small(2, 2);
  c.max_gain = 2.0;
  c.initial_gain = 1.0;
  auto state = enhancement::lstm_mask_random_state(c, 3);
  for (auto& v : state.at("output.weight").data) v = 0.0f;
  const auto w = weights_of(c, state, "unit_gains.safetensors");
  const auto t = noise(3000, 8), q = noise(3000, 9);
  const auto y = run_chunks(w, t, q, {250});
  const auto lat = static_cast<size_t>(c.latency());
  for (size_t i = lat; i < y.size(); ++i) ASSERT_NEAR(y[i], t[i - lat] + q[i - lat], 1e-5) << i;
  // dry 1 keeps the target beam alone: the interference's gain goes to zero.
  const auto d = run_chunks(w, t, q, {250}, 1.0f);
  for (size_t i = lat; i < d.size(); ++i) ASSERT_NEAR(d[i], t[i - lat], 1e-5) << i;
}

TEST(LstmMask, BadWeightFilesAreRefusedWithTheKeyNamed) {
  auto c = small();
  auto meta = c.to_metadata();
  const auto state = enhancement::lstm_mask_random_state(c, 1);
  auto refuse = [&](std::map<std::string, std::string> m, const std::map<std::string, nn::Tensor>& s,
                    const std::string& expect) {
    const auto p = scratch("bad.safetensors");
    nn::write_safetensors(p, s, m);
    try {
      LstmMaskWeights::load(nn::SafeTensors::load(p));
      ADD_FAILURE() << "no error, expected " << expect;
    } catch (const nn::WeightError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(expect));
    }
  };
  auto m1 = meta;
  m1.erase("n_fft");
  refuse(m1, state, "'n_fft' is missing");
  // One bad metadata value each, and what the error must say.
  const std::vector<std::array<std::string, 3>> bad_values = {
      {"n_fft", "100", "power of two"},
      {"hidden", "99999999999", "not an integer"},
      {"architecture", "lstmmaskmix", "does not match inputs"},
      {"max_gain", "0.5", "max_gain: must be in [1, 1000]"},
      {"gains", "2", "gains: 2 needs the interference input"},
      {"gains", "3", "gains: must be 1"},
  };
  for (const auto& [key, value, expect] : bad_values) {
    auto m = meta;
    m[key] = value;
    refuse(m, state, expect);
  }
  auto s2 = state;
  s2.erase("output.bias");
  refuse(meta, s2, "output.bias");
  // A two-gain header over one gain's tensors: the output's shape is named.
  auto mix = small(2);
  auto m8 = mix.to_metadata();
  m8["gains"] = "2";
  refuse(m8, enhancement::lstm_mask_random_state(mix, 1), "expected (130)");
}

TEST(LstmMask, FilesFromBeforeTheGainsKeyHaveOneGain) {
  const auto c = small(2);
  auto meta = c.to_metadata();
  meta.erase("gains");
  const auto p = scratch("old.safetensors");
  nn::write_safetensors(p, enhancement::lstm_mask_random_state(c, 1), meta);
  EXPECT_EQ(LstmMaskWeights::load(nn::SafeTensors::load(p)).config.gains, 1);
}
