#pragma once
// Building blocks shared by the synthesizers: a portable seeded RNG, RBJ biquads, envelopes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace masa::urban::detail {

inline constexpr double kTwoPi = 6.283185307179586476925286766559;

// Draws built on mt19937_64's standardised output: std::*_distribution differ between
// standard libraries, and these must give the same sounds everywhere.
class Rng {
 public:
  explicit Rng(uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  int integer(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)) % (hi - lo + 1); }
  double normal() {  // Box-Muller
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937_64 g_;
};

// Second-order IIR section (RBJ cookbook forms), transposed direct form II.
class Biquad {
 public:
  static Biquad lowpass(double f, double q, double fs) { return make(0, f, q, fs); }
  static Biquad highpass(double f, double q, double fs) { return make(1, f, q, fs); }
  static Biquad bandpass(double f, double q, double fs) { return make(2, f, q, fs); }  // 0 dB at f
  float operator()(double x) {
    const double y = b0_ * x + z1_;
    z1_ = b1_ * x - a1_ * y + z2_;
    z2_ = b2_ * x - a2_ * y;
    return static_cast<float>(y);
  }
  void reset() { z1_ = z2_ = 0.0; }

 private:
  static Biquad make(int kind, double f, double q, double fs) {
    f = std::clamp(f, 1.0, 0.45 * fs);
    const double w = kTwoPi * f / fs, c = std::cos(w), alpha = std::sin(w) / (2.0 * q);
    Biquad b;
    double b0 = 0, b1 = 0, b2 = 0;
    if (kind == 0) {
      b0 = (1 - c) / 2, b1 = 1 - c, b2 = (1 - c) / 2;
    } else if (kind == 1) {
      b0 = (1 + c) / 2, b1 = -(1 + c), b2 = (1 + c) / 2;
    } else {
      b0 = alpha, b1 = 0, b2 = -alpha;
    }
    const double a0 = 1 + alpha;
    b.b0_ = b0 / a0, b.b1_ = b1 / a0, b.b2_ = b2 / a0, b.a1_ = -2 * c / a0, b.a2_ = (1 - alpha) / a0;
    return b;
  }
  double b0_ = 1, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0, z1_ = 0, z2_ = 0;
};

// One-pole low-pass smoother (for noise colouring and slow random wander).
class OnePole {
 public:
  OnePole(double cutoff_hz, double fs) : a_(std::exp(-kTwoPi * cutoff_hz / fs)) {}
  double operator()(double x) { return y_ = (1.0 - a_) * x + a_ * y_; }

 private:
  double a_;
  double y_ = 0.0;
};

// Gain of a note at time t (s) into it: raised-cosine attack and release around [0, length].
inline double note_envelope(double t, double length, double attack, double release) {
  if (t < 0.0 || t > length + release) return 0.0;
  double g = 1.0;
  if (t < attack) g = 0.5 - 0.5 * std::cos(M_PI * t / attack);
  if (t > length) g *= 0.5 + 0.5 * std::cos(M_PI * (t - length) / release);
  return g;
}

// Sorted, merged, clipped to [0, duration].
inline std::vector<std::pair<double, double>> tidy(std::vector<std::pair<double, double>> v, double duration) {
  std::sort(v.begin(), v.end());
  std::vector<std::pair<double, double>> out;
  for (auto [a, b] : v) {
    a = std::max(a, 0.0);
    b = std::min(b, duration);
    if (b <= a) continue;
    if (!out.empty() && a <= out.back().second) {
      out.back().second = std::max(out.back().second, b);
    } else {
      out.emplace_back(a, b);
    }
  }
  return out;
}

}  // namespace masa::urban::detail
