#include "masa/metrics/bss_eval.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fft_plan.hpp"

namespace masa::metrics {

namespace {

size_t next_pow2(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

SdrResult compute(const std::vector<double>& s, const std::vector<double>& y, int L) {
  const size_t n = s.size();
  if (y.size() != n)
    throw MetricError("SDR: the signals differ in length (" + std::to_string(n) + " and " + std::to_string(y.size()) + " samples)");
  if (L < 1) throw MetricError("SDR: the filter length must be >= 1, got " + std::to_string(L));
  if (n == 0) throw MetricError("SDR: the signals are empty");
  bool s_zero = true, y_zero = true;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s[i]) || !std::isfinite(y[i])) throw MetricError("SDR: sample " + std::to_string(i) + " is not finite");
    s_zero = s_zero && s[i] == 0.0;
    y_zero = y_zero && y[i] == 0.0;
  }
  if (s_zero) throw MetricError("SDR: the reference is all zero");
  if (y_zero) throw MetricError("SDR: the estimate is all zero");

  const size_t padded = n + static_cast<size_t>(L) - 1;
  const size_t nfft = next_pow2(padded);
  const size_t bins = nfft / 2 + 1;
  detail::RealFft fft(nfft);
  auto transform = [&](const std::vector<double>& v) {
    std::fill(fft.time(), fft.time() + nfft, 0.0);
    std::copy(v.begin(), v.end(), fft.time());
    fft.forward();
    return std::vector<std::complex<double>>(fft.freq(), fft.freq() + bins);
  };
  const std::vector<std::complex<double>> S = transform(s);
  const std::vector<std::complex<double>> Yf = transform(y);
  const double scale = 1.0 / static_cast<double>(nfft);

  // r[k] = sum_t s[t] s[t+k]: inverse of |S|^2, first L lags (linear thanks to the padding).
  for (size_t i = 0; i < bins; ++i) fft.freq()[i] = std::norm(S[i]);
  fft.inverse();
  std::vector<double> r(static_cast<size_t>(L));
  for (int k = 0; k < L; ++k) r[static_cast<size_t>(k)] = fft.time()[k] * scale;
  // c[k] = sum_t s[t] y[t+k]: inverse of conj(S) Y.
  for (size_t i = 0; i < bins; ++i) fft.freq()[i] = std::conj(S[i]) * Yf[i];
  fft.inverse();
  Eigen::VectorXd c(L);
  for (int k = 0; k < L; ++k) c[k] = fft.time()[k] * scale;

  Eigen::MatrixXd G(L, L);
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) G(i, j) = r[static_cast<size_t>(std::abs(i - j))];
  // A general LU solve as mir_eval does (LAPACK gesv); least squares when a pivot is exactly 0.
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(G);
  bool singular = false;
  for (int i = 0; i < L; ++i) singular = singular || lu.matrixLU()(i, i) == 0.0;
  const Eigen::VectorXd h = singular ? Eigen::VectorXd(G.completeOrthogonalDecomposition().solve(c)) : Eigen::VectorXd(lu.solve(c));

  // s_target = h * s (full convolution, length n + L - 1).
  std::fill(fft.time(), fft.time() + nfft, 0.0);
  for (int k = 0; k < L; ++k) fft.time()[k] = h[k];
  fft.forward();
  for (size_t i = 0; i < bins; ++i) fft.freq()[i] *= S[i];
  fft.inverse();
  SdrResult out;
  for (size_t t = 0; t < padded; ++t) {
    const double target = fft.time()[t] * scale;
    const double e = (t < n ? y[t] : 0.0) - target;
    out.target_energy += target * target;
    out.error_energy += e * e;
  }
  out.sdr_db = out.error_energy > 0.0 ? 10.0 * std::log10(out.target_energy / out.error_energy)
                                      : std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace

SdrResult bss_eval_sdr(std::span<const float> reference, std::span<const float> estimate, int filter_length) {
  return compute(std::vector<double>(reference.begin(), reference.end()), std::vector<double>(estimate.begin(), estimate.end()),
                 filter_length);
}

SdrResult bss_eval_sdr(std::span<const double> reference, std::span<const double> estimate, int filter_length) {
  return compute(std::vector<double>(reference.begin(), reference.end()), std::vector<double>(estimate.begin(), estimate.end()),
                 filter_length);
}

}  // namespace masa::metrics
