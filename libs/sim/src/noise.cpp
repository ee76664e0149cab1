#include "masa/sim/noise.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "masa/dsp/real_fft.hpp"
#include "rng.hpp"

namespace masa::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

void normalise_variance(std::vector<float>& x) {
  double mean = 0.0;
  for (float v : x) mean += v;
  mean /= std::max<size_t>(1, x.size());
  double var = 0.0;
  for (float v : x) var += (v - mean) * (v - mean);
  var /= std::max<size_t>(1, x.size());
  const double g = var > 0 ? 1.0 / std::sqrt(var) : 0.0;
  for (float& v : x) v = static_cast<float>((v - mean) * g);
}
}  // namespace

std::vector<float> white_noise(size_t n, uint64_t seed) {
  detail::Rng rng(seed);
  std::vector<float> x(n);
  for (float& v : x) v = static_cast<float>(rng.normal());
  return x;
}

std::vector<float> pink_noise(size_t n, int sample_rate, uint64_t seed) {
  if (n == 0) return {};
  const size_t nf = dsp::fast_fft_size(n);
  dsp::RealFft fft(nf);
  detail::Rng rng(seed);
  for (size_t i = 0; i < nf; ++i) fft.time()[i] = static_cast<float>(rng.normal());
  fft.forward();
  for (size_t k = 0; k < fft.bins(); ++k) {
    const double f = static_cast<double>(k) * sample_rate / static_cast<double>(nf);
    fft.freq()[k] *= k == 0 ? 0.0f : static_cast<float>(1.0 / std::sqrt(std::max(f, 20.0)));
  }
  fft.inverse();
  std::vector<float> x(fft.time(), fft.time() + n);
  normalise_variance(x);
  return x;
}

double diffuse_coherence(double f, double d, double c) {
  const double x = 2.0 * kPi * f * d / c;
  return std::abs(x) < 1e-9 ? 1.0 : std::sin(x) / x;
}

std::vector<std::vector<float>> impose_diffuse_coherence(const std::vector<std::vector<float>>& in,
                                                         std::span<const Vec3> mics, double c, int fs, size_t frame) {
  const size_t m = in.size();
  if (m == 0) return {};
  if (m != mics.size()) throw SceneError("diffuse noise: one independent channel per mic is needed");
  const size_t n = in[0].size();
  for (const auto& ch : in)
    if (ch.size() != n) throw SceneError("diffuse noise: channels differ in length");
  frame = std::max<size_t>(64, frame & ~size_t{3});
  const size_t hop = frame / 4;
  dsp::RealFft fft(frame);
  const size_t bins = fft.bins();

  // The symmetric square root of the coherence matrix, per bin.
  std::vector<Eigen::MatrixXd> mix(bins);
  for (size_t k = 0; k < bins; ++k) {
    const double f = static_cast<double>(k) * fs / static_cast<double>(frame);
    Eigen::MatrixXd g(m, m);
    for (size_t i = 0; i < m; ++i)
      for (size_t j = 0; j < m; ++j)
        g(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
            diffuse_coherence(f, norm(mics[i] - mics[j]), c);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(g);
    const Eigen::VectorXd l = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    mix[k] = es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
  }

  std::vector<float> window(frame);
  for (size_t i = 0; i < frame; ++i) window[i] = static_cast<float>(std::sin(kPi * static_cast<double>(i) / frame));
  // sqrt-Hann analysis and synthesis at 75 % overlap sum to 2.
  const float ola = 0.5f / static_cast<float>(frame);

  std::vector<std::vector<float>> out(m, std::vector<float>(n, 0.0f));
  std::vector<std::vector<std::complex<float>>> spec(m, std::vector<std::complex<float>>(bins));
  std::vector<std::complex<double>> xin(m);
  for (long t0 = -static_cast<long>(frame) + static_cast<long>(hop); t0 < static_cast<long>(n);
       t0 += static_cast<long>(hop)) {
    for (size_t ch = 0; ch < m; ++ch) {
      for (size_t i = 0; i < frame; ++i) {
        const long t = t0 + static_cast<long>(i);
        fft.time()[i] = (t >= 0 && t < static_cast<long>(n)) ? in[ch][static_cast<size_t>(t)] * window[i] : 0.0f;
      }
      fft.forward();
      std::copy(fft.freq(), fft.freq() + bins, spec[ch].begin());
    }
    for (size_t k = 0; k < bins; ++k) {
      for (size_t ch = 0; ch < m; ++ch) xin[ch] = spec[ch][k];
      for (size_t i = 0; i < m; ++i) {
        std::complex<double> acc = 0.0;
        for (size_t j = 0; j < m; ++j)
          acc += mix[k](static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) * xin[j];
        spec[i][k] = std::complex<float>(acc);
      }
    }
    for (size_t ch = 0; ch < m; ++ch) {
      std::copy(spec[ch].begin(), spec[ch].end(), fft.freq());
      fft.inverse();
      for (size_t i = 0; i < frame; ++i) {
        const long t = t0 + static_cast<long>(i);
        if (t >= 0 && t < static_cast<long>(n)) out[ch][static_cast<size_t>(t)] += fft.time()[i] * window[i] * ola;
      }
    }
  }
  return out;
}

std::vector<double> estimate_coherence(std::span<const float> a, std::span<const float> b, size_t frame) {
  dsp::RealFft fft(frame);
  const size_t bins = fft.bins();
  std::vector<std::complex<double>> sab(bins, 0.0);
  std::vector<double> saa(bins, 0.0), sbb(bins, 0.0);
  std::vector<std::complex<float>> fa(bins);
  const size_t n = std::min(a.size(), b.size());
  for (size_t t0 = 0; t0 + frame <= n; t0 += frame / 2) {
    for (int pass = 0; pass < 2; ++pass) {
      const auto& x = pass == 0 ? a : b;
      for (size_t i = 0; i < frame; ++i) {
        const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(i) / frame);
        fft.time()[i] = static_cast<float>(x[t0 + i] * w);
      }
      fft.forward();
      if (pass == 0) {
        std::copy(fft.freq(), fft.freq() + bins, fa.begin());
      } else {
        for (size_t k = 0; k < bins; ++k) {
          const std::complex<double> xa = fa[k], xb = fft.freq()[k];
          sab[k] += xa * std::conj(xb);
          saa[k] += std::norm(xa);
          sbb[k] += std::norm(xb);
        }
      }
    }
  }
  std::vector<double> coh(bins, 0.0);
  for (size_t k = 0; k < bins; ++k)
    coh[k] = saa[k] > 0 && sbb[k] > 0 ? sab[k].real() / std::sqrt(saa[k] * sbb[k]) : 0.0;
  return coh;
}

}  // namespace masa::sim
