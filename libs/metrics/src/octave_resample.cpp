#include "masa/metrics/octave_resample.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "masa/core/target_clones.hpp"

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

namespace {

// The hot loop: 300 000 dot products of ~117 taps for 30 s at 16 kHz. Cloned for AVX2/FMA
// (picked at load time) because the default x86-64 target only has 2-wide SSE2; one call per
// block so the dot product inlines.
MASA_TARGET_CLONES("arch=haswell", "default") void resample_block(const double* branch, int taps, int p, int q, int half,
                                                                              long long first0, const double* buf, double* out,
                                                                              size_t m0, size_t m1) {
  for (size_t m = m0; m < m1; ++m) {
    const long long i = static_cast<long long>(m) * q + half;  // index into the full convolution
    const double* h = branch + (i % p) * taps;
    const double* x = buf + (i / p - taps + 1 - first0);      // oldest input sample used
    double acc = 0.0;
#pragma omp simd reduction(+ : acc)
    for (int k = 0; k < taps; ++k) acc += h[k] * x[k];
    out[m] = acc;
  }
}

// y[m] = sum_j x[j] * p h[m q + L - j p]: each output is one contiguous dot product of a
// reversed polyphase branch with the input. The input is copied (as double, zero outside the
// signal) block by block into a small buffer, so no signal-sized temporary is touched.
template <class T>
std::vector<double> resample_impl(std::span<const T> x, int p, int q) {
  if (p < 1 || q < 1) throw std::invalid_argument("octave_resample: p and q must be >= 1");
  const int g = std::gcd(p, q);
  p /= g;
  q /= g;
  const long long n = static_cast<long long>(x.size());
  if (p == 1 && q == 1) return {x.begin(), x.end()};
  const std::vector<double> h = octave_resample_filter(p, q);
  const int len = static_cast<int>(h.size());
  const int half = (len - 1) / 2;
  const int taps = (len + p - 1) / p;  // longest branch; shorter ones are zero-led
  std::vector<double> branch(static_cast<size_t>(p) * static_cast<size_t>(taps), 0.0);
  for (int r = 0; r < p; ++r)
    for (int k = 0; r + p * k < len; ++k)
      branch[static_cast<size_t>(r * taps + (taps - 1 - k))] = p * h[static_cast<size_t>(r + p * k)];
  const size_t out_len = (static_cast<size_t>(n) * static_cast<size_t>(p) + static_cast<size_t>(q) - 1) / static_cast<size_t>(q);
  std::vector<double> y(out_len);
  constexpr size_t kBlock = 2048;  // outputs per block
  std::vector<double> buf;
  for (size_t m0 = 0; m0 < out_len; m0 += kBlock) {
    const size_t m1 = std::min(out_len, m0 + kBlock);
    const long long first0 = (static_cast<long long>(m0) * q + half) / p - taps + 1;
    const long long last = (static_cast<long long>(m1 - 1) * q + half) / p;
    buf.resize(static_cast<size_t>(last - first0 + 1));
    for (long long j = first0; j <= last; ++j)
      buf[static_cast<size_t>(j - first0)] = (j >= 0 && j < n) ? static_cast<double>(x[static_cast<size_t>(j)]) : 0.0;
    resample_block(branch.data(), taps, p, q, half, first0, buf.data(), y.data(), m0, m1);
  }
  return y;
}

}  // namespace

std::vector<double> octave_resample(std::span<const double> x, int p, int q) { return resample_impl(x, p, q); }
std::vector<double> octave_resample(std::span<const float> x, int p, int q) { return resample_impl(x, p, q); }

}  // namespace masa::metrics
