// Unit tests of libs/beamforming: WOLA framing, steering table, phase mask, MVDR, validation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "far_field_scene.hpp"
#include "masa/beamforming/beamformer.hpp"
#include "masa/core/angles.hpp"

namespace bf = masa::beamforming;
using masa::test::Channels;

namespace {

masa::ArrayGeometry aira3() {
  masa::ArrayGeometry a;
  a.name = "aira3";
  a.mics = {{0.0, 0.0, 0.0}, {0.0, -0.18, 0.0}, {-0.156, -0.09, 0.0}};
  return a;
}

// M mics on a circle of radius r, mic0 at the origin (the reference), the others around it.
masa::ArrayGeometry circle(int M, double r) {
  masa::ArrayGeometry a;
  a.name = "circle" + std::to_string(M);
  a.mics.push_back({0.0, 0.0, 0.0});
  for (int m = 1; m < M; ++m) {
    const double phi = 2 * masa::kPi * (m - 1) / (M - 1);
    a.mics.push_back({r * std::cos(phi), r * std::sin(phi), 0.0});
  }
  return a;
}

std::vector<float> white(size_t n, uint32_t seed, double level) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, static_cast<float>(level));
  std::vector<float> x(n);
  for (float& v : x) v = g(rng);
  return x;
}

// White noise band-limited to 20 kHz, as a 48 kHz capture is (anti-alias filter): a fractional
// delay of content at Nyquist is not defined.
std::vector<float> noise(size_t n, uint32_t seed, double level, double f_lo = 0.0, double f_hi = 20000.0) {
  return masa::test::band_limited(white(n, seed, level), 48000.0, f_lo, f_hi);
}

struct Outputs {
  std::vector<float> target, interference;
};

Outputs run(bf::Beamformer& b, const Channels& in) {
  Outputs o;
  const size_t N = static_cast<size_t>(b.hop());
  const size_t blocks = in.front().size() / N;
  std::vector<float> t(N), i(N);
  std::vector<const float*> p(in.size());
  for (size_t k = 0; k < blocks; ++k) {
    for (size_t c = 0; c < in.size(); ++c) p[c] = in[c].data() + k * N;
    b.process(p, t, b.params().interference ? std::span<float>(i) : std::span<float>{});
    o.target.insert(o.target.end(), t.begin(), t.end());
    o.interference.insert(o.interference.end(), i.begin(), i.end());
  }
  return o;
}

// x delayed by d samples, same length.
std::vector<float> delayed(const std::vector<float>& x, size_t d) {
  std::vector<float> y(x.size(), 0.0f);
  std::copy(x.begin(), x.end() - static_cast<std::ptrdiff_t>(d), y.begin() + static_cast<std::ptrdiff_t>(d));
  return y;
}

// Error of out against mic0 delayed by one block, skipping the first two blocks.
double identity_error_db(const std::vector<float>& out, const std::vector<float>& mic0) {
  const auto ref = delayed(mic0, 1024);
  const size_t skip = 2048;
  return masa::test::error_db(std::span(out).subspan(skip, out.size() - 2 * skip),
                              std::span(ref).subspan(skip, out.size() - 2 * skip));
}

Channels trimmed(Channels c, size_t n) {
  for (auto& x : c) x.resize(n);
  return c;
}

}  // namespace

TEST(Wola, AnalysisThenSynthesisIsADelayOfOneHop) {
  bf::WolaAnalysis a;
  bf::WolaSynthesis s;
  a.configure(2, 1024);
  s.configure(1024);
  const auto x = noise(1024 * 40, 1, 0.1);
  std::vector<float> y;
  std::vector<float> out(1024);
  for (size_t b = 0; b < 40; ++b) {
    const float* p[2] = {x.data() + b * 1024, x.data() + b * 1024};
    a.push(p);
    std::copy_n(a.spectrum(0).begin(), a.bins(), s.spectrum().begin());
    s.emit(out);
    y.insert(y.end(), out.begin(), out.end());
  }
  EXPECT_LT(identity_error_db(y, x), -120.0);
}

