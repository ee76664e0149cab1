#include "masa/dsp/fir_decimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace masa::dsp {

void FirDecimator::configure(const FirDecimatorParams& p) {
  if (p.factor < 2) throw std::invalid_argument("decimator factor: at least 2");
  if (p.half_length < 1) throw std::invalid_argument("decimator half_length: at least 1");
  if (!(p.cutoff > 0.0 && p.cutoff <= 1.0)) throw std::invalid_argument("decimator cutoff: in (0, 1]");
  p_ = p;
  const int L = p.half_length;
  const double fc = p.cutoff / (2.0 * p.factor);  // cycles per input sample
  taps_.assign(static_cast<size_t>(2 * L + 1), 0.0f);
  double sum = 0.0;
  std::vector<double> h(taps_.size());
  for (int k = -L; k <= L; ++k) {
    const double x = 2.0 * fc * k;
    const double sinc = k == 0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
    // Blackman window: ~74 dB stop band, enough for a quality estimate's input.
    const double t = static_cast<double>(k + L) / (2.0 * L);
    const double w = 0.42 - 0.5 * std::cos(2.0 * std::numbers::pi * t) + 0.08 * std::cos(4.0 * std::numbers::pi * t);
    h[static_cast<size_t>(k + L)] = 2.0 * fc * sinc * w;
    sum += h[static_cast<size_t>(k + L)];
  }
  for (size_t i = 0; i < h.size(); ++i) taps_[i] = static_cast<float>(h[i] / sum);  // unit gain at 0 Hz
}

size_t FirDecimator::output_length(size_t n) const {
  const size_t m = static_cast<size_t>(p_.factor);
  return (n + m - 1) / m;
}

void FirDecimator::process(std::span<const float> in, std::span<float> out) const {
  const long L = p_.half_length, M = p_.factor, n_in = static_cast<long>(in.size());
  const long n_out = std::min(static_cast<long>(out.size()), static_cast<long>(output_length(in.size())));
  const float* h = taps_.data();  // symmetric: y[n] = Σ_j h[j]·x[M·n − L + j]
  const long taps = 2 * L + 1;
  for (long n = 0; n < n_out; ++n) {
    const long first = M * n - L;
    if (first >= 0 && first + taps <= n_in) {
      // Interior: one contiguous dot product, eight independent sums so it vectorizes.
      const float* x = in.data() + first;
      float acc[8] = {};
      long j = 0;
      for (; j + 8 <= taps; j += 8)
        for (int l = 0; l < 8; ++l) acc[l] += h[j + l] * x[j + l];
      float tail = 0.0f;
      for (; j < taps; ++j) tail += h[j] * x[j];
      out[static_cast<size_t>(n)] = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail;
      continue;
    }
    float acc = 0.0f;  // the edges: x is zero outside the buffer
    for (long j = std::max(0L, -first); j < taps && first + j < n_in; ++j) acc += h[j] * in[static_cast<size_t>(first + j)];
    out[static_cast<size_t>(n)] = acc;
  }
}

}  // namespace masa::dsp
