#include "masa/classification/spectrum_to_peaks.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace masa::classification {

PowerSpectrumAverager::PowerSpectrumAverager() = default;
PowerSpectrumAverager::~PowerSpectrumAverager() = default;

void PowerSpectrumAverager::configure(int n_fft, int sample_rate) {
  if (n_fft < 16 || n_fft % 2 != 0 || sample_rate <= 0) throw std::invalid_argument("spectrum: n_fft must be even and >= 16");
  n_fft_ = n_fft;
  rate_ = sample_rate;
  frames_ = 0;
  const size_t n = static_cast<size_t>(n_fft), bins = n / 2 + 1;
  sum_.assign(bins, 0.0);
  window_.resize(n);
  for (size_t i = 0; i < n; ++i)
    window_[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n)));
  fft_ = std::make_unique<dsp::RealFft>(n);
}

void PowerSpectrumAverager::add(std::span<const float> x) {
  const size_t n = static_cast<size_t>(n_fft_), hop = n / 2, bins = n / 2 + 1;
  float* in = fft_->time();
  const std::complex<float>* X = fft_->freq();
  for (size_t s = 0; s + n <= x.size(); s += hop) {
    for (size_t i = 0; i < n; ++i) in[i] = x[s + i] * window_[i];
    fft_->forward();
    for (size_t k = 0; k < bins; ++k) {
      sum_[k] += static_cast<double>(X[k].real()) * X[k].real() + static_cast<double>(X[k].imag()) * X[k].imag();
    }
    ++frames_;
  }
}

std::vector<double> PowerSpectrumAverager::mean() const {
  std::vector<double> m(sum_.size(), 0.0);
  if (frames_ == 0) return m;
  for (size_t k = 0; k < m.size(); ++k) m[k] = sum_[k] / static_cast<double>(frames_);
  return m;
}

std::vector<SpectralPeak> spectrum_to_peaks(std::span<const double> power, double bin_hz, const PeakParams& p) {
  const size_t n = power.size();
  if (n < 3 || !(bin_hz > 0)) return {};
  std::vector<double> db(n);
  for (size_t k = 0; k < n; ++k) db[k] = 10.0 * std::log10(std::max(power[k], 1e-30));
  const long half = std::max(1L, std::lround(p.floor_halfwidth_hz / bin_hz));
  std::vector<SpectralPeak> cand;
  std::vector<double> win;
  for (size_t k = 1; k + 1 < n; ++k) {
    const double f = static_cast<double>(k) * bin_hz;
    if (f < p.f_lo || f > p.f_hi) continue;
    if (!(db[k] > db[k - 1] && db[k] >= db[k + 1])) continue;
    const size_t a = static_cast<size_t>(std::max(0L, static_cast<long>(k) - half));
    const size_t b = std::min(n - 1, k + static_cast<size_t>(half));
    win.assign(db.begin() + static_cast<long>(a), db.begin() + static_cast<long>(b) + 1);
    std::nth_element(win.begin(), win.begin() + static_cast<long>(win.size() / 2), win.end());
    const double floor_db = win[win.size() / 2];
    const double prom = db[k] - floor_db;
    if (prom < p.prominence_db) continue;
    // Parabolic interpolation of the peak position on the dB spectrum.
    const double y0 = db[k - 1], y1 = db[k], y2 = db[k + 1];
    const double den = y0 - 2 * y1 + y2;
    const double delta = den < 0 ? std::clamp(0.5 * (y0 - y2) / den, -0.5, 0.5) : 0.0;
    cand.push_back({(static_cast<double>(k) + delta) * bin_hz, y1, prom});
  }
  if (cand.empty()) return {};
  double top = -1e300;
  for (const auto& c : cand) top = std::max(top, c.level_db);
  std::sort(cand.begin(), cand.end(), [](const SpectralPeak& x, const SpectralPeak& y) { return x.level_db > y.level_db; });
  std::vector<SpectralPeak> out;
  for (const auto& c : cand) {
    if (out.size() >= p.max_peaks) break;
    if (c.level_db < top - p.within_db) break;
    bool far = true;
    for (const auto& o : out) far = far && std::abs(o.hz - c.hz) >= p.min_separation_hz;
    if (!far) continue;
    out.push_back({c.hz, c.level_db - top, c.prominence_db});
  }
  std::sort(out.begin(), out.end(), [](const SpectralPeak& x, const SpectralPeak& y) { return x.hz < y.hz; });
  return out;
}

}  // namespace masa::classification
