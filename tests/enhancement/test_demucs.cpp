#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "demucs_test_files.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/sinc_resampler.hpp"

using namespace masa;
using enhancement::DemucsConfig;
using ::testing::HasSubstr;

namespace {
DemucsConfig small(int H = 8, int L = 4, int R = 1) { return test::demucs_config(H, L, R); }
std::filesystem::path tmp(const std::string& name) { return test::enhancement_scratch(name); }
using test::noise;
nn::SafeTensors random_file(const DemucsConfig& c, const std::string& arch, const std::string& name) {
  return test::random_demucs_file(c, arch, name);
}
}  // namespace

TEST(DemucsConfig, ValidLengthAndStrideMatchTheSpec) {
  DemucsConfig dns48;  // H48 L5 R4 K8 S4
  EXPECT_EQ(dns48.valid_length(1), 597);
  EXPECT_EQ(dns48.valid_length(8192), 8277);
  EXPECT_EQ(dns48.total_stride(), 256);
  const auto c = small(16, 4, 1);
  EXPECT_EQ(c.valid_length(1), 596);
  EXPECT_EQ(c.total_stride(), 256);
  EXPECT_EQ(dns48.channels(), (std::vector<int>{48, 96, 192, 384, 768}));
  DemucsConfig capped = dns48;
  capped.max_hidden = 300;
  EXPECT_EQ(capped.channels(), (std::vector<int>{48, 96, 192, 300, 300}));
}

TEST(DemucsConfig, ValidateNamesTheField) {
  DemucsConfig c;
  c.resample = 3;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("resample"));
  }
}

TEST(DemucsConfig, ParameterCountOfDns48MatchesTheSpec) {
  const auto shapes = enhancement::demucs_expected_shapes(DemucsConfig{}, enhancement::kArchDemucs);
  int64_t n = 0;
  for (const auto& [name, s] : shapes) {
    int64_t k = 1;
    for (auto d : s) k *= d;
    n += k;
  }
  EXPECT_EQ(shapes.size(), 48u);
  EXPECT_EQ(n, 18867937);
  auto mix = DemucsConfig{};
  mix.hidden = 64;
  const auto ms = enhancement::demucs_expected_shapes(mix, enhancement::kArchDemucsMix);
  n = 0;
  for (const auto& [name, s] : ms) {
    int64_t k = 1;
    for (auto d : s) k *= d;
    n += k;
  }
  EXPECT_EQ(ms.size(), 88u);
  EXPECT_EQ(n, 100621570);
}

TEST(SincResampler, KernelIsTheWindowedSinc) {
  const auto& k = enhancement::sinc_kernel();
  for (int i = 0; i < enhancement::kSincTaps; ++i) {
    const double t = std::numbers::pi * (i - 55.5);
    const double w = 0.5 * (1 - std::cos(2 * std::numbers::pi * (2 * i + 1) / 224.0));
    EXPECT_NEAR(k[static_cast<size_t>(i)], std::sin(t) / t * w, 1e-7);
    EXPECT_FLOAT_EQ(k[static_cast<size_t>(i)], k[static_cast<size_t>(111 - i)]);
  }
}

TEST(SincResampler, UpsampleInterpolatesAndDownsampleInverts) {
  const int n = 2000;
  std::vector<float> x(n), up(2 * n), down(n);
  const double f = 0.02;  // cycles per input sample, well inside the passband
  for (int i = 0; i < n; ++i) x[static_cast<size_t>(i)] = static_cast<float>(std::sin(2 * std::numbers::pi * f * i));
  enhancement::upsample2(x.data(), n, 1, up.data());
  for (int i = 200; i < n - 200; ++i) {
    EXPECT_EQ(up[static_cast<size_t>(2 * i)], x[static_cast<size_t>(i)]);
    EXPECT_NEAR(up[static_cast<size_t>(2 * i + 1)], std::sin(2 * std::numbers::pi * f * (i + 0.5)), 2e-3);
  }
  enhancement::downsample2(up.data(), 2 * n, 1, down.data());
  for (int i = 200; i < n - 200; ++i) EXPECT_NEAR(down[static_cast<size_t>(i)], x[static_cast<size_t>(i)], 2e-3);
  // Two interleaved channels are resampled independently.
  std::vector<float> st(2 * n), stu(4 * n);
  for (int i = 0; i < n; ++i) {
    st[static_cast<size_t>(2 * i)] = x[static_cast<size_t>(i)];
    st[static_cast<size_t>(2 * i + 1)] = -2 * x[static_cast<size_t>(i)];
  }
  enhancement::upsample2(st.data(), n, 2, stu.data());
  for (int i = 0; i < 2 * n; ++i) {
    EXPECT_FLOAT_EQ(stu[static_cast<size_t>(2 * i)], up[static_cast<size_t>(i)]);
    EXPECT_FLOAT_EQ(stu[static_cast<size_t>(2 * i + 1)], -2 * up[static_cast<size_t>(i)]);
  }
}