TEST(Steering, WeightsAreTheRelativeArrivalPhases) {
  bf::SteeringTable t;
  const auto a = aira3();
  t.configure(a, 2048, 48000.0);
  for (double theta : {-170.0, -45.0, 0.0, 33.3, 90.0, 180.0}) {
    t.steer(theta);
    for (int m = 0; m < 3; ++m) {
      const double tau = a.arrival_time(m, theta) - a.arrival_time(0, theta);
      EXPECT_NEAR(t.delay(m), tau, 1e-15);
      for (int k : {0, 1, 63, 64, 65, 500, 1023, 1024}) {
        const auto expect = std::polar(1.0, -2.0 * masa::kPi * k * 48000.0 / 2048.0 * tau);
        EXPECT_NEAR(t.weights(m)[static_cast<size_t>(k)].real(), expect.real(), 2e-6);
        EXPECT_NEAR(t.weights(m)[static_cast<size_t>(k)].imag(), expect.imag(), 2e-6);
      }
    }
  }
}

// Identity: a single far-field source with the beam steered at it comes out as mic0 delayed by
// one block. Noise band-limited to 20 kHz at -20 dBFS RMS; mag_threshold = 0 isolates the
// framing, alignment and masking path (the threshold, by design, attenuates bins quieter than
// -80 dBFS: with it the error of this signal is about -54 dB; see docs/results/beamform.md).
TEST(PhaseMask, SteeredSourceIsTheDelayedReferenceMic) {
  const auto a = aira3();
  const auto s = noise(48000 * 2, 2, 0.1);
  for (double theta : {0.0, 30.0, 137.0, -90.0, 180.0}) {
    const auto mics = trimmed(masa::test::far_field(a, s, theta), 48000 * 2);
    bf::Beamformer b;
    bf::BeamformerParams p;
    p.initial_doa_deg = theta;
    p.phase.mag_threshold = 0.0;
    b.configure(a, p);
    const auto o = run(b, mics);
    const double err = identity_error_db(o.target, mics[0]);
    std::printf("phase identity theta=%g: error %.1f dB, selected bins %d/1024\n", theta, err, b.last_selected_bins());
    EXPECT_GT(b.last_selected_bins(), 850);  // every bin up to 20 kHz
    EXPECT_LT(err, -60.0) << "theta " << theta;
  }
}

// Without window alignment (the reference code's framing) the mean magnitude of mics whose
// window sees a stretch of the source 22 samples later is off by about -47 dB.
TEST(PhaseMask, WindowAlignmentIsWhatMakesTheIdentityExact) {
  const auto a = aira3();
  const auto s = noise(48000 * 2, 2, 0.1);
  const auto mics = trimmed(masa::test::far_field(a, s, 180.0), 48000 * 2);
  double err[2];
  for (int align = 0; align < 2; ++align) {
    bf::Beamformer b;
    bf::BeamformerParams p;
    p.initial_doa_deg = 180.0;
    p.phase.mag_threshold = 0.0;
    p.align_windows = align == 1;
    b.configure(a, p);
    err[align] = identity_error_db(run(b, mics).target, mics[0]);
  }
  EXPECT_GT(err[0], -55.0);
  EXPECT_LT(err[1], -80.0);
}

// Two mics with the source broadside: both signals identical, the output is mic0 to float
// precision (no alignment or threshold involved).
TEST(PhaseMask, EqualArrivalIsExact) {
  masa::ArrayGeometry a;
  a.name = "pair";
  a.mics = {{0.0, 0.0, 0.0}, {0.0, -0.2, 0.0}};
  const auto s = noise(48000, 3, 0.1);
  const auto mics = trimmed(masa::test::far_field(a, s, 0.0), 48000);
  bf::Beamformer b;
  bf::BeamformerParams p;
  p.initial_doa_deg = 0.0;
  p.phase.mag_threshold = 0.0;
  b.configure(a, p);
  EXPECT_LT(identity_error_db(run(b, mics).target, mics[0]), -100.0);
}

