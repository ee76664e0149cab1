#include "masa/beamforming/mvdr.hpp"

#include <algorithm>
#include <cmath>

namespace masa::beamforming {

std::optional<std::string> validate(const MvdrParams& p, double sample_rate) {
  if (!(p.cov_smooth >= 0.0 && p.cov_smooth < 1.0)) return "cov_smooth must be in [0, 1)";
  if (!(p.diag_loading > 0.0 && std::isfinite(p.diag_loading))) return "diag_loading must be > 0";
  if (!(p.freq_min >= 0.0 && p.freq_max > p.freq_min && p.freq_max <= sample_rate / 2)) {
    return "freq_min/freq_max must satisfy 0 <= freq_min < freq_max <= " + std::to_string(sample_rate / 2) + " Hz";
  }
  if (!(p.mag_threshold >= 0.0 && std::isfinite(p.mag_threshold))) return "mag_threshold must be finite and >= 0";
  if (!(p.reject_gain >= 0.0 && p.reject_gain <= 1.0)) return "reject_gain must be in [0, 1]";
  return std::nullopt;
}

void MvdrBeamformer::configure(int mics, int fft_size, double sample_rate, const MvdrParams& params) {
  mics_ = mics;
  fft_size_ = fft_size;
  bins_ = fft_size / 2 + 1;
  params_ = params;
  const double df = sample_rate / fft_size;
  kmin_ = std::max(1, static_cast<int>(std::ceil(params.freq_min / df)));
  kmax_ = std::min(bins_ - 1, static_cast<int>(std::floor(params.freq_max / df)));
  const size_t band = kmax_ >= kmin_ ? static_cast<size_t>(kmax_ - kmin_ + 1) : 0;
  const size_t mm = static_cast<size_t>(mics) * static_cast<size_t>(mics);
  cov_.assign(band * mm, {});
  work_.assign(mm + 3 * static_cast<size_t>(mics), {});
  reset();
}

void MvdrBeamformer::reset() {
  std::fill(cov_.begin(), cov_.end(), std::complex<double>{});
  factor_failures_ = 0;
}

int MvdrBeamformer::process(std::span<const std::complex<float>> spectra, const SteeringTable& steering,
                            std::span<std::complex<float>> target) {
  const int M = mics_;
  const size_t B = static_cast<size_t>(bins_);
  const size_t mm = static_cast<size_t>(M) * static_cast<size_t>(M);
  const double alpha = params_.cov_smooth;
  const double beta = 1.0 - alpha;
  const double threshold = params_.mag_threshold * fft_size_;
  const float reject = static_cast<float>(params_.reject_gain);
  std::complex<double>* L = work_.data();  // Cholesky factor (lower), row-major
  std::complex<double>* x = L + mm;
  std::complex<double>* y = x + M;
  std::complex<double>* a = y + M;

  target[0] = spectra[0];
  int formed = 0;
  for (size_t k = 1; k < B; ++k) {
    const std::complex<float> x0 = spectra[k];
    const int ki = static_cast<int>(k);
    if (ki < kmin_ || ki > kmax_) {
      target[k] = reject * x0;
      continue;
    }
    double mbar = 0.0;
    for (int m = 0; m < M; ++m) {
      x[m] = std::complex<double>(spectra[static_cast<size_t>(m) * B + k]);
      mbar += std::sqrt(std::norm(x[m]));  // not std::abs: its hypot is slow
    }
    if (mbar / M <= threshold) {
      target[k] = reject * x0;
      continue;
    }
    // Smoothed covariance (lower triangle is all that is read).
    std::complex<double>* R = cov_.data() + static_cast<size_t>(ki - kmin_) * mm;
    double trace = 0.0;
    for (int i = 0; i < M; ++i) {
      for (int j = 0; j <= i; ++j) {
        std::complex<double>& r = R[static_cast<size_t>(i * M + j)];
        r = alpha * r + beta * x[i] * std::conj(x[j]);
      }
      trace += R[static_cast<size_t>(i * M + i)].real();
    }
    const double lambda = params_.diag_loading * trace / M + 1e-30;
    // Cholesky of R + λI (Hermitian positive definite): A = L Lᴴ.
    bool ok = true;
    for (int i = 0; i < M && ok; ++i) {
      for (int j = 0; j <= i; ++j) {
        std::complex<double> s = R[static_cast<size_t>(i * M + j)];
        if (i == j) s += lambda;
        for (int p = 0; p < j; ++p) s -= L[static_cast<size_t>(i * M + p)] * std::conj(L[static_cast<size_t>(j * M + p)]);
        if (i == j) {
          if (!(s.real() > 0.0)) {
            ok = false;
            break;
          }
          L[static_cast<size_t>(i * M + i)] = std::sqrt(s.real());
        } else {
          L[static_cast<size_t>(i * M + j)] = s / L[static_cast<size_t>(j * M + j)].real();
        }
      }
    }
    if (!ok) {
      ++factor_failures_;
      target[k] = x0;
      continue;
    }
    // z = A⁻¹ a by forward (L y = a) and backward (Lᴴ z = y) substitution; z overwrites y.
    for (int m = 0; m < M; ++m) a[m] = std::complex<double>(steering.weights(m)[k]);
    for (int i = 0; i < M; ++i) {
      std::complex<double> s = a[i];
      for (int p = 0; p < i; ++p) s -= L[static_cast<size_t>(i * M + p)] * y[p];
      y[i] = s / L[static_cast<size_t>(i * M + i)].real();
    }
    for (int i = M - 1; i >= 0; --i) {
      std::complex<double> s = y[i];
      for (int p = i + 1; p < M; ++p) s -= std::conj(L[static_cast<size_t>(p * M + i)]) * y[p];
      y[i] = s / L[static_cast<size_t>(i * M + i)].real();
    }
    // w = z / (aᴴz), with aᴴz real and positive; output wᴴx.
    std::complex<double> ahz{}, zhx{};
    for (int m = 0; m < M; ++m) {
      ahz += std::conj(a[m]) * y[m];
      zhx += std::conj(y[m]) * x[m];
    }
    target[k] = std::complex<float>(zhx / ahz.real());
    ++formed;
  }
  return formed;
}

}  // namespace masa::beamforming
