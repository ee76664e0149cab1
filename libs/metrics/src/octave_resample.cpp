#include "masa/metrics/octave_resample.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace masa::metrics {

namespace {

// Zeroth-order modified Bessel function of the first kind (power series; converges fast for
// the beta used here).
double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  const double q = x * x / 4.0;
  for (int k = 1; k < 200; ++k) {
    term *= q / (static_cast<double>(k) * static_cast<double>(k));
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return sum;
}

double sinc(double x) {
  if (x == 0.0) return 1.0;
  const double px = M_PI * x;
  return std::sin(px) / px;
}

}  // namespace

std::vector<double> octave_resample_filter(int p, int q) {
  if (p < 1 || q < 1) throw std::invalid_argument("octave_resample_filter: p and q must be >= 1");
  const int g = std::gcd(p, q);
  p /= g;
  q /= g;
  constexpr double kRejectionDb = 60.0;
  const double fc = 1.0 / (2.0 * std::max(p, q));
  const double roll_off = fc / 10.0;
  const int half = static_cast<int>(std::ceil((kRejectionDb - 8.0) / (28.714 * roll_off)));
  const double beta = 0.1102 * (kRejectionDb - 8.7);
  const int len = 2 * half + 1;
  std::vector<double> h(static_cast<size_t>(len));
  const double i0b = bessel_i0(beta);
  for (int i = 0; i < len; ++i) {
    const double t = i - half;
    // numpy.kaiser(M, beta): I0(beta * sqrt(1 - (2n/(M-1) - 1)^2)) / I0(beta)
    const double r = 2.0 * i / (len - 1) - 1.0;
    const double w = bessel_i0(beta * std::sqrt(std::max(0.0, 1.0 - r * r))) / i0b;
    h[static_cast<size_t>(i)] = w * 2.0 * p * fc * sinc(2.0 * fc * t);
  }
  const double sum = std::accumulate(h.begin(), h.end(), 0.0);
  for (double& v : h) v /= sum;
  return h;
}

std::vector<double> octave_resample(std::span<const double> x, int p, int q) {
  if (p < 1 || q < 1) throw std::invalid_argument("octave_resample: p and q must be >= 1");
  const int g = std::gcd(p, q);
  p /= g;
  q /= g;
  const size_t n = x.size();
  if (p == 1 && q == 1) return {x.begin(), x.end()};
  const std::vector<double> h = octave_resample_filter(p, q);
  const int len = static_cast<int>(h.size());
  const int half = (len - 1) / 2;
  // Phase r of the zero-stuffed input uses taps p*h[r + p k]; stored reversed so that every
  // output is one contiguous dot product with the (zero-padded) input.
  const int taps = (len + p - 1) / p;  // longest phase
  std::vector<double> phase(static_cast<size_t>(p) * static_cast<size_t>(taps), 0.0);
  for (int r = 0; r < p; ++r)
    for (int k = 0; r + p * k < len; ++k)
      phase[static_cast<size_t>(r * taps + (taps - 1 - k))] = p * h[static_cast<size_t>(r + p * k)];
  // x padded with `taps` zeros each side: xp[j + taps] = x[j].
  std::vector<double> xp(n + 2 * static_cast<size_t>(taps), 0.0);
  std::copy(x.begin(), x.end(), xp.begin() + taps);
  const size_t out_len = (n * static_cast<size_t>(p) + static_cast<size_t>(q) - 1) / static_cast<size_t>(q);
  std::vector<double> y(out_len);
  for (size_t m = 0; m < out_len; ++m) {
    const long long i = static_cast<long long>(m) * q + half;  // index into the full convolution
    const long long j0 = i / p;                                 // newest input sample used
    const int r = static_cast<int>(i % p);
    // Inputs j0 - taps + 1 … j0 (some may be padding or beyond the signal: zero there).
    long long first = j0 - taps + 1 + taps;  // in xp
    const Eigen::Map<const Eigen::VectorXd> hv(phase.data() + static_cast<size_t>(r * taps), taps);
    if (first + taps <= static_cast<long long>(xp.size())) {
      const Eigen::Map<const Eigen::VectorXd> xv(xp.data() + first, taps);
      y[m] = hv.dot(xv);
    } else {
      double acc = 0.0;
      for (int k = 0; k < taps; ++k) {
        const long long idx = first + k;
        if (idx < static_cast<long long>(xp.size())) acc += phase[static_cast<size_t>(r * taps + k)] * xp[static_cast<size_t>(idx)];
      }
      y[m] = acc;
    }
  }
  return y;
}

}  // namespace masa::metrics