TEST(PhaseMask, RejectsASourceFarFromTheSteering) {
  const auto a = aira3();
  const auto s = noise(48000, 4, 0.1, 300.0, 8000.0);
  const auto mics = trimmed(masa::test::far_field(a, s, 90.0), 48000);
  bf::Beamformer b;
  bf::BeamformerParams p;
  p.initial_doa_deg = 0.0;
  b.configure(a, p);
  const auto o = run(b, mics);
  // Attenuated by about mag_mult (-20 dB) on most of the band.
  EXPECT_LT(masa::test::rms(std::span(o.target).subspan(4096)) / masa::test::rms(std::span(mics[0]).subspan(4096)), 0.3);
  EXPECT_LT(b.last_selected_bins(), 200);
}

TEST(PhaseMaskMix, ComplementSumsBackToTheReference) {
  const auto a = aira3();
  const auto s1 = noise(48000, 5, 0.1), s2 = noise(48000, 6, 0.1);
  const Channels parts[2] = {trimmed(masa::test::far_field(a, s1, 0.0), 48000), trimmed(masa::test::far_field(a, s2, 90.0), 48000)};
  const auto mics = masa::test::mix(parts);
  bf::Beamformer b;
  bf::BeamformerParams p;
  p.interference = true;
  b.configure(a, p);
  const auto o = run(b, mics);
  std::vector<float> sum(o.target.size());
  for (size_t i = 0; i < sum.size(); ++i) sum[i] = o.target[i] + o.interference[i];
  EXPECT_LT(identity_error_db(sum, mics[0]), -100.0);
  // The target keeps less than the reference: the interferer's bins went to the interference.
  EXPECT_LT(masa::test::rms(o.target), 0.9 * masa::test::rms(mics[0]));
}

TEST(PhaseMaskMix, RejectedRuleHoldsOnlyRejectedReferenceBins) {
  const auto a = aira3();
  const auto s = noise(48000, 7, 0.1);
  const auto mics = trimmed(masa::test::far_field(a, s, 40.0), 48000);
  bf::Beamformer b;
  bf::BeamformerParams p;
  p.interference = true;
  p.interference_rule = bf::InterferenceRule::RejectedBins;
  p.initial_doa_deg = 40.0;
  p.phase.mag_threshold = 0.0;
  b.configure(a, p);
  const auto o = run(b, mics);
  // Steered at the only source: nearly every bin accepted, nearly nothing left as interference
  // (the DC bin and the empty 20-24 kHz bins are rejected).
  EXPECT_LT(masa::test::rms(std::span(o.interference).subspan(4096)), 3e-2 * masa::test::rms(mics[0]));
  p.initial_doa_deg = -140.0;
  b.configure(a, p);
  const auto r = run(b, mics);
  // Steered away: most bins rejected, the interference is most of the reference.
  EXPECT_GT(masa::test::rms(std::span(r.interference).subspan(4096)), 0.7 * masa::test::rms(mics[0]));
}

TEST(Mvdr, SteeredSourceIsTheDelayedReferenceMic) {
  const auto a = aira3();
  const auto s = noise(48000 * 2, 8, 0.1, 200.0, 5000.0);  // inside the 50-6000 Hz band, leakage included
  for (double theta : {0.0, 75.0, -120.0}) {
    const auto mics = trimmed(masa::test::far_field(a, s, theta), 48000 * 2);
    bf::Beamformer b;
    bf::BeamformerParams p;
    p.method = bf::Method::Mvdr;
    p.initial_doa_deg = theta;
    p.mvdr.mag_threshold = 0.0;
    b.configure(a, p);
    const double err = identity_error_db(run(b, mics).target, mics[0]);
    std::printf("mvdr identity theta=%g: error %.1f dB\n", theta, err);
    // Misses -60 dB where a mic hears the source later than mic0 (0°, 75°): that mic's shifted
    // window is cut where the samples are not there yet, and MVDR (≈ delay-and-sum for one
    // source) passes the cut part through; -120° has every arrival early: no cut.
    EXPECT_LT(err, theta == -120.0 ? -60.0 : -52.0) << "theta " << theta;
  }
}

