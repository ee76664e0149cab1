#include "masa/localization/spectra_to_gcc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace masa::localization {

void GccPhat::configure(const GccParams& params, int channels, std::vector<MicPair> pairs) {
  if (params.block_frames < 16 || params.block_frames > 65536) throw std::invalid_argument("block_frames must be in [16, 65536]");
  if (!(params.sample_rate > 0)) throw std::invalid_argument("sample_rate must be positive");
  if (!(params.freq_min >= 0) || !(params.freq_max > params.freq_min) || params.freq_max > params.sample_rate / 2) {
    throw std::invalid_argument("the band must satisfy 0 <= freq_min < freq_max <= fs/2");
  }
  if (!(params.phat_beta >= 0.0 && params.phat_beta <= 1.0)) throw std::invalid_argument("phat_beta must be in [0, 1]");
  for (const auto& p : pairs) {
    if (p.a < 0 || p.b < 0 || p.a >= channels || p.b >= channels) throw std::invalid_argument("pair refers to a missing channel");
  }
  params_ = params;
  channels_ = channels;
  if (params.window == AnalysisWindow::Hann && (params.frame_blocks < 2 || params.frame_blocks > 16)) {
    throw std::invalid_argument("frame_blocks must be in [2, 16]");
  }
  fft_size_ = params.window == AnalysisWindow::Hann ? params.frame_blocks * params.block_frames : 2 * params.block_frames;
  const double f0 = params.sample_rate / fft_size_;
  kmin_ = std::max(1, static_cast<int>(std::ceil(params.freq_min / f0 - 1e-9)));
  kmax_ = std::min(fft_size_ / 2 - 1, static_cast<int>(std::floor(params.freq_max / f0 + 1e-9)));
  if (kmax_ < kmin_) throw std::invalid_argument("the band holds no FFT bin");
  for (const auto& p : pairs) {
    if (p.max_lag + 2 >= fft_size_ / 2) throw std::invalid_argument("a mic pair is too far apart for the block length");
  }
  pairs_ = std::move(pairs);
  lags_.assign(pairs_.size(), PairLag{});
  const int nb = kmax_ - kmin_ + 1;
  active_.assign(static_cast<size_t>(nb), 1);
  active_count_ = nb;
  band_.assign(static_cast<size_t>(channels), std::vector<std::complex<float>>(static_cast<size_t>(nb)));
  corr_.assign(pairs_.size(), std::vector<float>(static_cast<size_t>(fft_size_), 0.0f));
  corr_scale_.assign(pairs_.size(), 0.0);
  previous_.assign(static_cast<size_t>(channels), std::vector<float>(static_cast<size_t>(fft_size_ - params.block_frames), 0.0f));
  window_.assign(static_cast<size_t>(fft_size_), 1.0f);
  if (params.window == AnalysisWindow::Hann) {
    for (int n = 0; n < fft_size_; ++n) {
      window_[static_cast<size_t>(n)] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * 3.14159265358979323846 * n / fft_size_));
    }
  }
  fft_ = std::make_unique<dsp::RealFft>(static_cast<size_t>(fft_size_));
  band_power_ = 0.0;
}

void GccPhat::reset() {
  for (auto& p : previous_) std::fill(p.begin(), p.end(), 0.0f);
}

void GccPhat::clear_mask() {
  std::fill(active_.begin(), active_.end(), 1);
  active_count_ = static_cast<int>(active_.size());
}

int GccPhat::set_mask(std::span<const float> frequencies_hz, int range_bins) {
  clear_mask();
  const double f0 = bin_hz();
  const double nyquist = params_.sample_rate / 2;
  const double half = std::max(0, range_bins) * params_.sample_rate / (2.0 * params_.block_frames);
  int bad = 0;
  for (float f : frequencies_hz) {
    if (!std::isfinite(f) || f < 0.0f || f > nyquist) {
      ++bad;
      continue;
    }
    // Bins k with |k·f0 - f| <= half, intersected with the band.
    const int lo = std::max(kmin_, static_cast<int>(std::ceil((f - half) / f0 - 1e-9)));
    const int hi = std::min(kmax_, static_cast<int>(std::floor((f + half) / f0 + 1e-9)));
    for (int k = lo; k <= hi; ++k) active_[static_cast<size_t>(k - kmin_)] = 0;
  }
  active_count_ = static_cast<int>(std::count(active_.begin(), active_.end(), 1));
  return bad;
}

