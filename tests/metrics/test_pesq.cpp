#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <numeric>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "masa/audio_io/wav_file.hpp"
#include "masa/metrics/pesq.hpp"
#include "masa/metrics/pesq_stages.hpp"
#include "signals.hpp"

namespace m = masa::metrics;
namespace ps = masa::metrics::pesq_stages;
using m::PesqMode;

namespace {

const std::string kData = std::string(MASA_SOURCE_DIR) + "/tests/metrics/data/pesq/";

std::vector<float> load(const std::string& name, int* rate = nullptr) {
  const auto a = masa::audio_io::read_audio(kData + name);
  if (rate) *rate = a.sample_rate;
  return a.samples;
}

std::vector<float> to_float(const std::vector<double>& x) { return {x.begin(), x.end()}; }

// Speech-like syllables with short pauses (30-90 ms): one utterance for the alignment, which
// bridges pauses up to 200 ms.
std::vector<float> continuous_speech(int fs, double seconds, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<float> x(static_cast<size_t>(fs * seconds), 0.0f);
  size_t pos = static_cast<size_t>(0.3 * fs);
  while (pos + static_cast<size_t>(0.5 * fs) < x.size()) {
    const size_t dur = static_cast<size_t>((0.12 + 0.15 * u(rng)) * fs);
    const double f0 = 100 + 120 * u(rng);
    const double formant = 500 + 1500 * u(rng);
    for (int h = 1; h * f0 < 0.45 * fs; ++h) {
      const double g = (std::exp(-0.5 * std::pow((h * f0 - formant) / 300, 2)) + 0.05) / std::sqrt(h);
      const double ph = 2 * M_PI * u(rng);
      for (size_t i = 0; i < dur; ++i) {
        const double env = std::pow(std::sin(M_PI * static_cast<double>(i) / static_cast<double>(dur)), 2);
        x[pos + i] += static_cast<float>(0.05 * g * env * std::sin(2 * M_PI * h * f0 * static_cast<double>(i) / fs + ph));
      }
    }
    pos += dur + static_cast<size_t>((0.03 + 0.06 * u(rng)) * fs);
  }
  std::normal_distribution<double> floor(0.0, 1e-5);
  for (float& v : x) v += static_cast<float>(floor(rng));
  return x;
}

std::vector<float> delayed_by(const std::vector<float>& x, long d) {
  std::vector<float> y(x.size(), 0.0f);
  for (long i = 0; i < static_cast<long>(x.size()); ++i)
    if (i - d >= 0 && i - d < static_cast<long>(x.size())) y[static_cast<size_t>(i)] = x[static_cast<size_t>(i - d)];
  return y;
}

// The utterance governing reference time t (seconds).
const ps::AlignedUtterance& utterance_at(const std::vector<ps::AlignedUtterance>& u, double t) {
  for (size_t i = u.size(); i-- > 0;)
    if (u[i].start_s <= t) return u[i];
  return u.front();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const m::MetricError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// --- conformance -----------------------------------------------------------------------------

TEST(PesqConformance, EveryPairWithinTolerance) {
  std::ifstream f(kData + "values.json");
  const auto values = nlohmann::json::parse(f);
  const double tol = values["tolerance_abs"].get<double>();
  std::printf("%-4s %-16s %-6s %9s %9s %9s\n", "pair", "name", "score", "expected", "ours", "delta");
  for (const auto& p : values["pairs"]) {
    int fs = 0, fs_deg = 0;
    const auto ref = load(p["reference"].get<std::string>(), &fs);
    const auto deg = load(p["degraded"].get<std::string>(), &fs_deg);
    ASSERT_EQ(fs, p["fs"].get<int>());
    ASSERT_EQ(fs, fs_deg);
    const std::string id = p["id"].get<std::string>(), name = p["name"].get<std::string>();
    auto check = [&](const char* score, double ours) {
      const double want = p[score].get<double>();
      std::printf("%-4s %-16s %-6s %9.4f %9.4f %+9.4f\n", id.c_str(), name.c_str(), score + 5, want, ours, ours - want);
      EXPECT_NEAR(ours, want, tol) << id << " " << name << " " << score;
    };
    const auto nb = m::pesq(ref, deg, fs, PesqMode::narrowband);
    check("pesq_nb", nb.mos_lqo);
    check("pesq_nb_raw", nb.raw);
    if (!p["pesq_wb"].is_null()) check("pesq_wb", m::pesq(ref, deg, fs, PesqMode::wideband).mos_lqo);
  }
}

// --- Bark bands and loudness ---------------------------------------------------------------------

TEST(PesqBark, BandsCoverTheFrameBins) {
  for (int fs : {8000, 16000}) {
    const auto& t = ps::bark_table(fs);
    EXPECT_EQ(t.bins.size(), fs == 8000 ? 42u : 49u);
    EXPECT_EQ(std::accumulate(t.bins.begin(), t.bins.end(), 0), t.frame / 2) << fs;
    EXPECT_EQ(t.frame, fs / 1000 * 32);
    for (size_t b = 1; b < t.bins.size(); ++b) EXPECT_GT(t.centre_bark[b], t.centre_bark[b - 1]);
  }
}

TEST(PesqBark, PowerSumsTheBinsOfEachBand) {
  // 8 kHz: bands 0-7 are bins 0-7 (one each), band 8 bins 8-9, band 41 the last 11 bins.
  std::vector<double> bins(128, 0.0);
  bins[0] = 1e9;  // DC is not part of the model
  bins[8] = 1.0;
  bins[9] = 1.0;
  for (int k = 117; k < 128; ++k) bins[static_cast<size_t>(k)] = 1.0;
  const auto p = ps::bark_power(bins, 8000);
  ASSERT_EQ(p.size(), 42u);
  EXPECT_DOUBLE_EQ(p[0], 0.0);
  EXPECT_NEAR(p[8], 2 * 50.000027 * 2.764344e-5, 1e-15);  // 0.0027643455
  EXPECT_NEAR(p[41], 11 * 59.248363 * 2.764344e-5, 1e-15);  // 0.0180161142
  for (size_t b = 1; b < 41; ++b)
    if (b != 8) {
      EXPECT_EQ(p[b], 0.0) << b;
    }
  // 16 kHz: a 1 kHz tone (bin 32 of 256) lands in band 23 (bins 31-32, centre 977 Hz).
  std::vector<double> wide(256, 0.0);
  wide[32] = 1.0;
  const auto q = ps::bark_power(wide, 16000);
  for (size_t b = 0; b < q.size(); ++b) EXPECT_EQ(q[b] > 0.0, b == 23) << b;
  EXPECT_NEAR(q[23], 80.968781 * 6.910853e-6, 1e-15);
  EXPECT_THROW(ps::bark_power(wide, 8000), m::MetricError);
}

TEST(PesqBark, LoudnessFollowsZwickersLawAboveThreshold) {
  const auto& t = ps::bark_table(16000);
  std::vector<double> p(t.threshold.begin(), t.threshold.end());  // at threshold: inaudible
  for (double v : ps::loudness(p, 16000)) EXPECT_EQ(v, 0.0);
  p[20] = 3.0 * t.threshold[20];  // band 20 (7.2 Bark): exponent 0.23
  // Sl (thr / 0.5)^0.23 ((0.5 + 1.5)^0.23 - 1) with thr = 0.295121, Sl = 0.1866055
  EXPECT_NEAR(ps::loudness(p, 16000)[20], 0.0285688614, 1e-9);
  // Louder by 10 dB -> louder, but by much less than 10x (compressive).
  p[20] = 30.0 * t.threshold[20];
  const double louder = ps::loudness(p, 16000)[20];
  EXPECT_GT(louder, 3 * 0.0285688614);
  EXPECT_LT(louder, 10 * 0.0285688614);
}

// --- mappings ----------------------------------------------------------------------------------

TEST(PesqMapping, KnownPoints) {
  EXPECT_NEAR(m::pesq_nb_mos_lqo(4.5), 4.548638, 1e-6);
  EXPECT_NEAR(m::pesq_wb_mos_lqo(4.5), 4.643889, 1e-6);
  // The midpoints of the logistic curves: 0.999 + 2.
  EXPECT_NEAR(m::pesq_nb_mos_lqo(4.6607 / 1.4945), 2.999, 1e-12);
  EXPECT_NEAR(m::pesq_wb_mos_lqo(3.8224 / 1.3669), 2.999, 1e-12);
  EXPECT_NEAR(m::pesq_nb_mos_lqo(1.0), 1.160831, 1e-6);
  EXPECT_NEAR(m::pesq_wb_mos_lqo(1.0), 1.315149, 1e-6);
  EXPECT_NEAR(m::pesq_nb_mos_lqo(-0.5), 1.016843, 1e-6);
}

// --- whole score -----------------------------------------------------------------------------

TEST(Pesq, IdenticalSignalsScoreTheMaximum) {
  int fs = 0;
  const auto speech = load("wav/c03_16k.wav", &fs);
  const auto nb = m::pesq(speech, speech, fs, PesqMode::narrowband);
  EXPECT_NEAR(nb.raw, 4.5, 1e-9);
  EXPECT_NEAR(nb.mos_lqo, 4.5486, 1e-4);
  EXPECT_NEAR(m::pesq(speech, speech, fs, PesqMode::wideband).mos_lqo, 4.6439, 1e-4);
  const auto narrow = load("wav/k02_8k.wav", &fs);
  EXPECT_NEAR(m::pesq(narrow, narrow, fs, PesqMode::narrowband).raw, 4.5, 1e-9);
  const auto synthetic = to_float(m::test::speech_like(8000, 3.0, 7));
  EXPECT_NEAR(m::pesq(synthetic, synthetic, 8000, PesqMode::narrowband).raw, 4.5, 1e-9);
}

TEST(Pesq, DoesNotDependOnTheInputGain) {
  int fs = 0;
  const auto ref = load("wav/c07_16k.wav", &fs);
  auto deg = load("wav/p15_reverb_rt03.wav");
  const auto a = m::pesq(ref, deg, fs, PesqMode::wideband);
  for (float& v : deg) v *= 0.05f;
  const auto b = m::pesq(ref, deg, fs, PesqMode::wideband);
  EXPECT_NEAR(a.mos_lqo, b.mos_lqo, 1e-4);
}

TEST(Pesq, NoiseLowersTheScoreMonotonically) {
  const auto clean = m::test::speech_like(16000, 4.0, 3);
  const auto noise = m::test::white_noise(clean.size(), 4);
  double last = 5.0;
  for (double snr : {30.0, 15.0, 5.0, -5.0}) {
    const auto noisy = to_float(m::test::add_at_snr(clean, noise, snr));
    const double s = m::pesq(to_float(clean), noisy, 16000, PesqMode::wideband).mos_lqo;
    EXPECT_LT(s, last) << snr;
    last = s;
  }
  EXPECT_LT(last, 1.5);
}

TEST(Pesq, ADelayDoesNotCostQuality) {
  int fs = 0;
  const auto ref = load("wav/c04_16k.wav", &fs);
  // 120 ms later, with the degraded signal as long as the reference (its end cut off).
  const auto r = m::pesq(ref, delayed_by(ref, 1920), fs, PesqMode::wideband);
  EXPECT_GT(r.mos_lqo, 4.4);
}

TEST(Pesq, DifferentLengthsArePaddedNotRefused) {
  int fs = 0;
  const auto ref = load("wav/k03_8k.wav", &fs);
  auto deg = load("wav/p33_nb_g711mulaw.wav");
  const double same = m::pesq(ref, deg, fs, PesqMode::narrowband).raw;
  deg.resize(deg.size() + 4000, 0.0f);  // 0.5 s of trailing silence
  EXPECT_NEAR(m::pesq(ref, deg, fs, PesqMode::narrowband).raw, same, 0.05);
}

TEST(Pesq, ThreadsGiveTheSameScores) {
  // Each thread has its own buffers and FFT plans.
  int fs = 0;
  const auto ref = load("wav/c05_16k.wav", &fs);
  const auto deg = load("wav/p13_clip30.wav");
  const double alone = m::pesq(ref, deg, fs, PesqMode::wideband).mos_lqo;
  std::vector<double> got(4, 0.0);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < got.size(); ++t)
    threads.emplace_back([&, t] { got[t] = m::pesq(ref, deg, fs, t % 2 ? PesqMode::narrowband : PesqMode::wideband).mos_lqo; });
  for (auto& t : threads) t.join();
  const double nb = m::pesq(ref, deg, fs, PesqMode::narrowband).mos_lqo;
  for (size_t t = 0; t < got.size(); ++t) EXPECT_EQ(got[t], t % 2 ? nb : alone) << t;
}

// --- time alignment ----------------------------------------------------------------------------

TEST(PesqAlignment, RecoversAKnownDelay) {
  int fs = 0;
  const auto ref = load("wav/c01_16k.wav", &fs);
  for (long d : {0L, 37L, 400L, -250L}) {
    const auto u = ps::align(ref, delayed_by(ref, d), fs, PesqMode::wideband);
    ASSERT_FALSE(u.empty());
    for (const auto& x : u) EXPECT_EQ(x.delay_samples, d) << "delay " << d << " at " << x.start_s << " s";
  }
  const auto narrow = load("wav/k02_8k.wav", &fs);
  for (const auto& x : ps::align(narrow, delayed_by(narrow, 123), fs, PesqMode::narrowband)) EXPECT_EQ(x.delay_samples, 123);
}

TEST(PesqAlignment, FindsADelayChangeInsideAnUtterance) {
  const int fs = 16000;
  const auto ref = continuous_speech(fs, 5.0, 11);
  // One utterance for the reference alone.
  const auto whole = ps::align(ref, ref, fs, PesqMode::wideband);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].delay_samples, 0);
  // The pause nearest 2.5 s, where 25 ms of silence are inserted or 25 ms of the pause dropped:
  // the delay steps from 0 to +400 or -400 samples there, and nothing audible changes.
  size_t at = static_cast<size_t>(2.3 * fs);
  double quietest = 1e30;
  for (size_t i = at; i < static_cast<size_t>(2.7 * fs); i += 16) {
    double e = 0;
    for (size_t k = i; k < i + 480; ++k) e += static_cast<double>(ref[k]) * ref[k];
    if (e < quietest) quietest = e, at = i + 40;
  }
  for (long jump : {400L, -400L}) {
    std::vector<float> deg(ref.begin(), ref.begin() + static_cast<long>(at));
    if (jump > 0) deg.insert(deg.end(), static_cast<size_t>(jump), 0.0f);
    deg.insert(deg.end(), ref.begin() + static_cast<long>(at) - std::min(jump, 0L), ref.end());
    const auto u = ps::align(ref, deg, fs, PesqMode::wideband);
    ASSERT_GE(u.size(), 2u) << jump;
    EXPECT_EQ(utterance_at(u, 1.0).delay_samples, 0) << jump;
    EXPECT_EQ(utterance_at(u, 4.0).delay_samples, jump) << jump;
    // The split lies near the change.
    for (size_t i = 1; i < u.size(); ++i) {
      if (u[i].delay_samples != u[i - 1].delay_samples) {
        EXPECT_NEAR(u[i].start_s, static_cast<double>(at) / fs, 0.2) << jump;
      }
    }
    // Scored with the split, the changed pause costs almost nothing (4.64 is the maximum).
    EXPECT_GT(m::pesq(ref, deg, fs, PesqMode::wideband).mos_lqo, 4.4) << jump;
  }
}

