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

  SdrResult out;
  Eigen::MatrixXd G(L, L);
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) G(i, j) = r[static_cast<size_t>(std::abs(i - j))];
  // mir_eval solves G h = c by LU (LAPACK gesv). Where G is well conditioned the answer is the
  // least-squares optimum and LU is used here too. Where it is numerically singular (a
  // reference with a line spectrum or exact spectral zeros) an LU answer is rounding noise of
  // huge norm that scores below the optimum; it shows as a residual far above rounding level,
  // and then the minimum-norm least-squares solution is used (eigenvalues below 1e-13 of the
  // largest dropped).
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(G);
  Eigen::VectorXd h = lu.solve(c);
  const double residual = (G * h - c).norm() / std::max(c.norm(), std::numeric_limits<double>::min());
  if (!(residual < 1e-10) || !h.allFinite()) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G);
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const double floor = 1e-13 * lambda.cwiseAbs().maxCoeff();
    const Eigen::VectorXd proj = eig.eigenvectors().transpose() * c;
    Eigen::VectorXd coef = Eigen::VectorXd::Zero(L);
    for (int i = 0; i < L; ++i)
      if (lambda[i] > floor) coef[i] = proj[i] / lambda[i];
    h = eig.eigenvectors() * coef;
    out.solver = "eigen-pinv";
  }

  // s_target = h * s (full convolution, length n + L - 1).
  std::fill(fft.time(), fft.time() + nfft, 0.0);
  for (int k = 0; k < L; ++k) fft.time()[k] = h[k];
  fft.forward();
  for (size_t i = 0; i < bins; ++i) fft.freq()[i] *= S[i];
  fft.inverse();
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
