// FirDecimator: unit gain in the pass band, the stop band rejected, no delay, edges, refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "masa/dsp/fir_decimator.hpp"

using masa::dsp::FirDecimator;

namespace {

std::vector<float> tone(double hz, size_t n, double rate = 48000.0) {
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<float>(std::sin(2.0 * std::numbers::pi * hz * static_cast<double>(i) / rate));
  return x;
}

double rms(const std::vector<float>& y, size_t from, size_t to) {
  double s = 0;
  for (size_t i = from; i < to; ++i) s += static_cast<double>(y[i]) * y[i];
  return std::sqrt(s / static_cast<double>(to - from));
}

}  // namespace

TEST(FirDecimator, KeepsThePassBandAlignedAndRejectsTheStopBand) {
  FirDecimator d;
  d.configure({.factor = 3, .half_length = 48, .cutoff = 0.45});
  EXPECT_EQ(d.taps().size(), 97u);
  EXPECT_EQ(d.output_length(48001), 16001u);
  const auto x = tone(1000.0, 48000);
  std::vector<float> y(d.output_length(x.size()));
  d.process(x, y);
  // No delay: y[n] follows x[3n] (away from the edges).
  double worst = 0;
  for (size_t n = 100; n + 100 < y.size(); ++n) worst = std::max(worst, std::abs(static_cast<double>(y[n]) - x[3 * n]));
  EXPECT_LT(worst, 2e-3);
  // 10 kHz is above the 16-kHz output's Nyquist frequency: gone (better than 60 dB).
  const auto hi = tone(10000.0, 48000);
  d.process(hi, y);
  EXPECT_LT(20.0 * std::log10(rms(y, 100, y.size() - 100) / (1.0 / std::sqrt(2.0))), -60.0);
  // A constant stays itself, up to the edges where the signal is zero outside.
  std::vector<float> one(3000, 1.0f), out(d.output_length(3000));
  d.process(one, out);
  EXPECT_NEAR(out[500], 1.0f, 1e-5);
  EXPECT_NEAR(out[0], 0.5f, 0.1f);  // about half the kernel is outside
}

TEST(FirDecimator, BadParametersAreRefusedByName) {
  FirDecimator d;
  EXPECT_THROW(d.configure({.factor = 1}), std::invalid_argument);
  try {
    d.configure({.factor = 3, .half_length = 0});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "decimator half_length: at least 1");
  }
  EXPECT_THROW(d.configure({.factor = 3, .half_length = 8, .cutoff = 1.5}), std::invalid_argument);
}
