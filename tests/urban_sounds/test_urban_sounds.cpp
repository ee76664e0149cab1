#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

#include "masa/dsp/real_fft.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

using masa::urban::all_classes;
using masa::urban::synthesize;
using masa::urban::SynthOptions;
using masa::urban::UrbanClass;
using ::testing::HasSubstr;

namespace {

// Welch power spectrum (Hann, 50 % overlap), bins 0..nfft/2.
std::vector<double> power_spectrum(const std::vector<float>& x, size_t nfft) {
  std::vector<double> psd(nfft / 2 + 1, 0.0);
  masa::dsp::RealFft fft(nfft);
  float* in = fft.time();
  const std::complex<float>* out = fft.freq();
  size_t frames = 0;
  for (size_t start = 0; start + nfft <= x.size(); start += nfft / 2) {
    for (size_t i = 0; i < nfft; ++i) {
      in[i] = x[start + i] * static_cast<float>(0.5 - 0.5 * std::cos(2 * M_PI * static_cast<double>(i) / nfft));
    }
    fft.forward();
    for (size_t k = 0; k < psd.size(); ++k) psd[k] += double(out[k].real()) * out[k].real() + double(out[k].imag()) * out[k].imag();
    ++frames;
  }
  for (auto& v : psd) v /= std::max<size_t>(frames, 1);
  return psd;
}

// Samples inside the activity intervals, one after another.
std::vector<float> active_part(const masa::urban::UrbanSignal& s, int rate) {
  std::vector<float> out;
  for (const auto& [a, b] : s.activity) {
    const auto i0 = static_cast<size_t>(a * rate), i1 = std::min(s.samples.size(), static_cast<size_t>(b * rate));
    out.insert(out.end(), s.samples.begin() + static_cast<ptrdiff_t>(i0), s.samples.begin() + static_cast<ptrdiff_t>(i1));
  }
  return out;
}

double crest_factor_db(const std::vector<float>& x) {
  double peak = 0, e = 0;
  for (float v : x) peak = std::max(peak, double(std::abs(v))), e += double(v) * v;
  return 20 * std::log10(peak / std::sqrt(e / static_cast<double>(x.size())));
}

// Simple features a classifier could use: spectral centroid, low-frequency energy share,
// spectral flatness (tonal vs noisy), crest factor, and how much the 10 ms level fluctuates.
std::vector<double> features(const masa::urban::UrbanSignal& s, int rate) {
  const auto x = active_part(s, rate);
  const size_t nfft = 2048;
  const auto p = power_spectrum(x, nfft);
  const double df = static_cast<double>(rate) / nfft;
  double tot = 0, cen = 0, low = 0, logsum = 0;
  size_t nb = 0;
  for (size_t k = 1; k < p.size(); ++k) {
    const double f = static_cast<double>(k) * df;
    if (f > 8000) break;
    tot += p[k];
    cen += f * p[k];
    if (f < 300) low += p[k];
    logsum += std::log(p[k] + 1e-20);
    ++nb;
  }
  const double flatness = std::exp(logsum / static_cast<double>(nb)) / (tot / static_cast<double>(nb));
  std::vector<double> lv;
  const auto frame = static_cast<size_t>(rate / 100);
  for (size_t i = 0; i + frame <= x.size(); i += frame) {
    double e = 0;
    for (size_t j = 0; j < frame; ++j) e += double(x[i + j]) * x[i + j];
    lv.push_back(10 * std::log10(e / frame + 1e-12));
  }
  const double mean = std::accumulate(lv.begin(), lv.end(), 0.0) / static_cast<double>(lv.size());
  double var = 0;
  for (double v : lv) var += (v - mean) * (v - mean);
  return {std::log(cen / tot), low / tot, std::log(flatness), crest_factor_db(x), std::sqrt(var / static_cast<double>(lv.size()))};
}

}  // namespace

