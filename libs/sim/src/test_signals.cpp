#include "masa/sim/test_signals.hpp"

#include <algorithm>
#include <cmath>

namespace masa::sim {

std::vector<float> chirp_train(size_t n, int fs) {
  constexpr double kPi = 3.14159265358979323846;
  const double f0 = 100.0, f1 = 10000.0, period = 1.0;
  const double k = std::log(f1 / f0) / period;
  const size_t per = static_cast<size_t>(period * fs);
  const size_t fade = static_cast<size_t>(0.01 * fs);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) {
    const size_t j = i % per;
    const double t = static_cast<double>(j) / fs;
    const double phase = 2.0 * kPi * f0 * (std::exp(k * t) - 1.0) / k;
    double g = 0.5;
    if (j < fade) g *= 0.5 - 0.5 * std::cos(kPi * static_cast<double>(j) / fade);
    if (per - j <= fade) g *= 0.5 - 0.5 * std::cos(kPi * static_cast<double>(per - j) / fade);
    x[i] = static_cast<float>(g * std::sin(phase));
  }
  return x;
}

std::vector<float> tone(size_t n, int fs, double f) {
  constexpr double kPi = 3.14159265358979323846;
  const size_t fade = std::min(n / 2, static_cast<size_t>(0.01 * fs));
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) {
    double g = 0.5;
    if (i < fade) g *= 0.5 - 0.5 * std::cos(kPi * static_cast<double>(i) / fade);
    if (n - i <= fade) g *= 0.5 - 0.5 * std::cos(kPi * static_cast<double>(n - i) / fade);
    x[i] = static_cast<float>(g * std::sin(2.0 * kPi * f * static_cast<double>(i) / fs));
  }
  return x;
}

}  // namespace masa::sim
