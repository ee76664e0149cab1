#include <gtest/gtest.h>

#include <cmath>

#include "far_field.hpp"
#include "masa/localization/spectra_to_gcc.hpp"

using namespace masa;
using namespace masa::localization;

namespace {
struct Fixture {
  ArrayGeometry g = test::aira3();
  GccPhat gcc;
  Fixture() { gcc.configure({}, 3, geometry_to_pairs(g, 48000.0)); }
  // The frame is the block at `start` and the three before it.
  void run(const std::vector<std::vector<float>>& x, size_t start) {
    for (size_t s : {start - 3072, start - 2048, start - 1024, start}) {
      const float* ptrs[3] = {x[0].data() + s, x[1].data() + s, x[2].data() + s};
      gcc.analyse_spectra(ptrs, 1024);
    }
    gcc.spectra_to_lags();
  }
};
}  // namespace

TEST(GccPhat, SubSampleLagOfWhiteNoiseAtEveryAzimuth) {
  Fixture f;
  const auto src = test::white_noise(0.2, 0.1, 7);
  for (double az = -180.0; az < 180.0; az += 15.0) {
    const auto x = test::far_field(f.g, src, az);
    f.run(x, 4096);
    for (size_t p = 0; p < 3; ++p) {
      const auto& pair = f.gcc.pairs()[p];
      const double expect = azimuth_to_lag(pair, az, 48000.0, 343.0);
      EXPECT_NEAR(f.gcc.lags()[p].lag, expect, 0.15) << "az " << az << " pair " << p;
      EXPECT_GT(f.gcc.lags()[p].peak, 0.8);
    }
  }
}

TEST(GccPhat, SearchIsSymmetricAndReachesBothEndFires) {
  Fixture f;
  const auto src = test::white_noise(0.2, 0.1, 8);
  const auto& p0 = f.gcc.pairs()[0];  // baseline along -y: end-fire at -90° and +90°
  for (double az : {p0.baseline_deg, p0.baseline_deg + 180.0}) {
    f.run(test::far_field(f.g, src, az), 4096);
    EXPECT_NEAR(std::abs(f.gcc.lags()[0].lag), p0.max_lag, 0.3) << az;
  }
  f.run(test::far_field(f.g, src, p0.baseline_deg), 4096);
  const double a = f.gcc.lags()[0].lag;
  f.run(test::far_field(f.g, src, p0.baseline_deg + 180.0), 4096);
  EXPECT_NEAR(a, -f.gcc.lags()[0].lag, 0.2);
}

TEST(GccPhat, BandAndMask) {
  Fixture f;
  EXPECT_NEAR(f.gcc.bin_hz(), 11.71875, 1e-9);
  EXPECT_GE(f.gcc.band_first_bin() * f.gcc.bin_hz(), 500.0);
  EXPECT_LE(f.gcc.band_last_bin() * f.gcc.bin_hz(), 8000.0);
  const int all = f.gcc.active_bins();
  const float freqs[] = {2000.0f};
  EXPECT_EQ(f.gcc.set_mask(freqs, 2), 0);
  EXPECT_EQ(f.gcc.active_bins(), all - 8);  // 2000 Hz ± 46.9 Hz: 11.7 Hz bins 167 … 174 (166.7 … 174.7)
  const float bad[] = {NAN, -3.0f, 30000.0f, INFINITY, 1500.0f};
  EXPECT_EQ(f.gcc.set_mask(bad, 2), 4);
  EXPECT_LT(f.gcc.active_bins(), all);
  const float outside[] = {300.0f, 9000.0f};
  EXPECT_EQ(f.gcc.set_mask(outside, 2), 0);
  EXPECT_EQ(f.gcc.active_bins(), all);  // notches outside the band change nothing
  f.gcc.clear_mask();
  EXPECT_EQ(f.gcc.active_bins(), all);
}

TEST(GccPhat, MaskingATonalInterfererRestoresTheSourceLag) {
  Fixture f;
  const ArrayGeometry& g = f.g;
  const std::vector<double> horn = {999, 1229, 1485, 1630, 2005, 2478, 2844, 2985, 3257, 3486, 3670, 3976};
  std::vector<std::vector<float>> x;
  test::add_far_field(x, g, test::white_noise(0.2, 0.02, 3), [](double) { return 30.0; });
  test::add_far_field(x, g, test::tone_complex(0.2, horn, 0.3), [](double) { return -100.0; });
  const auto& p = f.gcc.pairs()[1];
  f.run(x, 4096);
  const double horn_lag = azimuth_to_lag(p, -100.0, 48000.0, 343.0);
  const int hl = static_cast<int>(std::lround(horn_lag));
  const double horn_peak = std::max(f.gcc.correlation(1, hl), std::max(f.gcc.correlation(1, hl - 1), f.gcc.correlation(1, hl + 1)));
  EXPECT_GT(horn_peak, 0.1);  // the tones' bins vote for the horn (96 of the band's 640 bins)
  std::vector<float> freqs(horn.begin(), horn.end());
  f.gcc.set_mask(freqs, 2);
  f.run(x, 4096);
  EXPECT_NEAR(f.gcc.lags()[1].lag, azimuth_to_lag(p, 30.0, 48000.0, 343.0), 0.3);
}

TEST(GccPhat, BandPowerFollowsTheSignal) {
  Fixture f;
  f.run(test::far_field(f.g, test::white_noise(0.2, 0.1, 1), 0.0), 4096);
  const double p1 = f.gcc.band_power();
  // White noise: the 0.5–8 kHz band holds about 7.5/24 of the power.
  EXPECT_NEAR(p1 / (0.1 * 0.1), 7.5 / 24.0, 0.03);
  f.run(test::far_field(f.g, test::white_noise(0.2, 0.01, 1), 0.0), 4096);
  EXPECT_NEAR(10 * std::log10(p1 / f.gcc.band_power()), 20.0, 0.5);
}

// PHAT-β: the same lags for a clean source, the peak still normalised (1 when every bin agrees),
// and β outside [0, 1] refused.
TEST(GccPhat, PhatBetaKeepsTheLagsAndTheNormalisedPeak) {
  const ArrayGeometry g = test::aira3();
  const auto src = test::white_noise(0.2, 0.1, 9);
  for (double beta : {0.0, 0.5, 0.8}) {
    GccParams p;
    p.phat_beta = beta;
    GccPhat gcc;
    gcc.configure(p, 3, geometry_to_pairs(g, 48000.0));
    const auto x = test::far_field(g, src, 35.0);
    for (size_t s : {size_t{1024}, size_t{2048}, size_t{3072}, size_t{4096}}) {
      const float* ptrs[3] = {x[0].data() + s, x[1].data() + s, x[2].data() + s};
      gcc.analyse_spectra(ptrs, 1024);
    }
    gcc.spectra_to_lags();
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(gcc.lags()[k].lag, azimuth_to_lag(gcc.pairs()[k], 35.0, 48000.0, 343.0), 0.15) << "beta " << beta;
      EXPECT_GT(gcc.lags()[k].peak, 0.8) << "beta " << beta;
      EXPECT_LE(gcc.lags()[k].peak, 1.0 + 1e-6) << "beta " << beta;
    }
  }
  GccParams bad;
  bad.phat_beta = 1.5;
  GccPhat gcc;
  EXPECT_THROW(gcc.configure(bad, 3, geometry_to_pairs(g, 48000.0)), std::invalid_argument);
}