TEST(Mvdr, NullsAnInterfererAwayFromTheSteering) {
  const auto a = aira3();
  const auto s1 = noise(48000 * 3, 9, 0.1, 200.0, 5000.0), s2 = noise(48000 * 3, 10, 0.1, 200.0, 5000.0);
  const Channels target = trimmed(masa::test::far_field(a, s1, 0.0), 48000 * 3);
  const Channels interf = trimmed(masa::test::far_field(a, s2, 90.0), 48000 * 3);
  const Channels parts[2] = {target, interf};
  const auto mics = masa::test::mix(parts);
  bf::Beamformer b;
  bf::BeamformerParams p;
  p.method = bf::Method::Mvdr;
  b.configure(a, p);
  const auto o = run(b, mics);
  const auto ref = delayed(target[0], 1024);
  const size_t skip = 48000;  // let the covariance fill
  const double in = masa::test::si_sdr_db(std::span(mics[0]).subspan(skip - 1024, o.target.size() - skip), std::span(target[0]).subspan(skip - 1024, o.target.size() - skip));
  const double out = masa::test::si_sdr_db(std::span(o.target).subspan(skip), std::span(ref).subspan(skip));
  std::printf("mvdr noise SI-SDR in %.1f out %.1f\n", in, out);
  EXPECT_GT(out - in, 10.0);
}

TEST(MvdrMix, InterferenceIsReferenceMinusTarget) {
  const auto a = aira3();
  const auto s1 = noise(48000, 11, 0.1), s2 = noise(48000, 12, 0.1);
  const Channels parts[2] = {trimmed(masa::test::far_field(a, s1, 0.0), 48000), trimmed(masa::test::far_field(a, s2, 90.0), 48000)};
  const auto mics = masa::test::mix(parts);
  bf::Beamformer b;
  bf::BeamformerParams p;
  p.method = bf::Method::Mvdr;
  p.interference = true;
  b.configure(a, p);
  const auto o = run(b, mics);
  std::vector<float> sum(o.target.size());
  for (size_t i = 0; i < sum.size(); ++i) sum[i] = o.target[i] + o.interference[i];
  EXPECT_LT(identity_error_db(sum, mics[0]), -100.0);
}

// 2 to 16 mics: a steered source passes (mean magnitude ≈ mic0), an off-steering one is cut.
TEST(Beamformer, ArraysOfTwoToSixteenMics) {
  for (int M : {2, 3, 4, 6, 8, 12, 16}) {
    const auto a = circle(M, 0.1);
    const auto s = noise(48000, 13, 0.1, 200.0, 5000.0);  // inside MVDR's band
    for (auto method : {bf::Method::PhaseMask, bf::Method::Mvdr}) {
      const auto mics = trimmed(masa::test::far_field(a, s, 20.0), 48000);
      bf::Beamformer b;
      bf::BeamformerParams p;
      p.method = method;
      p.initial_doa_deg = 20.0;
      p.phase.mag_threshold = 0.0;
      p.mvdr.mag_threshold = 0.0;
      b.configure(a, p);
      const double err = identity_error_db(run(b, mics).target, mics[0]);
      EXPECT_LT(err, -45.0) << M << " mics, method " << static_cast<int>(method);
    }
  }
}

TEST(Beamformer, ValidationNamesTheProblem) {
  bf::Beamformer b;
  bf::BeamformerParams p;
  masa::ArrayGeometry one;
  one.name = "one";
  one.mics = {{0, 0, 0}};
  try {
    b.configure(one, p);
    FAIL() << "one mic accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("one"));
  }
  const auto big = circle(17, 0.2);
  try {
    b.configure(big, p);
    FAIL() << "17 mics accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("17 mics; at most 16"));
  }
  p.phase.min_phase_deg = 0.0;
  EXPECT_THAT(bf::validate(p, aira3()).value_or(""), ::testing::HasSubstr("min_phase"));
  p = {};
  p.method = bf::Method::Mvdr;
  p.mvdr.freq_max = 30000.0;
  EXPECT_THAT(bf::validate(p, aira3()).value_or(""), ::testing::HasSubstr("freq_max"));
  p.mvdr = {};
  p.mvdr.cov_smooth = 1.0;
  EXPECT_THAT(bf::validate(p, aira3()).value_or(""), ::testing::HasSubstr("cov_smooth"));
}
