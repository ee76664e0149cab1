#pragma once
// Helpers shared by the simulator tests: GCC-PHAT with sub-sample peak search, and text checks.
#include <gtest/gtest.h>

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <span>
#include <string>
#include <vector>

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
  std::vector<double> ta(n, 0.0), tb(n, 0.0);
  std::copy(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n0), ta.begin());
  std::copy(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n0), tb.begin());
  std::vector<std::complex<double>> fa(n / 2 + 1), fb(n / 2 + 1);
  fftw_plan pa =
      fftw_plan_dft_r2c_1d(static_cast<int>(n), ta.data(), reinterpret_cast<fftw_complex*>(fa.data()), FFTW_ESTIMATE);
  fftw_plan pb =
      fftw_plan_dft_r2c_1d(static_cast<int>(n), tb.data(), reinterpret_cast<fftw_complex*>(fb.data()), FFTW_ESTIMATE);
  fftw_execute(pa);
  fftw_execute(pb);
  fftw_destroy_plan(pa);
  fftw_destroy_plan(pb);
  const size_t nu = n * static_cast<size_t>(upsample);
  std::vector<std::complex<double>> cross(nu / 2 + 1, 0.0);
  for (size_t k = 0; k < fa.size(); ++k) {
    const std::complex<double> c = fb[k] * std::conj(fa[k]);
    const double mag = std::abs(c);
    cross[k] = mag > 1e-20 ? c / mag : 0.0;
  }
  cross[n / 2] *= 0.5;  // the old Nyquist bin is split between +/- frequencies
  std::vector<double> r(nu);
  fftw_plan pi = fftw_plan_dft_c2r_1d(static_cast<int>(nu), reinterpret_cast<fftw_complex*>(cross.data()), r.data(),
                                      FFTW_ESTIMATE);
  fftw_execute(pi);
  fftw_destroy_plan(pi);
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
