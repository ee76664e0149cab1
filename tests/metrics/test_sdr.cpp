#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "masa/audio_io/wav_file.hpp"
#include "masa/metrics/bss_eval.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "signals.hpp"

namespace m = masa::metrics;
using masa::metrics::test::add_at_snr;
using masa::metrics::test::delayed;
using masa::metrics::test::speech_like;
using masa::metrics::test::white_noise;

namespace {

const std::string kData = std::string(MASA_SOURCE_DIR) + "/tests/metrics/data/";

std::vector<double> load(const std::string& name) {
  const auto a = masa::audio_io::read_audio(kData + name);
  return {a.samples.begin(), a.samples.end()};
}

nlohmann::json expected() {
  std::ifstream f(kData + "expected.json");
  return nlohmann::json::parse(f);
}

double sdr(const std::vector<double>& s, const std::vector<double>& y) { return m::bss_eval_sdr(s, y).sdr_db; }
double si_sdr(const std::vector<double>& s, const std::vector<double>& y) { return m::si_sdr(s, y); }

}  // namespace

TEST(Sdr, MatchesMirEvalReferenceVectors) {
  const nlohmann::json all = expected();  // the range must outlive the loop
  for (const auto& p : all["pairs"]) {
    if (!p.contains("sdr")) continue;
    const auto s = load(p["ref"].get<std::string>());
    const auto y = load(p["deg"].get<std::string>());
    const double want = p["sdr"].get<double>();
    // Above ~60 dB the value measures float rounding residue; there only agreement to 1 dB is meaningful.
    EXPECT_NEAR(sdr(s, y), want, want > 60 ? 1.0 : 0.01) << p["name"];
  }
}

TEST(SiSdr, MatchesReferenceVectors) {
  const nlohmann::json all = expected();  // the range must outlive the loop
  for (const auto& p : all["pairs"]) {
    const auto s = load(p["ref"].get<std::string>());
    const auto y = load(p["deg"].get<std::string>());
    EXPECT_NEAR(si_sdr(s, y), p["si_sdr"].get<double>(), 1e-6) << p["name"];
  }
}

TEST(Sdr, IdenticalAndPureGainAreNearlyPerfect) {
  const auto s = speech_like(16000, 2.0, 11);
  EXPECT_GT(sdr(s, s), 150.0);
  std::vector<double> g(s);
  for (double& v : g) v *= -0.3;
  EXPECT_GT(sdr(s, g), 120.0);  // a gain is a one-tap filter: forgiven
}

TEST(Sdr, DelayInsideTheFilterIsForgivenOutsideItIsNot) {
  const auto s = speech_like(16000, 3.0, 12);
  // 100 and 511 samples: lags the 512-tap filter covers; only the samples pushed past the
  // end are lost, so the SDR stays high.
  EXPECT_GT(sdr(s, delayed(s, 100)), 60.0);
  EXPECT_GT(sdr(s, delayed(s, 511)), 40.0);
  // 512 and beyond, or an advance: no tap reaches it.
  EXPECT_LT(sdr(s, delayed(s, 600)), 5.0);
  std::vector<double> adv(s.size(), 0.0);
  for (size_t i = 0; i + 50 < s.size(); ++i) adv[i] = s[i + 50];
  EXPECT_LT(sdr(s, adv), 5.0);
  // A shorter filter no longer reaches 100 samples.
  EXPECT_LT(m::bss_eval_sdr(s, delayed(s, 100), 64).sdr_db, 5.0);
}

TEST(Sdr, WhiteNoiseAtKnownSnr) {
  // With noise orthogonal to s, the filter's projection takes L/n of the white noise energy
  // into the target and out of the error: SDR = SNR + 10 log10(1 + (L/n) 10^(-SNR/10))
  // - 10 log10(1 - L/n), a fraction of a dB.
  const auto s = speech_like(16000, 3.0, 13);
  auto n = white_noise(s.size(), 14);
  double sn = 0, ss = 0;
  for (size_t i = 0; i < s.size(); ++i) sn += s[i] * n[i], ss += s[i] * s[i];
  for (size_t i = 0; i < s.size(); ++i) n[i] -= sn / ss * s[i];
  const double f = 512.0 / static_cast<double>(s.size());
  for (double snr : {-5.0, 0.0, 10.0, 20.0}) {
    const auto y = add_at_snr(s, n, snr);
    const double want = snr + 10 * std::log10(1 + f * std::pow(10.0, -snr / 10)) - 10 * std::log10(1 - f);
    EXPECT_NEAR(sdr(s, y), want, 0.05) << snr;
  }
}