// Regression: the shipped small model configured for the agents' 8192-sample blocks threw
// "product shape was not reserved" on a shorter final block.
TEST(Demucs, EveryBlockLengthUpToTheConfiguredMaximumRuns) {
  const auto c = small(16, 4, 1);
  const auto st = random_file(c, enhancement::kArchDemucs, "lengths.safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  enhancement::Demucs d;
  d.configure(w, 8192);
  for (int n : {1, 100, 777, 2600, 4095, 5000, 6001, 8191, 8192}) {
    const auto x = noise(n, static_cast<uint32_t>(n));
    std::vector<float> y(static_cast<size_t>(n));
    ASSERT_NO_THROW(d.process(x, y)) << n;
    for (float v : y) ASSERT_TRUE(std::isfinite(v)) << n;
  }
}

TEST(Demucs, BlocksAreIndependentAndScaleEquivariant) {
  auto c = small(8, 4, 2);
  c.floor = 0.0;  // with no floor, normalisation makes the model exactly scale-equivariant
  const auto st = random_file(c, enhancement::kArchDemucs, "eq.safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  enhancement::Demucs d;
  d.configure(w, 4096);
  const auto x = noise(3000, 1);
  std::vector<float> y1(3000), y2(3000), y3(3000), x10(3000);
  d.process(x, y1);
  const auto other = noise(4096, 9);
  std::vector<float> scratch(4096);
  d.process(other, scratch);  // nothing carried over from another block
  d.process(x, y2);
  EXPECT_EQ(y1, y2);
  for (int i = 0; i < 3000; ++i) x10[static_cast<size_t>(i)] = 10.0f * x[static_cast<size_t>(i)];
  d.process(x10, y3);
  double num = 0, den = 0;
  for (int i = 0; i < 3000; ++i) {
    num += std::pow(y3[static_cast<size_t>(i)] - 10.0 * y1[static_cast<size_t>(i)], 2);
    den += std::pow(10.0 * y1[static_cast<size_t>(i)], 2);
    ASSERT_TRUE(std::isfinite(y1[static_cast<size_t>(i)]));
  }
  EXPECT_GT(den, 0.0);
  EXPECT_LT(std::sqrt(num / den), 1e-5);
}

TEST(Demucs, LoadRejectsWrongArchitectureMissingTensorAndBadMetadata) {
  const auto c = small();
  auto state = enhancement::demucs_random_state(c, enhancement::kArchDemucs, 1);
  auto meta = c.to_metadata();
  meta["architecture"] = "demucs";
  auto err = [](const std::filesystem::path& p, bool mix) -> std::string {
    try {
      const auto st = nn::SafeTensors::load(p);
      if (mix) {
        enhancement::DemucsMixWeights::load(st);
      } else {
        enhancement::DemucsWeights::load(st);
      }
    } catch (const nn::WeightError& e) {
      return e.what();
    }
    return "";
  };
  nn::write_safetensors(tmp("ok.safetensors"), state, meta);
  EXPECT_EQ(err(tmp("ok.safetensors"), false), "");
  EXPECT_THAT(err(tmp("ok.safetensors"), true), HasSubstr("architecture is 'demucs', expected 'demucsmix'"));
  auto missing = state;
  missing.erase("decoder.1.2.bias");
  nn::write_safetensors(tmp("missing.safetensors"), missing, meta);
  EXPECT_THAT(err(tmp("missing.safetensors"), false), HasSubstr("tensor 'decoder.1.2.bias' is missing"));
  auto wrong = state;
  wrong["lstm.lstm.weight_hh_l1"].shape = {128, 64, 2};
  nn::write_safetensors(tmp("wrong.safetensors"), wrong, meta);
  EXPECT_THAT(err(tmp("wrong.safetensors"), false), HasSubstr("tensor 'lstm.lstm.weight_hh_l1' has shape (128, 64, 2)"));
  auto bad = meta;
  bad["depth"] = "four";
  nn::write_safetensors(tmp("badmeta.safetensors"), state, bad);
  EXPECT_THAT(err(tmp("badmeta.safetensors"), false), HasSubstr("metadata 'depth' = 'four' is not an integer"));
  bad = meta;
  bad.erase("hidden");
  nn::write_safetensors(tmp("nometa.safetensors"), state, bad);
  EXPECT_THAT(err(tmp("nometa.safetensors"), false), HasSubstr("metadata 'hidden' is missing"));
}

TEST(DemucsMix, SpeechDoesNotDependOnComputingNoise) {
  const auto c = small(8, 3, 1);
  const auto st = random_file(c, enhancement::kArchDemucsMix, "mix.safetensors");
  const auto w = enhancement::DemucsMixWeights::load(st);
  enhancement::DemucsMix m;
  m.configure(w, 2048);
  const auto t = noise(2048, 3), q = noise(2048, 4);
  std::vector<float> s1(2048), n1(2048), s2(2048);
  m.process(t, q, s1, n1);
  m.process(t, q, s2, {});
  EXPECT_EQ(s1, s2);
  // The interference path matters: another q changes the speech (shared bottleneck LSTM).
  const auto q2 = noise(2048, 5);
  m.process(t, q2, s2, {});
  EXPECT_NE(s1, s2);
}