void GccPhat::analyse_spectra(std::span<const float* const> channels, int frames) {
  frames = std::clamp(frames, 0, params_.block_frames);
  float* time = fft_->time();
  const std::complex<float>* spec = fft_->freq();
  const int nb = kmax_ - kmin_ + 1;
  double energy = 0.0;
  const int nblk = params_.block_frames;
  const bool hann = params_.window == AnalysisWindow::Hann;
  const int keep = fft_size_ - nblk;  // earlier samples of the frame
  for (int c = 0; c < channels_; ++c) {
    const float* x = channels[static_cast<size_t>(c)];
    if (hann) {
      auto& prev = previous_[static_cast<size_t>(c)];
      for (int n = 0; n < keep; ++n) time[n] = prev[static_cast<size_t>(n)] * window_[static_cast<size_t>(n)];
      for (int n = 0; n < nblk; ++n) time[keep + n] = (n < frames ? x[n] : 0.0f) * window_[static_cast<size_t>(keep + n)];
      // Slide: drop the oldest block, append this one.
      std::copy(prev.begin() + nblk, prev.end(), prev.begin());
      for (int n = 0; n < nblk; ++n) prev[static_cast<size_t>(keep - nblk + n)] = n < frames ? x[n] : 0.0f;
    } else {
      std::copy_n(x, frames, time);
      std::fill(time + frames, time + fft_size_, 0.0f);
    }
    fft_->forward();
    auto& dst = band_[static_cast<size_t>(c)];
    for (int i = 0; i < nb; ++i) {
      if (active_[static_cast<size_t>(i)]) {
        const std::complex<float> v = spec[kmin_ + i];
        dst[static_cast<size_t>(i)] = v;
        energy += static_cast<double>(std::norm(v));
      } else {
        dst[static_cast<size_t>(i)] = {0.0f, 0.0f};
      }
    }
  }
  // Parseval: sum_n x^2 = (1/L) sum_k |X_k|^2, and a positive band appears twice in that sum.
  // A Hann frame of L samples has the energy of 0.375 L unwindowed ones.
  const double n = hann ? 0.375 * fft_size_ : std::max(frames, 1);
  band_power_ = channels_ > 0 ? energy * 2.0 / (static_cast<double>(fft_size_) * n * channels_) : 0.0;
}

void GccPhat::spectra_to_lags() {
  std::complex<float>* cross = fft_->freq();
  const float* xcorr = fft_->time();
  const int nb = kmax_ - kmin_ + 1;
  const int nbins = fft_size_ / 2 + 1;
  for (size_t p = 0; p < pairs_.size(); ++p) {
    const auto& xa = band_[static_cast<size_t>(pairs_[p].a)];
    const auto& xb = band_[static_cast<size_t>(pairs_[p].b)];
    std::fill(cross, cross + nbins, std::complex<float>(0.0f, 0.0f));  // c2r destroys its input
    double used = 0.0;  // sum of the bins' weights (their count for PHAT)
    const bool phat = params_.phat_beta == 1.0;
    for (int i = 0; i < nb; ++i) {
      const std::complex<float> g = xa[static_cast<size_t>(i)] * std::conj(xb[static_cast<size_t>(i)]);
      // |g| as glibc's hypotf computes it (the double sum of squares, rounded once), inline: the
      // library call was a fifth of soundloc's offline CPU. Same value for finite g.
      const float m = static_cast<float>(std::sqrt(static_cast<double>(g.real()) * g.real() +
                                                   static_cast<double>(g.imag()) * g.imag()));
      if (m > 1e-20f) {
        if (phat) {
          cross[kmin_ + i] = {g.real() / m, g.imag() / m};
          used += 1.0;
        } else {
          const float w = std::pow(m, static_cast<float>(params_.phat_beta));
          cross[kmin_ + i] = {g.real() / w, g.imag() / w};
          used += static_cast<double>(m / w);
        }
      }
    }
    fft_->inverse();
    const double scale = used > 0.0 ? 1.0 / (2.0 * used) : 0.0;
    corr_scale_[p] = scale;
    std::copy_n(xcorr, fft_size_, corr_[p].data());

    // Symmetric search over the physical lags, then a parabola through the peak.
    const double max_lag = pairs_[p].max_lag;
    const int m = static_cast<int>(std::ceil(max_lag));
    const auto at = [&](int lag) { return static_cast<double>(xcorr[(lag + fft_size_) % fft_size_]); };
    int best = 0;
    double best_v = -1e300;
    for (int lag = -m; lag <= m; ++lag) {
      const double v = at(lag);
      if (v > best_v) {
        best_v = v;
        best = lag;
      }
    }
    const double ym = at(best - 1), y0 = best_v, yp = at(best + 1);
    const double den = ym - 2.0 * y0 + yp;
    double delta = den < 0.0 ? 0.5 * (ym - yp) / den : 0.0;
    delta = std::clamp(delta, -0.5, 0.5);
    const double peak = y0 - 0.25 * (ym - yp) * delta;
    lags_[p].lag = std::clamp(best + delta, -max_lag, max_lag);
    lags_[p].peak = peak * scale;
  }
}

double GccPhat::correlation(int p, int lag) const {
  return corr_[static_cast<size_t>(p)][static_cast<size_t>((lag + fft_size_) % fft_size_)] * corr_scale_[static_cast<size_t>(p)];
}

}  // namespace masa::localization