TEST(Sdr, NumericallySingularReferenceStillGivesTheLeastSquaresOptimum) {
  // Harmonic syllables with exactly silent pauses and no noise floor: a Gram matrix so close to
  // singular that a plain LU answer is rounding noise (mir_eval scores such a pair ~3 dB below
  // the optimum). The least-squares optimum fits at least what the identity filter fits, so
  // SDR >= SNR (less the tiny cross term of noise and signal).
  for (uint32_t seed : {31u, 41u}) {
    const auto s = speech_like(16000, 1.5, seed, 0.0);
    const auto y = add_at_snr(s, white_noise(s.size(), seed + 1), 10.0);
    const auto r = m::bss_eval_sdr(s, y);
    EXPECT_STREQ(r.solver, "eigen-pinv");
    EXPECT_GT(r.sdr_db, 10.0 - 0.1) << seed << " " << r.solver;
    EXPECT_LT(r.sdr_db, 10.6) << seed << " " << r.solver;
  }
}

TEST(Sdr, RejectsBadInput) {
  const std::vector<double> z(1000, 0.0), a(1000, 0.5), b(999, 0.5);
  try {
    sdr(z, a);
    FAIL();
  } catch (const m::MetricError& e) {
    EXPECT_STREQ(e.what(), "SDR: the reference is all zero");
  }
  try {
    sdr(a, z);
    FAIL();
  } catch (const m::MetricError& e) {
    EXPECT_STREQ(e.what(), "SDR: the estimate is all zero");
  }
  try {
    sdr(a, b);
    FAIL();
  } catch (const m::MetricError& e) {
    EXPECT_STREQ(e.what(), "SDR: the signals differ in length (1000 and 999 samples)");
  }
}

TEST(SiSdr, IdenticalIsInfiniteAndGainAndOffsetAreForgiven) {
  const auto s = speech_like(16000, 1.0, 15);
  EXPECT_TRUE(std::isinf(si_sdr(s, s)));
  std::vector<double> g(s);
  for (double& v : g) v = 0.37 * v + 0.2;  // gain and DC offset
  EXPECT_GT(si_sdr(s, g), 120.0);
}

TEST(SiSdr, OrthogonalNoiseGivesTheSnrExactly) {
  const auto s0 = speech_like(16000, 2.0, 16);
  // Zero-mean reference and noise, noise orthogonal to it: alpha = 1 and SI-SDR = SNR.
  auto zero_mean = [](std::vector<double> v) {
    double mu = 0;
    for (double x : v) mu += x;
    mu /= static_cast<double>(v.size());
    for (double& x : v) x -= mu;
    return v;
  };
  const auto s = zero_mean(s0);
  auto n = zero_mean(white_noise(s.size(), 17));
  double sn = 0, ss = 0;
  for (size_t i = 0; i < s.size(); ++i) sn += s[i] * n[i], ss += s[i] * s[i];
  for (size_t i = 0; i < s.size(); ++i) n[i] -= sn / ss * s[i];
  for (double snr : {-10.0, 0.0, 7.5, 30.0}) EXPECT_NEAR(si_sdr(s, add_at_snr(s, n, snr)), snr, 1e-9) << snr;
}

TEST(SiSdr, ShortDelayCostsALot) {
  const auto s = speech_like(16000, 2.0, 18);
  EXPECT_LT(si_sdr(s, delayed(s, 3)), 10.0);
}

TEST(SiSdr, RejectsBadInput) {
  const std::vector<double> c(100, 0.25), a(100, 0.5), b(99, 0.5);
  try {
    si_sdr(c, a);
    FAIL();
  } catch (const m::MetricError& e) {
    EXPECT_STREQ(e.what(), "SI-SDR: the reference is constant (zero after mean removal)");
  }
  EXPECT_THROW(si_sdr(a, b), m::MetricError);
  // A constant (DC) estimate of a real reference was +inf; it is undefined.
  std::vector<double> speech(100);
  for (size_t i = 0; i < speech.size(); ++i) speech[i] = std::sin(0.3 * static_cast<double>(i));
  try {
    si_sdr(speech, a);
    FAIL() << "a constant estimate scored";
  } catch (const m::MetricError& e) {
    EXPECT_STREQ(e.what(), "SI-SDR: the estimate is constant (zero after mean removal); SI-SDR is undefined");
  }
}
