// Demucs as a stream: chunked output equals one call over the whole signal, equals the offline
// pass (normalisation off), and the resampler streams equal the whole-signal resamplers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "demucs_test_files.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/demucs_stream.hpp"
#include "masa/enhancement/sinc_resampler.hpp"

using namespace masa;
using enhancement::DemucsConfig;
using ::testing::HasSubstr;

namespace {
DemucsConfig config(int H, int L, int R, bool normalize) { return test::demucs_config(H, L, R, normalize); }
using test::noise;
nn::SafeTensors random_file(const DemucsConfig& c, const std::string& arch, const std::string& name) {
  return test::random_demucs_file(c, arch, "stream_" + name, 7);
}

// The stream run over x in chunks whose sizes cycle through `chunks`.
std::vector<float> run_stream(enhancement::DemucsStream& s, const std::vector<float>& x, std::vector<int> chunks) {
  s.reset();
  std::vector<float> y(x.size());
  size_t at = 0;
  for (size_t k = 0; at < x.size(); ++k) {
    const size_t n = std::min(static_cast<size_t>(chunks[k % chunks.size()]), x.size() - at);
    s.process(std::span<const float>(x.data() + at, n), std::span<float>(y.data() + at, n));
    at += n;
  }
  return y;
}

float max_abs_diff(const float* a, const float* b, size_t n) {
  float m = 0.0f;
  for (size_t i = 0; i < n; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

float peak(const std::vector<float>& x) {
  float m = 0.0f;
  for (float v : x) m = std::max(m, std::abs(v));
  return m;
}
}  // namespace

TEST(SincStreams, UpsampleAndDownsampleEqualTheWholeSignalFunctions) {
  const auto x = noise(3000, 1);
  std::vector<float> whole_up(2 * x.size());
  enhancement::upsample2(x.data(), static_cast<int>(x.size()), 1, whole_up.data());
  enhancement::Upsample2Stream up;
  up.reserve(300);
  std::vector<float> streamed;
  std::vector<float> buf(600);
  const int sizes[] = {1, 7, 300, 64, 129};
  for (size_t at = 0, k = 0; at < x.size(); ++k) {
    const size_t n = std::min<size_t>(static_cast<size_t>(sizes[k % 5]), x.size() - at);
    const int got = up.process(x.data() + at, static_cast<int>(n), buf.data());
    streamed.insert(streamed.end(), buf.begin(), buf.begin() + got);
    at += n;
  }
  // Everything but the last kDelay input samples (whose windows reach past the end) is out.
  ASSERT_EQ(streamed.size(), 2 * (x.size() - enhancement::Upsample2Stream::kDelay));
  EXPECT_LT(max_abs_diff(streamed.data(), whole_up.data(), streamed.size()), 1e-6f);

  std::vector<float> whole_down((x.size() + 1) / 2);
  enhancement::downsample2(x.data(), static_cast<int>(x.size()), 1, whole_down.data());
  enhancement::Downsample2Stream down;
  down.reserve(300);
  streamed.clear();
  for (size_t at = 0, k = 0; at < x.size(); ++k) {
    const size_t n = std::min<size_t>(static_cast<size_t>(sizes[k % 5]), x.size() - at);
    const int got = down.process(x.data() + at, static_cast<int>(n), buf.data());
    streamed.insert(streamed.end(), buf.begin(), buf.begin() + got);
    at += n;
  }
  ASSERT_EQ(streamed.size(), (x.size() - enhancement::Downsample2Stream::kDelay - 1) / 2 + 1);
  EXPECT_LT(max_abs_diff(streamed.data(), whole_down.data(), streamed.size()), 1e-6f);
}

// The offline pass over the whole signal (normalisation off: it uses the whole block's σ) equals
// the stream delayed by its latency, for every resampling factor. The end differs (the offline
// pass pads with zeros; the stream waits for samples), so two receptive fields are left out.
class DemucsStreamParity : public ::testing::TestWithParam<int> {};

TEST_P(DemucsStreamParity, StreamEqualsTheOfflinePassOverTheWholeSignal) {
  const int R = GetParam();
  const auto c = config(8, R == 4 ? 3 : 4, R, false);
  const auto st = random_file(c, enhancement::kArchDemucs, "parity_" + std::to_string(R) + ".safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  const auto x = noise(12000, 3);
  enhancement::Demucs offline;
  offline.configure(w, static_cast<int>(x.size()));
  std::vector<float> whole(x.size());
  offline.process(x, whole);

  enhancement::DemucsStream s;
  s.configure(w, 1024);
  const int D = s.latency();
  EXPECT_EQ(D, enhancement::demucs_stream_latency(c));
  std::vector<float> padded = x;
  padded.resize(x.size() + static_cast<size_t>(D), 0.0f);
  const auto y = run_stream(s, padded, {1024, 333, 17, 1000});
  for (int i = 0; i < D; ++i) ASSERT_EQ(y[static_cast<size_t>(i)], 0.0f) << "before the stream's start, sample " << i;
  const size_t compare = x.size() - 2 * static_cast<size_t>(c.valid_length(1));
  const float tolerance = 1e-4f * std::max(1.0f, peak(whole));
  EXPECT_LT(max_abs_diff(y.data() + D, whole.data(), compare), tolerance);
  // Not trivially: one sample off is far outside the tolerance.
  EXPECT_GT(max_abs_diff(y.data() + D + 1, whole.data(), compare), 100 * tolerance);
}

INSTANTIATE_TEST_SUITE_P(Resample, DemucsStreamParity, ::testing::Values(1, 2, 4));

TEST(DemucsStream, ChunkingDoesNotChangeTheOutput) {
  const auto c = config(8, 4, 1, true);
  const auto st = random_file(c, enhancement::kArchDemucs, "chunks.safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  const auto x = noise(20000, 5);
  enhancement::DemucsStream s;
  s.configure(w, static_cast<int>(x.size()));
  const auto whole = run_stream(s, x, {static_cast<int>(x.size())});
  ASSERT_GT(peak(whole), 0.0f);
  for (const auto& chunks : std::vector<std::vector<int>>{{1}, {256}, {1024}, {37, 4096, 5}}) {
    const auto y = run_stream(s, x, chunks);
    EXPECT_LT(max_abs_diff(y.data(), whole.data(), x.size()), 1e-5f * peak(whole)) << "chunks of " << chunks[0];
  }
}

TEST(DemucsStream, ResetStartsTheStreamAgain) {
  const auto c = config(8, 4, 1, true);
  const auto st = random_file(c, enhancement::kArchDemucs, "reset.safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  const auto x = noise(6000, 9);
  enhancement::DemucsStream s;
  s.configure(w, 512);
  const auto a = run_stream(s, x, {512});
  const auto b = run_stream(s, x, {512});  // run_stream resets first
  EXPECT_EQ(a, b);
}

TEST(DemucsStream, RefusesNonCausalAndMultichannelModels) {
  auto c = config(8, 4, 1, true);
  c.causal = false;
  EXPECT_THAT([&] { (void)enhancement::demucs_stream_latency(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("causal")));
  c.causal = true;
  c.chin = 2;
  EXPECT_THAT([&] { (void)enhancement::demucs_stream_latency(c); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("mono")));
}

TEST(DemucsMixStream, ChunkingDoesNotChangeTheOutputAndEqualsTheOfflinePass) {
  for (const bool normalize : {false, true}) {
    const auto c = config(8, 4, 1, normalize);
    const auto st = random_file(c, enhancement::kArchDemucsMix, "mix.safetensors");
    const auto w = enhancement::DemucsMixWeights::load(st);
    const auto m = noise(10000, 11), q = noise(10000, 12, 0.1f);
    enhancement::DemucsMixStream s;
    s.configure(w, static_cast<int>(m.size()));
    const int D = s.latency();
    auto run = [&](int chunk) {
      s.reset();
      std::vector<float> y(m.size());
      for (size_t at = 0; at < m.size(); at += static_cast<size_t>(chunk)) {
        const size_t n = std::min(static_cast<size_t>(chunk), m.size() - at);
        s.process(std::span<const float>(m.data() + at, n), std::span<const float>(q.data() + at, n),
                  std::span<float>(y.data() + at, n));
      }
      return y;
    };
    const auto whole = run(static_cast<int>(m.size()));
    const auto chunked = run(173);
    EXPECT_LT(max_abs_diff(chunked.data(), whole.data(), m.size()), 1e-5f * peak(whole));
    if (!normalize) {
      enhancement::DemucsMix offline;
      offline.configure(w, static_cast<int>(m.size()));
      std::vector<float> speech(m.size());
      offline.process(m, q, speech, {});
      const size_t compare = m.size() - static_cast<size_t>(D) - 2 * static_cast<size_t>(c.valid_length(1));
      EXPECT_LT(max_abs_diff(whole.data() + D, speech.data(), compare), 1e-4f * std::max(1.0f, peak(speech)));
    }
  }
}

TEST(DemucsStream, DryOneIsTheInputDelayedByTheLatency) {
  const auto c = config(8, 4, 1, true);
  const auto st = random_file(c, enhancement::kArchDemucs, "dry.safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  const auto x = noise(5000, 13);
  enhancement::DemucsStream s;
  s.configure(w, 700);
  std::vector<float> y(x.size());
  for (size_t at = 0; at < x.size(); at += 700) {
    const size_t n = std::min<size_t>(700, x.size() - at);
    s.process(std::span<const float>(x.data() + at, n), std::span<float>(y.data() + at, n), 1.0f);
  }
  const auto D = static_cast<size_t>(s.latency());
  for (size_t i = 0; i < D; ++i) ASSERT_EQ(y[i], 0.0f);
  for (size_t i = D; i < x.size(); ++i) ASSERT_EQ(y[i], x[i - D]) << i;
}
