// QE-S engine: loading errors, the shared mel filterbank, input checks, determinism. Parity with
// libtorch lives in training/qe_torch (it needs libtorch).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>

#include "masa/quality_estimation/qe_small.hpp"

using namespace masa;
using quality::QeSmall;
using quality::QeSmallWeights;

namespace {
nn::SafeTensors random_file(uint64_t seed = 1) {
  nn::SafeTensors st;
  st.mutable_tensors() = quality::qe_small_random_state(seed);
  st.mutable_metadata() = quality::qe_small_metadata();
  return st;
}

std::vector<float> signal(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<size_t>(i)] = 0.3f * std::sin(0.02f * i) * std::sin(0.0005f * i) + g(rng);
  return x;
}

std::string load_error(const nn::SafeTensors& st) {
  try {
    (void)QeSmallWeights::load(st);
  } catch (const nn::WeightError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// ---------------------------------------------------------------- loading
TEST(QeSmallLoad, AcceptsTheExpectedTensors) {
  const auto w = QeSmallWeights::load(random_file());
  EXPECT_EQ(w.feature_mean.size(), 64u);
  EXPECT_EQ(w.conv2.stride, 2);
  EXPECT_EQ(w.gru_reverse.hidden, 64);
}

TEST(QeSmallLoad, MissingTensorIsNamed) {
  auto st = random_file();
  st.mutable_tensors().erase("gru.bias_hh_l0_reverse");
  EXPECT_NE(load_error(st).find("'gru.bias_hh_l0_reverse' is missing"), std::string::npos) << load_error(st);
  auto st2 = random_file();
  st2.mutable_tensors().erase("feature_std");
  EXPECT_NE(load_error(st2).find("'feature_std' is missing"), std::string::npos) << load_error(st2);
}

TEST(QeSmallLoad, WrongShapeIsNamed) {
  auto st = random_file();
  auto& t = st.mutable_tensors().at("att_sisdr.proj.weight");
  t.shape = {32, 128};
  t.data.resize(32 * 128);
  const auto msg = load_error(st);
  EXPECT_NE(msg.find("'att_sisdr.proj.weight' has shape (32, 128), expected (64, 128)"), std::string::npos) << msg;
}

TEST(QeSmallLoad, WrongOrMissingArchitectureIsNamed) {
  auto st = random_file();
  st.mutable_metadata()["architecture"] = "demucs";
  EXPECT_NE(load_error(st).find("metadata 'architecture' is 'demucs', expected 'qe-s'"), std::string::npos)
      << load_error(st);
  st.mutable_metadata().erase("architecture");
  EXPECT_NE(load_error(st).find("metadata 'architecture' is missing"), std::string::npos) << load_error(st);
  auto st2 = random_file();
  st2.mutable_metadata()["sample_rate"] = "48000";
  EXPECT_NE(load_error(st2).find("'sample_rate' is '48000', expected '16000'"), std::string::npos) << load_error(st2);
}

TEST(QeSmallLoad, NonPositiveFeatureStdIsRejected) {
  auto st = random_file();
  st.mutable_tensors().at("feature_std").data[7] = 0.0f;
  EXPECT_NE(load_error(st).find("'feature_std' has value 0.000000 at band 7"), std::string::npos) << load_error(st);
}

TEST(QeSmallLoad, FromFileNamesTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("masa_qe_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto st = random_file();
  st.mutable_tensors().erase("head_stoi.2.bias");
  nn::write_safetensors(dir / "bad.safetensors", st.tensors(), st.metadata());
  try {
    (void)QeSmallWeights::load(dir / "bad.safetensors");
    FAIL() << "expected a WeightError";
  } catch (const nn::WeightError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.safetensors"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'head_stoi.2.bias' is missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)QeSmallWeights::load(dir / "absent.safetensors"), nn::WeightError);
  std::filesystem::remove_all(dir);
}

TEST(QeSmallLoad, RandomStateIsDeterministicAndTorchLike) {
  const auto a = quality::qe_small_random_state(3), b = quality::qe_small_random_state(3),
             c = quality::qe_small_random_state(4);
  EXPECT_EQ(a.at("conv2.weight").data, b.at("conv2.weight").data);
  EXPECT_NE(a.at("conv2.weight").data, c.at("conv2.weight").data);
  float m = 0.0f;
  for (float v : a.at("conv1.weight").data) m = std::max(m, std::abs(v));
  EXPECT_LE(m, 1.0f / std::sqrt(64.0f * 5.0f));  // U(±1/√fan_in)
  EXPECT_GT(m, 0.9f / std::sqrt(64.0f * 5.0f));
}

// ---------------------------------------------------------------- mel filterbank
TEST(QeMelFilterbank, ShapeRangeAndCoverage) {
  const auto fb = quality::qe_mel_filterbank();
  ASSERT_EQ(fb.size(), 64u * 257u);
  for (float v : fb) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  int previous_peak = -1;
  for (int b = 0; b < 64; ++b) {
    const float* row = fb.data() + b * 257;
    const int peak = static_cast<int>(std::max_element(row, row + 257) - row);
    EXPECT_GT(row[peak], 0.0f) << "band " << b << " covers no FFT bin";
    EXPECT_GE(peak, previous_peak) << "band centres must not decrease";
    previous_peak = peak;
  }
  // DC and Nyquist sit on the outer corners (0 and 8000 Hz) of the first and last triangles.
  for (int b = 0; b < 64; ++b) {
    EXPECT_EQ(fb[static_cast<size_t>(b) * 257], 0.0f);
    EXPECT_NEAR(fb[static_cast<size_t>(b) * 257 + 256], 0.0f, 1e-6f);  // mel_to_hz(hz_to_mel(8000)) rounds
  }
}

TEST(QeMelFilterbank, HtkTrianglesSumToOneBetweenTheOuterPeaks) {
  // Adjacent triangles share corners, so between the first and the last band centre the weights
  // of every bin sum to 1 (norm=None). The HTK centres: mel = 2595·log10(1 + f/700).
  const auto fb = quality::qe_mel_filterbank();
  const double mel_max = 2595.0 * std::log10(1.0 + 8000.0 / 700.0);
  auto centre = [&](int b) { return 700.0 * (std::pow(10.0, mel_max * (b + 1) / 65.0 / 2595.0) - 1.0); };
  const double lo = centre(0), hi = centre(63);
  EXPECT_NEAR(lo, 27.67, 0.01);
  int checked = 0;
  for (int k = 0; k < 257; ++k) {
    const double hz = 8000.0 * k / 256.0;
    if (hz < lo || hz > hi) continue;
    double sum = 0.0;
    for (int b = 0; b < 64; ++b) sum += fb[static_cast<size_t>(b) * 257 + k];
    EXPECT_NEAR(sum, 1.0, 1e-5) << "bin " << k;
    ++checked;
  }
  EXPECT_GT(checked, 200);
  // One value by hand: band 0 at bin 1 (31.25 Hz) is on the falling edge from 27.56 to 55.2 Hz.
  const double c1 = centre(1);
  EXPECT_NEAR(fb[1], (c1 - 31.25) / (c1 - lo), 1e-6);
}

// ---------------------------------------------------------------- processing
class QeSmallProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    w = QeSmallWeights::load(random_file(2));
    qe.configure(w, 48128);
  }
  QeSmallWeights w;
  QeSmall qe;
};

TEST_F(QeSmallProcess, OutputsAreInRangeAndFeaturesSized) {
  const auto x = signal(48128, 1);
  const auto q = qe.process(x);
  EXPECT_GT(q.stoi, 0.0);
  EXPECT_LT(q.stoi, 1.0);
  EXPECT_TRUE(std::isfinite(q.si_sdr_db));
  EXPECT_EQ(qe.features().size(), 301u * 64u);  // 3 s → 301 frames
  EXPECT_EQ(quality::qe_mel_frames(48128), 301);
  EXPECT_EQ(quality::qe_mel_frames(400), 3);
}

TEST_F(QeSmallProcess, DeterministicAndIndependentOfEarlierCalls) {
  const auto longer = signal(48128, 1), shorter = signal(20000, 2);
  const auto first = qe.process(shorter);
  (void)qe.process(longer);  // leaves data beyond the shorter input's frames
  const auto again = qe.process(shorter);
  EXPECT_EQ(first.stoi, again.stoi);
  EXPECT_EQ(first.si_sdr_db, again.si_sdr_db);
  QeSmall fresh;
  fresh.configure(w, 20000);
  const auto other = fresh.process(shorter);
  EXPECT_EQ(first.stoi, other.stoi);
  EXPECT_EQ(first.si_sdr_db, other.si_sdr_db);
}

TEST_F(QeSmallProcess, InputLevelIsNormalisedAway) {
  auto x = signal(16000, 3);
  const auto a = qe.process(x);
  for (float& v : x) v *= 0.01f;
  const auto b = qe.process(x);
  EXPECT_NEAR(a.stoi, b.stoi, 1e-5);
  EXPECT_NEAR(a.si_sdr_db, b.si_sdr_db, 1e-4);
}

TEST_F(QeSmallProcess, SilenceGivesFiniteScores) {
  const std::vector<float> zeros(8000, 0.0f);
  const auto q = qe.process(zeros);
  EXPECT_TRUE(std::isfinite(q.stoi));
  EXPECT_TRUE(std::isfinite(q.si_sdr_db));
}

TEST_F(QeSmallProcess, LengthOutOfRangeThrowsNamingIt) {
  const std::vector<float> short_x(399, 0.1f), long_x(48129, 0.1f);
  try {
    (void)qe.process(short_x);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("input has 399 samples, expected 400 to 48128"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)qe.process(long_x), std::invalid_argument);
  EXPECT_NO_THROW((void)qe.process(std::vector<float>(400, 0.1f)));
  QeSmall unconfigured;
  EXPECT_THROW((void)unconfigured.process(short_x), std::logic_error);
  QeSmall tiny;
  EXPECT_THROW(tiny.configure(w, 399), std::invalid_argument);
}

TEST_F(QeSmallProcess, NonFiniteInputGivesNaN) {
  auto x = signal(16000, 4);
  x[1234] = std::numeric_limits<float>::quiet_NaN();
  auto q = qe.process(x);
  EXPECT_TRUE(std::isnan(q.stoi));
  EXPECT_TRUE(std::isnan(q.si_sdr_db));
  x[1234] = std::numeric_limits<float>::infinity();
  q = qe.process(x);
  EXPECT_TRUE(std::isnan(q.stoi));
  EXPECT_TRUE(std::isnan(q.si_sdr_db));
  x[1234] = 0.0f;  // and the object is fine afterwards
  EXPECT_TRUE(std::isfinite(qe.process(x).stoi));
}