TEST(UrbanSounds, ClassNamesRoundTrip) {
  EXPECT_EQ(all_classes().size(), 6u);
  for (UrbanClass c : all_classes()) {
    EXPECT_EQ(masa::urban::parse_class(masa::urban::to_string(c)), c);
    EXPECT_THAT(masa::urban::class_names(), HasSubstr(masa::urban::to_string(c)));
  }
  EXPECT_EQ(masa::urban::parse_class("Car-Horn"), UrbanClass::car_horn);
  EXPECT_EQ(masa::urban::parse_class("jackhammer"), std::nullopt);
  EXPECT_EQ(masa::urban::parse_class(""), std::nullopt);
}

TEST(UrbanSounds, DeterministicExactLengthAndPeakLevel) {
  for (UrbanClass c : all_classes()) {
    for (int rate : {48000, 44100}) {
      const double d = 1.7;
      const auto a = synthesize(c, d, rate, 12);
      const auto b = synthesize(c, d, rate, 12);
      const auto other = synthesize(c, d, rate, 13);
      SCOPED_TRACE(std::string(masa::urban::to_string(c)) + " at " + std::to_string(rate));
      ASSERT_EQ(a.samples.size(), static_cast<size_t>(std::llround(d * rate)));
      EXPECT_EQ(a.samples, b.samples);
      EXPECT_EQ(a.activity, b.activity);
      EXPECT_NE(a.samples, other.samples);
      float peak = 0;
      for (float v : a.samples) {
        ASSERT_TRUE(std::isfinite(v));
        peak = std::max(peak, std::abs(v));
      }
      EXPECT_NEAR(peak, 0.5f, 1e-6f);
    }
  }
  for (UrbanClass c : all_classes()) {
    EXPECT_TRUE(synthesize(c, 0.0, 48000, 1).samples.empty());
    // Even a short request holds the sound.
    const auto s = synthesize(c, 0.25, 16000, 3);
    EXPECT_EQ(s.samples.size(), 4000u);
    EXPECT_FALSE(s.activity.empty()) << masa::urban::to_string(c);
  }
}

TEST(UrbanSounds, ActivityMatchesTheEnergy) {
  const int rate = 16000;
  for (UrbanClass c : all_classes()) {
    for (uint64_t seed : {1u, 2u, 3u}) {
      const auto s = synthesize(c, 12.0, rate, seed);
      SCOPED_TRACE(std::string(masa::urban::to_string(c)) + " seed " + std::to_string(seed));
      ASSERT_FALSE(s.activity.empty());
      double prev_end = -1;
      std::vector<bool> on(s.samples.size(), false);
      for (const auto& [a, b] : s.activity) {
        EXPECT_GT(a, prev_end);
        EXPECT_LT(a, b);
        EXPECT_LE(b, 12.0);
        prev_end = b;
        double e = 0;
        const auto i0 = static_cast<size_t>(a * rate), i1 = static_cast<size_t>(b * rate);
        for (size_t i = i0; i < i1; ++i) e += double(s.samples[i]) * s.samples[i], on[i] = true;
        // Every interval holds sound (above -50 dBFS RMS).
        EXPECT_GT(10 * std::log10(e / static_cast<double>(i1 - i0)), -50.0) << a << ".." << b;
      }
      double e_on = 0, e_off = 0;
      size_t n_on = 0, n_off = 0;
      for (size_t i = 0; i < s.samples.size(); ++i) {
        (on[i] ? e_on : e_off) += double(s.samples[i]) * s.samples[i];
        ++(on[i] ? n_on : n_off);
      }
      if (n_off > static_cast<size_t>(rate) / 10) {
        // Outside the intervals there is (almost) nothing: at least 30 dB below.
        EXPECT_GT(10 * std::log10((e_on / n_on) / (e_off / n_off + 1e-30)), 30.0);
      }
    }
  }
  // Continuous sounds are on all the time; intermittent ones have gaps.
  for (UrbanClass c : {UrbanClass::siren, UrbanClass::engine_idling}) {
    const auto s = synthesize(c, 10.0, rate, 4);
    ASSERT_EQ(s.activity.size(), 1u);
    EXPECT_DOUBLE_EQ(s.activity[0].second - s.activity[0].first, 10.0);
  }
  for (UrbanClass c : {UrbanClass::car_horn, UrbanClass::dog_bark, UrbanClass::gun_shot, UrbanClass::drilling}) {
    EXPECT_GE(synthesize(c, 20.0, rate, 4).activity.size(), 3u) << masa::urban::to_string(c);
  }
}

