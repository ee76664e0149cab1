// Noise fields: pink spectrum, diffuse coherence sin(kd)/(kd) between mics, SNRs as asked,
// and sensor noise independent across mics.
#include <gtest/gtest.h>

#include <cmath>

#include "masa/dsp/real_fft.hpp"
#include "masa/sim/noise.hpp"
#include "masa/sim/scene.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

using testing::base_scene;
using testing::channel;
using testing::noise_source;

double band_power(const std::vector<float>& x, int fs, double f0, double f1) {
  // Welch PSD summed over [f0, f1).
  const size_t frame = 4096;
  const std::vector<float> y = x;
  const auto coh = estimate_coherence(y, y, frame);  // (unused: checks the estimator runs on equal inputs)
  (void)coh;
  std::vector<double> psd(frame / 2 + 1, 0.0);
  masa::dsp::RealFftDouble fft(frame);
  double* buf = fft.time();
  const std::complex<double>* spec = fft.freq();
  for (size_t a = 0; a + frame <= x.size(); a += frame) {
    for (size_t i = 0; i < frame; ++i) buf[i] = x[a + i] * (0.5 - 0.5 * std::cos(2.0 * 3.14159265358979 * i / frame));
    fft.forward();
    for (size_t k = 0; k < fft.bins(); ++k) psd[k] += std::norm(spec[k]);
  }
  double acc = 0.0;
  for (size_t k = 0; k < psd.size(); ++k) {
    const double f = static_cast<double>(k) * fs / frame;
    if (f >= f0 && f < f1) acc += psd[k];
  }
  return acc;
}

TEST(Noise, PinkFallsThreeDbPerOctave) {
  const auto x = pink_noise(48000 * 10, 48000, 3);
  double var = 0.0;
  for (float v : x) var += static_cast<double>(v) * v;
  EXPECT_NEAR(var / x.size(), 1.0, 1e-3);
  // Equal power per octave.
  const double lo = band_power(x, 48000, 250, 500), hi = band_power(x, 48000, 4000, 8000);
  EXPECT_NEAR(10.0 * std::log10(hi / lo), 0.0, 0.5);
}

TEST(Noise, WhiteIsFlatAndSeeded) {
  const auto a = white_noise(48000 * 5, 11), b = white_noise(48000 * 5, 11), c = white_noise(48000 * 5, 12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const double lo = band_power(a, 48000, 500, 1000), hi = band_power(a, 48000, 8000, 8500);
  EXPECT_NEAR(10.0 * std::log10(hi / lo), 0.0, 0.5);
}

TEST(Noise, DiffuseCoherenceIsSincOfKd) {
  // aira3 plus a fourth mic 0.5 m away: coherence per pair against sin(kd)/(kd).
  const std::vector<Vec3> mics{{0, 0, 0}, {0, -0.18, 0}, {-0.156, -0.09, 0}, {0.3, 0.4, 0.0}};
  const int fs = 48000;
  std::vector<std::vector<float>> ind;
  for (size_t m = 0; m < mics.size(); ++m) ind.push_back(white_noise(static_cast<size_t>(fs) * 20, 100 + m));
  const auto out = impose_diffuse_coherence(ind, mics, 343.0, fs);
  for (size_t m = 0; m < mics.size(); ++m) {
    double p = 0.0;
    for (float v : out[m]) p += static_cast<double>(v) * v;
    EXPECT_NEAR(p / out[m].size(), 1.0, 0.02) << "mic " << m;
  }
  const size_t frame = 1024;
  for (size_t i = 0; i < mics.size(); ++i) {
    for (size_t j = i + 1; j < mics.size(); ++j) {
      const double d = norm(mics[i] - mics[j]);
      const auto coh = estimate_coherence(out[i], out[j], frame);
      double err = 0.0, worst = 0.0;
      size_t n = 0;
      for (size_t k = 1; k < coh.size(); ++k) {
        const double f = static_cast<double>(k) * fs / frame;
        if (f < 100 || f > 20000) continue;
        const double e = std::abs(coh[k] - diffuse_coherence(f, d, 343.0));
        err += e;
        worst = std::max(worst, e);
        ++n;
      }
      std::printf("diffuse coherence, d = %.3f m: mean |error| %.4f, worst %.3f (100 Hz - 20 kHz)\n", d, err / n,
                  worst);
      EXPECT_LT(err / n, 0.03) << "pair " << i << "-" << j << " (d = " << d << " m)";
      EXPECT_LT(worst, 0.12) << "pair " << i << "-" << j;
    }
  }
}

TEST(Noise, SceneSnrsAreAsAsked) {
  for (const std::string type : {"white", "pink"}) {
    SceneSpec s = base_scene(6.0);
    s.sources.push_back(noise_source("target", 0.0, 1.2));
    s.sources[0].role = "target";
    s.diffuse.type = type;
    s.diffuse.snr_db = 10.0;
    const RenderedScene r = render_scene(s, {});
    // Everything but the target image at mic0 is noise.
    const auto x = channel(r, 0);
    double ps = 0.0, pn = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double sig = r.sources[0].image[i];
      ps += sig * sig;
      pn += (x[i] - sig) * (x[i] - sig);
    }
    std::printf("diffuse %s at 10 dB asked: %.2f dB measured (whole-scene power)\n", type.c_str(),
                10.0 * std::log10(ps / pn));
    EXPECT_NEAR(10.0 * std::log10(ps / pn), 10.0, 0.3) << type;
    EXPECT_NEAR(10.0 * std::log10(r.reference_power / r.diffuse_power), 10.0, 1e-9);
  }
}

