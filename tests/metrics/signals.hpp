#pragma once
// Deterministic test signals for the metric tests (no files, no python).
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace masa::metrics::test {

// Speech-like: syllables of harmonics under a slow envelope with pauses; seeded.
inline std::vector<double> speech_like(int fs, double seconds, uint32_t seed, double noise_floor = 1e-5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const size_t n = static_cast<size_t>(fs * seconds);
  std::vector<double> x(n, 0.0);
  size_t pos = static_cast<size_t>(0.1 * fs);
  while (pos + static_cast<size_t>(0.1 * fs) < n) {
    const size_t dur = std::min(n - pos, static_cast<size_t>((0.12 + 0.18 * u(rng)) * fs));
    const double f0 = 100 + 100 * u(rng);
    const double f1 = 400 + 500 * u(rng), f2 = 1000 + 1200 * u(rng);
    const double amp = 0.3 + 0.7 * u(rng);
    for (int h = 1; h < 30 && h * f0 < 0.45 * fs; ++h) {
      const double fh = h * f0;
      const double g = (std::exp(-0.5 * std::pow((fh - f1) / 150, 2)) + std::exp(-0.5 * std::pow((fh - f2) / 200, 2)) + 0.03) /
                       std::sqrt(h);
      const double ph = 2 * M_PI * u(rng);
      for (size_t i = 0; i < dur; ++i) {
        const double env = std::pow(std::sin(M_PI * static_cast<double>(i) / static_cast<double>(dur)), 2);
        x[pos + i] += amp * g * env * std::sin(2 * M_PI * fh * static_cast<double>(i) / fs + ph);
      }
    }
    pos += dur + static_cast<size_t>((0.03 + 0.2 * u(rng)) * fs);
  }
  // A recording's noise floor (-100 dB): without it the pauses are exact zeros and the
  // spectrum a set of lines, which no real reference has.
  if (noise_floor > 0) {
    std::normal_distribution<double> floor(0.0, noise_floor);
    for (double& v : x) v += floor(rng);
  }
  return x;
}

inline std::vector<double> white_noise(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> v(n);
  for (double& s : v) s = g(rng);
  return v;
}

inline double energy(const std::vector<double>& v) {
  double e = 0;
  for (double s : v) e += s * s;
  return e;
}

// s + noise scaled so that |s|^2 / |noise|^2 = 10^(snr/10) exactly.
inline std::vector<double> add_at_snr(const std::vector<double>& s, std::vector<double> noise, double snr_db) {
  const double g = std::sqrt(energy(s) / energy(noise) / std::pow(10.0, snr_db / 10.0));
  for (size_t i = 0; i < s.size(); ++i) noise[i] = s[i] + g * noise[i];
  return noise;
}

inline std::vector<double> delayed(const std::vector<double>& s, size_t d) {
  std::vector<double> y(s.size(), 0.0);
  for (size_t i = d; i < s.size(); ++i) y[i] = s[i - d];
  return y;
}

}  // namespace masa::metrics::test
