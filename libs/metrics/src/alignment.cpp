#include "masa/metrics/alignment.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "fft_plan.hpp"

namespace masa::metrics {

int64_t estimate_delay(std::span<const float> reference, std::span<const float> estimate, int64_t max_delay) {
  if (reference.empty() || estimate.empty()) throw std::invalid_argument("estimate_delay: empty signal");
  if (max_delay < 0) throw std::invalid_argument("estimate_delay: negative max_delay");
  size_t nfft = 1;
  while (nfft < reference.size() + estimate.size()) nfft *= 2;
  detail::RealFft fft(nfft);
  const size_t bins = nfft / 2 + 1;
  std::fill(fft.time(), fft.time() + nfft, 0.0);
  std::copy(reference.begin(), reference.end(), fft.time());
  fft.forward();
  std::vector<std::complex<double>> r(fft.freq(), fft.freq() + bins);
  std::fill(fft.time(), fft.time() + nfft, 0.0);
  std::copy(estimate.begin(), estimate.end(), fft.time());
  fft.forward();
  // conj(R)·E is the transform of c[d] = Σ_n r[n] e[n + d] (circular; nfft ≥ both lengths).
  for (size_t i = 0; i < bins; ++i) fft.freq()[i] = std::conj(r[i]) * fft.freq()[i];
  fft.inverse();
  const int64_t last = std::min<int64_t>(max_delay, static_cast<int64_t>(estimate.size()) - 1);
  int64_t best = 0;
  double best_value = 0.0;
  for (int64_t d = 0; d <= last; ++d) {
    const double v = fft.time()[d];
    if (v > best_value) {
      best_value = v;
      best = d;
    }
  }
  return best;
}

}  // namespace masa::metrics