TEST(UrbanSounds, CarHornHasThePapersPeaks) {
  double worst = 0.0, min_share = 1.0;
  for (int rate : {48000, 16000}) {
    for (uint64_t seed = 0; seed < 6; ++seed) {
      SCOPED_TRACE("rate " + std::to_string(rate) + " seed " + std::to_string(seed));
      const auto s = synthesize(UrbanClass::car_horn, 6.0, rate, seed);
      const size_t nfft = rate == 48000 ? 16384 : 8192;  // ~3 or 2 Hz bins
      const auto p = power_spectrum(active_part(s, rate), nfft);
      const double df = static_cast<double>(rate) / nfft;
      auto bin = [&](double f) { return static_cast<size_t>(std::llround(f / df)); };
      double band_max = 0, band_energy = 0, near_peaks = 0;
      for (size_t k = bin(950); k <= bin(4100); ++k) {
        band_max = std::max(band_max, p[k]);
        band_energy += p[k];
        for (double f : masa::urban::kCarHornPeaksHz) {
          if (std::abs(static_cast<double>(k) * df - f) <= 0.02 * f) {
            near_peaks += p[k];
            break;
          }
        }
      }
      for (double f : masa::urban::kCarHornPeaksHz) {
        // The strongest bin within +-2 % is a local maximum and a real peak (within 25 dB of
        // the band's strongest).
        size_t best = bin(0.98 * f);
        for (size_t k = bin(0.98 * f); k <= bin(1.02 * f); ++k) {
          if (p[k] > p[best]) best = k;
        }
        EXPECT_GT(best, bin(0.98 * f)) << f;
        EXPECT_LT(best, bin(1.02 * f)) << f;
        EXPECT_GT(10 * std::log10(p[best] / band_max), -25.0) << f << " Hz, peak at " << best * df;
        worst = std::max(worst, std::abs(static_cast<double>(best) * df - f) / f);
      }
      // Nearly all of the 1-4 kHz energy sits on those peaks.
      EXPECT_GT(near_peaks / band_energy, 0.9);
      min_share = std::min(min_share, near_peaks / band_energy);
    }
  }
  std::printf("car horn: worst peak offset %.2f %%, least 1-4 kHz energy share on the peaks %.3f\n", 100 * worst,
              min_share);
}

TEST(UrbanSounds, SirenSweepsBetweenLowAndHighPitch) {
  const int rate = 16000;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    const auto s = synthesize(UrbanClass::siren, 12.0, rate, seed);
    // Track the strongest frequency in 400-2000 Hz in 32 ms frames.
    const size_t nfft = 512;
    std::vector<double> track;
    for (size_t start = 0; start + nfft <= s.samples.size(); start += nfft) {
      const std::vector<float> frame(s.samples.begin() + static_cast<ptrdiff_t>(start),
                                     s.samples.begin() + static_cast<ptrdiff_t>(start + nfft));
      const auto p = power_spectrum(frame, nfft);
      size_t best = 13;  // 406 Hz
      for (size_t k = 13; k <= 64; ++k) {
        if (p[k] > p[best]) best = k;
      }
      track.push_back(static_cast<double>(best) * rate / nfft);
    }
    std::sort(track.begin(), track.end());
    const double lo = track[track.size() * 3 / 100], hi = track[track.size() * 97 / 100];
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + std::to_string(lo) + ".." + std::to_string(hi));
    std::printf("siren seed %d: pitch track 3rd..97th percentile %.0f..%.0f Hz\n", static_cast<int>(seed), lo, hi);
    EXPECT_GT(lo, 500.0);
    EXPECT_LT(lo, 900.0);
    EXPECT_GT(hi, 1100.0);
    EXPECT_LT(hi, 1900.0);
    EXPECT_GT(hi / lo, 1.7);
    // It sweeps, not jumps: many distinct pitches in between.
    std::vector<double> mid;
    for (double f : track) {
      if (f > lo * 1.15 && f < hi / 1.15) mid.push_back(f);
    }
    EXPECT_GT(mid.size(), track.size() / 5);
  }
}

