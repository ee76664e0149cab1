#pragma once
// Helpers shared by the simulator tests: GCC-PHAT with sub-sample peak search, and text checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <span>
#include <string>
#include <vector>

#include "masa/dsp/real_fft.hpp"

#define EXPECT_THAT_TEXT(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "'" << (text) << "' lacks '" << (part) << "'"

namespace masa::sim::testing {

// Delay of b relative to a (positive when b arrives later), in samples, by GCC-PHAT over the
// whole signals with the cross-spectrum zero-padded `upsample` times for a fine peak search.
inline double gcc_phat_delay(std::span<const float> a, std::span<const float> b, int upsample = 32,
                             double max_lag = 64.0) {
  const size_t n0 = std::min(a.size(), b.size());
  size_t n = 1;
  while (n < 2 * n0) n <<= 1;
  masa::dsp::RealFftDouble ta(n), tb(n);
  std::fill(ta.time(), ta.time() + n, 0.0);
  std::fill(tb.time(), tb.time() + n, 0.0);
  std::copy(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n0), ta.time());
  std::copy(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n0), tb.time());
  ta.forward();
  tb.forward();
  const std::complex<double>* fa = ta.freq();
  const std::complex<double>* fb = tb.freq();
  const size_t nu = n * static_cast<size_t>(upsample);
  masa::dsp::RealFftDouble up(nu);
  std::complex<double>* cross = up.freq();
  std::fill(cross, cross + up.bins(), std::complex<double>(0.0));
  for (size_t k = 0; k < ta.bins(); ++k) {
    const std::complex<double> c = fb[k] * std::conj(fa[k]);
    const double mag = std::abs(c);
    cross[k] = mag > 1e-20 ? c / mag : 0.0;
  }
  cross[n / 2] *= 0.5;  // the old Nyquist bin is split between +/- frequencies
  up.inverse();
  const double* r = up.time();
  const long lim = static_cast<long>(max_lag * upsample);
  double best = -1e300;
  long arg = 0;
  for (long l = -lim; l <= lim; ++l) {
    const double v = r[static_cast<size_t>((l + static_cast<long>(nu)) % static_cast<long>(nu))];
    if (v > best) {
      best = v;
      arg = l;
    }
  }
  // Parabolic refinement on the fine grid.
  auto at = [&](long l) { return r[static_cast<size_t>((l + static_cast<long>(nu)) % static_cast<long>(nu))]; };
  const double y0 = at(arg - 1), y1 = at(arg), y2 = at(arg + 1);
  const double den = y0 - 2 * y1 + y2;
  const double off = den != 0 ? 0.5 * (y0 - y2) / den : 0.0;
  return (static_cast<double>(arg) + off) / upsample;
}

}  // namespace masa::sim::testing

#include "masa/runtime/array_config.hpp"
#include "masa/sim/scene.hpp"

namespace masa::sim::testing {

inline ArrayGeometry aira3() { return rt::load_array("aira3", MASA_SOURCE_DIR); }

// A scene with the aira3 array in a 6 x 5 x 3 m room, no sources yet.
inline SceneSpec base_scene(double duration_s = 2.0) {
  SceneSpec s;
  s.name = "test";
  s.seed = 7;
  s.duration_s = duration_s;
  s.array = aira3();
  s.array_position = {2.9, 2.4, 1.3};
  s.room.size = {6.0, 5.0, 3.0};
  s.room.anechoic = true;
  return s;
}

inline SourceSpec noise_source(const std::string& id, double azimuth, double distance,
                               const std::string& cls = "white_noise") {
  SourceSpec src;
  src.id = id;
  src.cls = cls;
  src.azimuth = {{0.0, azimuth}};
  src.distance = distance;
  return src;
}

// Channel c of an interleaved mixture.
inline std::vector<float> channel(const RenderedScene& r, int c) {
  std::vector<float> x(r.frames);
  for (size_t i = 0; i < r.frames; ++i) x[i] = r.mixture[i * static_cast<size_t>(r.channels) + static_cast<size_t>(c)];
  return x;
}

}  // namespace masa::sim::testing