TEST(Noise, SensorNoiseIsIndependentPerMic) {
  SceneSpec s = base_scene(5.0);
  s.sources.push_back(noise_source("target", 0.0, 1.2));
  s.sources[0].role = "target";
  s.sources[0].level_db = -200.0 / 2;  // tiny but non-zero: the noise dominates
  s.sensor_snr_db = -20.0;
  const RenderedScene r = render_scene(s, {});
  const auto a = channel(r, 0), b = channel(r, 1);
  const auto coh = estimate_coherence(a, b, 1024);
  double mean = 0.0;
  for (size_t k = 1; k < coh.size(); ++k) mean += std::abs(coh[k]);
  EXPECT_LT(mean / (coh.size() - 1), 0.05);
}

TEST(Noise, BabbleIsTalkersPerMicWithDiffuseCoherence) {
  // Speech stand-in: seeded white noise per request; the provider counts the requests.
  auto count = std::make_shared<int>(0);
  const SignalProvider provider = [count](const SignalRequest& r) {
    ++*count;
    EXPECT_EQ(r.cls, "speech");
    EXPECT_EQ(r.voice, "fr");
    SourceSignal s;
    s.samples = white_noise(static_cast<size_t>(std::llround(r.duration_s * r.sample_rate)), r.seed);
    return s;
  };
  SceneSpec s = base_scene(8.0);
  s.sources.push_back(noise_source("target", 0.0, 1.2));
  s.sources[0].role = "target";
  s.sources[0].level_db = -60.0;  // the noise dominates the mixture
  s.diffuse.type = "babble";
  s.diffuse.snr_db = -40.0;
  s.diffuse.babble_talkers = 4;
  s.diffuse.babble_voices = {"fr"};
  const RenderedScene r = render_scene(s, provider);
  EXPECT_EQ(*count, 3 * 4);  // independent talkers for every mic
  const auto a = channel(r, 0), b = channel(r, 1);
  const auto coh = estimate_coherence(a, b, 1024);
  double err = 0.0;
  size_t n = 0;
  for (size_t k = 1; k < coh.size(); ++k) {
    const double f = static_cast<double>(k) * 48000.0 / 1024.0;
    if (f < 100 || f > 20000) continue;
    err += std::abs(coh[k] - diffuse_coherence(f, 0.18, 343.0));
    ++n;
  }
  EXPECT_LT(err / n, 0.04);
}

}  // namespace
}  // namespace masa::sim