TEST(UrbanSounds, GunShotIsImpulsive) {
  const int rate = 48000;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    const auto shot = synthesize(UrbanClass::gun_shot, 8.0, rate, seed);
    const double crest = crest_factor_db(active_part(shot, rate));
    EXPECT_GT(crest, 20.0) << "seed " << seed;
    std::printf("gun shot seed %d: crest factor %.1f dB\n", static_cast<int>(seed), crest);
    // Broadband: the blast (first 10 ms of each shot) has a sizeable share above 2 kHz.
    std::vector<float> blasts;
    for (const auto& [a, b] : shot.activity) {
      const auto i0 = static_cast<size_t>(a * rate);
      for (size_t i = i0; i < std::min(shot.samples.size(), i0 + rate / 100); ++i) blasts.push_back(shot.samples[i]);
    }
    const auto p = power_spectrum(blasts, 256);
    double hi = 0, tot = 0;
    for (size_t k = 1; k < p.size(); ++k) {
      tot += p[k];
      if (k * rate / 256.0 > 2000) hi += p[k];
    }
    EXPECT_GT(hi / tot, 0.1) << "seed " << seed;
    std::printf("gun shot seed %d: blast energy above 2 kHz %.2f\n", static_cast<int>(seed), hi / tot);
    for (UrbanClass c : {UrbanClass::siren, UrbanClass::car_horn, UrbanClass::engine_idling}) {
      const double other = crest_factor_db(active_part(synthesize(c, 5.0, 16000, seed), 16000));
      EXPECT_LT(other, crest - 6.0) << masa::urban::to_string(c) << " seed " << seed;
      std::printf("  %s seed %d: crest factor %.1f dB\n", masa::urban::to_string(c), static_cast<int>(seed), other);
    }
  }
}

TEST(UrbanSounds, EngineIdlingIsLowFrequency) {
  const int rate = 16000;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    const auto s = synthesize(UrbanClass::engine_idling, 6.0, rate, seed);
    const auto p = power_spectrum(s.samples, 4096);
    double low = 0, tot = 0;
    for (size_t k = 1; k < p.size(); ++k) {
      tot += p[k];
      if (k * rate / 4096.0 < 500) low += p[k];
    }
    EXPECT_GT(low / tot, 0.8) << "seed " << seed;
    std::printf("engine idling seed %d: energy below 500 Hz %.2f\n", static_cast<int>(seed), low / tot);
  }
}

