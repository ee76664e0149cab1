#include "masa/sim/convolution.hpp"

#include <algorithm>
#include <cmath>

#include "masa/dsp/real_fft.hpp"

namespace masa::sim {

using dsp::RealFft;

namespace {

size_t max_length(const std::vector<std::vector<float>>& hs) {
  size_t l = 0;
  for (const auto& h : hs) l = std::max(l, h.size());
  return l;
}

bool all_zero(const float* p, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (p[i] != 0.0f) return false;
  return true;
}

// Spectrum of h zero-padded to fft.size(), scaled by 1/size so the inverse needs no scaling.
std::vector<std::complex<float>> spectrum(RealFft& fft, const std::vector<float>& h) {
  const size_t n = fft.size();
  std::fill(fft.time(), fft.time() + n, 0.0f);
  std::copy(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(std::min(h.size(), n)), fft.time());
  fft.forward();
  const float scale = 1.0f / static_cast<float>(n);
  std::vector<std::complex<float>> s(fft.freq(), fft.freq() + fft.bins());
  for (auto& v : s) v *= scale;
  return s;
}

}  // namespace

std::vector<std::vector<float>> convolve(std::span<const float> x, const std::vector<std::vector<float>>& responses,
                                         size_t out_length) {
  const size_t m_count = responses.size();
  std::vector<std::vector<float>> y(m_count, std::vector<float>(out_length, 0.0f));
  const size_t l = max_length(responses);
  if (x.empty() || l == 0 || out_length == 0) return y;
  // Overlap-add with blocks about three response lengths long (or one block for short inputs).
  size_t n = dsp::next_pow2(std::max<size_t>(4 * l, 8192));
  if (x.size() + l - 1 <= n) n = dsp::fast_fft_size(x.size() + l - 1);
  const size_t block = n - l + 1;
  RealFft fft(n);
  std::vector<std::vector<std::complex<float>>> hs;
  for (const auto& h : responses) hs.push_back(spectrum(fft, h));
  std::vector<std::complex<float>> xs(fft.bins());
  for (size_t b0 = 0; b0 < x.size() && b0 < out_length; b0 += block) {
    const size_t len = std::min(block, x.size() - b0);
    if (all_zero(x.data() + b0, len)) continue;
    std::fill(fft.time(), fft.time() + n, 0.0f);
    std::copy(x.begin() + static_cast<std::ptrdiff_t>(b0), x.begin() + static_cast<std::ptrdiff_t>(b0 + len),
              fft.time());
    fft.forward();
    std::copy(fft.freq(), fft.freq() + fft.bins(), xs.begin());
    const size_t valid = std::min(n, out_length - b0);
    for (size_t m = 0; m < m_count; ++m) {
      std::complex<float>* f = fft.freq();
      for (size_t k = 0; k < xs.size(); ++k) f[k] = xs[k] * hs[m][k];
      fft.inverse();
      float* out = y[m].data() + b0;
      const float* t = fft.time();
      for (size_t i = 0; i < valid; ++i) out[i] += t[i];
    }
  }
  return y;
}

std::vector<std::vector<float>> convolve_time_varying(std::span<const float> x, size_t hop, size_t outputs,
                                                      size_t response_length, const BlockResponses& responses_at,
                                                      size_t out_length) {
  std::vector<std::vector<float>> y(outputs, std::vector<float>(out_length, 0.0f));
  if (x.empty() || hop == 0 || response_length == 0 || out_length == 0) return y;
  const size_t seg = 2 * hop;
  const size_t n = dsp::next_pow2(seg + response_length - 1);
  RealFft fft(n);
  std::vector<std::complex<float>> xs(fft.bins());
  std::vector<float> segment(seg);
  const size_t blocks = (x.size() + hop - 1) / hop + 1;
  constexpr double kPi = 3.14159265358979323846;
  std::vector<float> window(seg);
  for (size_t i = 0; i < seg; ++i) {
    const double s = std::sin(kPi * static_cast<double>(i) / static_cast<double>(seg));
    window[i] = static_cast<float>(s * s);
  }
  const float scale = 1.0f / static_cast<float>(n);
  for (size_t b = 0; b < blocks; ++b) {
    // Block b covers input samples [(b - 1) hop, (b + 1) hop).
    const long first = (static_cast<long>(b) - 1) * static_cast<long>(hop);
    bool silent = true;
    for (size_t i = 0; i < seg; ++i) {
      const long t = first + static_cast<long>(i);
      const float v = (t >= 0 && t < static_cast<long>(x.size())) ? x[static_cast<size_t>(t)] * window[i] : 0.0f;
      segment[i] = v;
      if (v != 0.0f) silent = false;
    }
    if (silent) continue;
    std::fill(fft.time(), fft.time() + n, 0.0f);
    std::copy(segment.begin(), segment.end(), fft.time());
    fft.forward();
    std::copy(fft.freq(), fft.freq() + fft.bins(), xs.begin());
    const auto hs = responses_at(b);
    for (size_t m = 0; m < outputs && m < hs.size(); ++m) {
      std::fill(fft.time(), fft.time() + n, 0.0f);
      std::copy(hs[m].begin(), hs[m].begin() + static_cast<std::ptrdiff_t>(std::min(hs[m].size(), n)), fft.time());
      fft.forward();
      std::complex<float>* f = fft.freq();
      for (size_t k = 0; k < xs.size(); ++k) f[k] = xs[k] * f[k] * scale;
      fft.inverse();
      const float* t = fft.time();
      float* out = y[m].data();
      for (size_t i = 0; i < n; ++i) {
        const long o = first + static_cast<long>(i);
        if (o < 0) continue;
        if (o >= static_cast<long>(out_length)) break;
        out[o] += t[i];
      }
    }
  }
  return y;
}

void wrap_to_period(std::vector<float>& y, size_t period) {
  if (period == 0) return;
  for (size_t i = period; i < y.size(); ++i) y[i % period] += y[i];
  if (y.size() > period) y.resize(period);
}

}  // namespace masa::sim
