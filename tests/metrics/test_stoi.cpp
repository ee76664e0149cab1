#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "masa/audio_io/wav_file.hpp"
#include "masa/metrics/octave_resample.hpp"
#include "masa/metrics/stoi.hpp"
#include "signals.hpp"

namespace m = masa::metrics;
using masa::metrics::test::add_at_snr;
using masa::metrics::test::delayed;
using masa::metrics::test::speech_like;
using masa::metrics::test::white_noise;

namespace {

const std::string kData = std::string(MASA_SOURCE_DIR) + "/tests/metrics/data/";

std::vector<double> load(const std::string& name, int* rate = nullptr) {
  const auto a = masa::audio_io::read_audio(kData + name);
  if (rate) *rate = a.sample_rate;
  return {a.samples.begin(), a.samples.end()};
}

nlohmann::json expected() {
  std::ifstream f(kData + "expected.json");
  return nlohmann::json::parse(f);
}

double stoi(const std::vector<double>& x, const std::vector<double>& y, int fs) { return m::stoi_detail(x, y, fs, false).value; }
double estoi(const std::vector<double>& x, const std::vector<double>& y, int fs) { return m::stoi_detail(x, y, fs, true).value; }

}  // namespace

TEST(StoiBands, MatchTheSpecBinRanges) {
  // docs/design.md §6.2, STOI step 4 (inclusive ranges there; [first, last) here).
  const int lo[15] = {7, 9, 11, 14, 17, 22, 27, 34, 43, 55, 69, 87, 109, 138, 174};
  const int hi[15] = {8, 10, 13, 16, 21, 26, 33, 42, 54, 68, 86, 108, 137, 173, 218};
  const auto b = m::stoi_band_bins();
  ASSERT_EQ(b.size(), 15u);
  for (int k = 0; k < 15; ++k) {
    EXPECT_EQ(b[static_cast<size_t>(k)].first, lo[k]) << k;
    EXPECT_EQ(b[static_cast<size_t>(k)].last, hi[k] + 1) << k;
  }
}

TEST(OctaveResample, FilterLengthsAndUnitSum) {
  EXPECT_EQ(m::octave_resample_filter(5, 8).size(), 581u);
  EXPECT_EQ(m::octave_resample_filter(5, 4).size(), 365u);
  EXPECT_EQ(m::octave_resample_filter(10000, 16000).size(), 581u);  // reduced by the gcd
  const auto h = m::octave_resample_filter(5, 8);
  double sum = 0, sum_abs = 0;
  for (double v : h) sum += v, sum_abs += std::abs(v);
  EXPECT_NEAR(sum, 1.0, 1e-12);
  const auto e = expected()["filter_5_8"];
  EXPECT_NEAR(h[290], e["center"].get<double>(), 1e-14);
  EXPECT_NEAR(h[0], e["first"].get<double>(), 1e-16);
  EXPECT_NEAR(sum_abs, e["sum_abs"].get<double>(), 1e-12);
  for (int i = 0; i < 290; ++i) EXPECT_NEAR(h[static_cast<size_t>(i)], h[static_cast<size_t>(580 - i)], 1e-16);
}

TEST(OctaveResample, MatchesScipyResamplePolyWithTheOctaveWindow) {
  const nlohmann::json all = expected();  // the range must outlive the loop
  for (const auto& r : all["resample"]) {
    const auto x = load(r["input"].get<std::string>());
    const auto want = load(r["output"].get<std::string>());  // float32-rounded scipy output
    const auto got = m::octave_resample(x, r["p"].get<int>(), r["q"].get<int>());
    ASSERT_EQ(got.size(), r["length"].get<size_t>());
    ASSERT_EQ(got.size(), want.size());
    double worst = 0;
    for (size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::abs(got[i] - want[i]));
    EXPECT_LT(worst, 1e-7 * r["max_abs"].get<double>() + 1e-9) << r["input"];
  }
}

TEST(OctaveResample, OutputLengthIsCeilOfNpOverQ) {
  std::vector<double> x(1001, 1.0);
  EXPECT_EQ(m::octave_resample(x, 5, 8).size(), 626u);  // ceil(1001 * 5 / 8)
  EXPECT_EQ(m::octave_resample(x, 5, 4).size(), 1252u);
  // DC passes with unit gain away from the edges.
  const auto y = m::octave_resample(std::vector<double>(20000, 1.0), 5, 8);
  EXPECT_NEAR(y[6000], 1.0, 1e-3);
}

TEST(Stoi, MatchesReferenceVectors) {
  const nlohmann::json all = expected();  // the range must outlive the loop
  for (const auto& p : all["pairs"]) {
    int fs = 0;
    const auto x = load(p["ref"].get<std::string>(), &fs);
    const auto y = load(p["deg"].get<std::string>());
    ASSERT_EQ(fs, p["rate"].get<int>());
    EXPECT_NEAR(stoi(x, y, fs), p["stoi"].get<double>(), 1e-4) << p["name"];
    EXPECT_NEAR(estoi(x, y, fs), p["estoi"].get<double>(), 1e-4) << p["name"];
  }
}