TEST(UrbanSounds, ClassesAreDistinguishableBySimpleFeatures) {
  const int rate = 16000;
  std::map<UrbanClass, std::vector<std::vector<double>>> train, test;
  for (UrbanClass c : all_classes()) {
    for (uint64_t seed = 100; seed < 105; ++seed) train[c].push_back(features(synthesize(c, 5.0, rate, seed), rate));
    for (uint64_t seed = 200; seed < 205; ++seed) test[c].push_back(features(synthesize(c, 5.0, rate, seed), rate));
  }
  // z-score the features over the training set, then nearest class centroid.
  const size_t nf = train.begin()->second[0].size();
  std::vector<double> mean(nf, 0), sd(nf, 0);
  size_t count = 0;
  for (auto& [c, v] : train) {
    for (auto& f : v) {
      for (size_t i = 0; i < nf; ++i) mean[i] += f[i];
      ++count;
    }
  }
  for (auto& m : mean) m /= count;
  for (auto& [c, v] : train) {
    for (auto& f : v) {
      for (size_t i = 0; i < nf; ++i) sd[i] += (f[i] - mean[i]) * (f[i] - mean[i]);
    }
  }
  for (auto& s : sd) s = std::sqrt(s / count) + 1e-12;
  std::map<UrbanClass, std::vector<double>> centroid;
  for (auto& [c, v] : train) {
    centroid[c].assign(nf, 0);
    for (auto& f : v) {
      for (size_t i = 0; i < nf; ++i) centroid[c][i] += (f[i] - mean[i]) / sd[i] / v.size();
    }
  }
  int correct = 0, total = 0;
  for (auto& [c, v] : test) {
    for (auto& f : v) {
      UrbanClass best = c;
      double best_d = 1e300;
      for (auto& [k, m] : centroid) {
        double d = 0;
        for (size_t i = 0; i < nf; ++i) d += std::pow((f[i] - mean[i]) / sd[i] - m[i], 2);
        if (d < best_d) best_d = d, best = k;
      }
      correct += best == c;
      ++total;
      EXPECT_EQ(masa::urban::to_string(best), std::string(masa::urban::to_string(c)));
    }
  }
  EXPECT_GE(correct, total - 1);
  std::printf("nearest-centroid on 5 features: %d of %d held-out seeds right\n", correct, total);
}

TEST(UrbanSounds, BadArgumentsAreRejected) {
  auto msg = [](double d, int rate) {
    try {
      synthesize(UrbanClass::siren, d, rate, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(msg(-1.0, 16000), HasSubstr("duration_s must be a finite number >= 0"));
  EXPECT_THAT(msg(INFINITY, 16000), HasSubstr("duration_s"));
  EXPECT_THAT(msg(1.0, 100), HasSubstr("sample_rate must be in [8000, 384000] Hz, got 100"));
}

TEST(UrbanSounds, SustainedHornHonksLastTheAskedLengths) {
  SynthOptions o;
  o.honk_s = std::pair{1.0, 4.0};
  const auto s = synthesize(UrbanClass::car_horn, 60.0, 16000, 5, o);
  ASSERT_GE(s.activity.size(), 10u);
  double on = 0;
  for (size_t i = 0; i < s.activity.size(); ++i) {
    const auto [a, b] = s.activity[i];
    on += b - a;
    // The honk plus its 40-ms release; the last may be cut by the end of the signal.
    if (i + 1 < s.activity.size()) {
      EXPECT_GE(b - a, 1.0) << i;
      EXPECT_LE(b - a, 4.05) << i;
      EXPECT_GE(s.activity[i + 1].first - b, 0.25) << i;
    }
  }
  EXPECT_GT(on / 60.0, 0.6);  // mostly sounding, unlike the default's toots
  // The default horn is unchanged by the option's existence, and the option changes the horn.
  EXPECT_EQ(synthesize(UrbanClass::car_horn, 5.0, 16000, 5).samples, synthesize(UrbanClass::car_horn, 5.0, 16000, 5, {}).samples);
  EXPECT_NE(synthesize(UrbanClass::car_horn, 5.0, 16000, 5).samples, synthesize(UrbanClass::car_horn, 5.0, 16000, 5, o).samples);
}

TEST(UrbanSounds, HonkLengthsAreRefusedForOtherClassesAndOutOfRange) {
  auto msg = [](UrbanClass c, double a, double b) {
    SynthOptions o;
    o.honk_s = std::pair{a, b};
    try {
      synthesize(c, 1.0, 16000, 1, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(msg(UrbanClass::siren, 1, 2), HasSubstr("honk_s applies to car_horn only, not siren"));
  EXPECT_THAT(msg(UrbanClass::car_horn, 2, 1), HasSubstr("0.05 <= min <= max <= 30"));
  EXPECT_THAT(msg(UrbanClass::car_horn, 0.01, 1), HasSubstr("0.05 <= min <= max <= 30"));
  EXPECT_THAT(msg(UrbanClass::car_horn, 1, 40), HasSubstr("0.05 <= min <= max <= 30"));
}