// --- bad input ---------------------------------------------------------------------------------

TEST(PesqErrors, ClearMessages) {
  int fs = 0;
  const auto speech = load("wav/c02_16k.wav", &fs);
  const std::vector<float> zeros(speech.size(), 0.0f);
  EXPECT_EQ(error_of([&] { m::pesq(zeros, speech, fs, PesqMode::wideband); }),
            "pesq: the reference is silent (no power in the 350-3250 Hz speech band)");
  const std::vector<float> short_ref(3999, 0.1f);
  EXPECT_EQ(error_of([&] { m::pesq(short_ref, speech, fs, PesqMode::wideband); }),
            "pesq: the reference is shorter than 0.25 s (3999 samples at 16000 Hz, at least 4000 needed)");
  EXPECT_EQ(error_of([&] { m::pesq(speech, std::vector<float>(100, 0.0f), fs, PesqMode::narrowband); }),
            "pesq: the degraded signal is shorter than 0.25 s (100 samples at 16000 Hz, at least 4000 needed)");
  EXPECT_EQ(error_of([&] { m::pesq(speech, 16000, speech, 8000, PesqMode::narrowband); }),
            "pesq: the reference is at 16000 Hz but the degraded signal at 8000 Hz (the rates must match)");
  EXPECT_EQ(error_of([&] { m::pesq(speech, speech, 44100, PesqMode::narrowband); }),
            "pesq: unsupported sample rate 44100 Hz (8000 or 16000 Hz)");
  EXPECT_EQ(error_of([&] { m::pesq(speech, speech, 8000, PesqMode::wideband); }),
            "pesq: wideband mode (P.862.2) needs 16000 Hz, got 8000 Hz");
  auto broken = speech;
  broken[1234] = std::nanf("");
  EXPECT_EQ(error_of([&] { m::pesq(speech, broken, fs, PesqMode::wideband); }),
            "pesq: the degraded signal has a non-finite sample at index 1234");
  EXPECT_EQ(error_of([] { ps::bark_table(44100); }), "pesq: unsupported sample rate 44100 Hz (8000 or 16000 Hz)");
}

TEST(PesqErrors, SilentDegradedSignalIsRefused) {
  // The standard scales each signal to a fixed level, which a silent one does not have.
  int fs = 0;
  const auto speech = load("wav/c02_16k.wav", &fs);
  const std::vector<float> zeros(speech.size(), 0.0f);
  EXPECT_EQ(error_of([&] { m::pesq(speech, zeros, fs, PesqMode::narrowband); }),
            "pesq: the degraded signal is silent (no power in the 350-3250 Hz speech band)");
}