TEST(Stoi, IdenticalSignalsScoreOne) {
  for (int fs : {8000, 10000, 16000}) {
    const auto s = speech_like(fs, 2.0, 1);
    EXPECT_NEAR(stoi(s, s, fs), 1.0, 1e-9) << fs;
    EXPECT_NEAR(estoi(s, s, fs), 1.0, 1e-9) << fs;
  }
}

TEST(Stoi, PureGainChangesNothing) {
  const auto s = speech_like(16000, 2.0, 2);
  std::vector<double> g(s);
  for (double& v : g) v *= 0.125;
  EXPECT_NEAR(stoi(s, g, 16000), 1.0, 1e-9);
  EXPECT_NEAR(estoi(s, g, 16000), 1.0, 1e-9);
  // The clean signal's scale does not matter either (silence decision is relative).
  std::vector<double> s2(s);
  for (double& v : s2) v *= 7.0;
  const auto y = add_at_snr(s, white_noise(s.size(), 3), 5.0);
  EXPECT_NEAR(stoi(s2, y, 16000), stoi(s, y, 16000), 1e-9);
}

TEST(Stoi, FallsMonotonicallyWithSnr) {
  const auto s = speech_like(16000, 3.0, 4);
  const auto n = white_noise(s.size(), 5);
  double prev_s = 1.1, prev_e = 1.1;
  for (double snr : {30.0, 15.0, 5.0, 0.0, -5.0, -10.0}) {
    const auto y = add_at_snr(s, n, snr);
    const double a = stoi(s, y, 16000), b = estoi(s, y, 16000);
    EXPECT_LT(a, prev_s) << snr;
    EXPECT_LT(b, prev_e) << snr;
    prev_s = a;
    prev_e = b;
  }
  EXPECT_LT(prev_s, 0.75);
}

TEST(Stoi, DelayOfManyFramesDestroysCorrelation) {
  const auto s = speech_like(16000, 3.0, 6);
  EXPECT_GT(stoi(s, delayed(s, 16), 16000), 0.95);    // 1 ms: well inside a frame
  EXPECT_LT(stoi(s, delayed(s, 3200), 16000), 0.6);   // 200 ms
}

TEST(Stoi, SilentStretchesAreRemoved) {
  // At 10 kHz (no resampling) silence of a whole number of hops in front of both signals
  // shifts the frame grid by whole frames; the silent frames are dropped, the rest is equal.
  const auto s = speech_like(10000, 2.0, 7);
  const auto y = add_at_snr(s, white_noise(s.size(), 8), 3.0);
  const size_t pad = 128 * 20;
  std::vector<double> sp(pad, 0.0), yp(pad, 0.0);
  sp.insert(sp.end(), s.begin(), s.end());
  yp.insert(yp.end(), y.begin(), y.end());
  EXPECT_NEAR(stoi(sp, yp, 10000), stoi(s, y, 10000), 1e-12);
  EXPECT_NEAR(estoi(sp, yp, 10000), estoi(s, y, 10000), 1e-12);
  // Whatever the degraded signal does where the clean one is silent does not count: noise in
  // samples covered only by dropped frames leaves the score unchanged.
  auto yn = yp;
  const auto junk = white_noise(pad - 128, 9);
  for (size_t i = 0; i < junk.size(); ++i) yn[i] = junk[i];
  EXPECT_NEAR(stoi(sp, yn, 10000), stoi(sp, yp, 10000), 1e-12);
  EXPECT_NEAR(estoi(sp, yn, 10000), estoi(sp, yp, 10000), 1e-12);
}

TEST(Stoi, TooShortReturnsPystoisPlaceholder) {
  const auto s = speech_like(16000, 0.3, 10);
  const auto r = m::stoi_detail(s, s, 16000, false);
  EXPECT_TRUE(r.too_short);
  EXPECT_DOUBLE_EQ(r.value, 1e-5);
  const std::vector<double> tiny(100, 0.1);
  EXPECT_DOUBLE_EQ(m::stoi_detail(tiny, tiny, 16000, true).value, 1e-5);
}

TEST(Stoi, RejectsBadInput) {
  const std::vector<double> a(20000, 0.1), b(19999, 0.1);
  try {
    m::stoi_detail(a, b, 16000, false);
    FAIL();
  } catch (const m::MetricError& e) {
    EXPECT_STREQ(e.what(), "STOI: the signals differ in length (20000 and 19999 samples)");
  }
  EXPECT_THROW(m::stoi_detail(a, a, 0, false), m::MetricError);
  auto c = a;
  c[5] = std::nan("");
  EXPECT_THROW(m::stoi_detail(a, c, 16000, false), m::MetricError);
}
