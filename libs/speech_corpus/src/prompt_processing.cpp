#include "masa/speech_corpus/prompt_processing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "masa/speech_corpus/speech_corpus.hpp"

namespace masa::speech {

namespace {

constexpr double kMarginDb = 15.9;  // P.56's M: activity threshold below the active level

std::vector<double> frame_powers(std::span<const float> x, size_t frame) {
  std::vector<double> e;
  e.reserve(x.size() / frame + 1);
  for (size_t i = 0; i < x.size(); i += frame) {
    const size_t n = std::min(frame, x.size() - i);
    double s = 0.0;
    for (size_t j = 0; j < n; ++j) s += static_cast<double>(x[i + j]) * x[i + j];
    e.push_back(s / static_cast<double>(n));
  }
  return e;
}

// Mean power of the frames above level - M, iterated to its fixed point.
double active_power(const std::vector<double>& e) {
  double level = 0.0;
  for (double v : e) level += v;
  if (e.empty() || level <= 0.0) return 0.0;
  level /= static_cast<double>(e.size());
  const double m = std::pow(10.0, -kMarginDb / 10.0);
  for (int it = 0; it < 50; ++it) {
    double sum = 0.0;
    size_t count = 0;
    for (double v : e) {
      if (v > level * m) {
        sum += v;
        ++count;
      }
    }
    const double next = count ? sum / static_cast<double>(count) : level;
    if (std::abs(next - level) <= 1e-9 * level) break;
    level = next;
  }
  return level;
}

}  // namespace

double active_level_db(std::span<const float> x, int sample_rate) {
  const double p = active_power(frame_powers(x, static_cast<size_t>(std::max(1, sample_rate / 100))));
  return p > 0.0 ? 10.0 * std::log10(p) : -std::numeric_limits<double>::infinity();
}

ProcessedPrompt process_prompt(std::span<const float> x, int sample_rate) {
  ProcessedPrompt out;
  const auto frame = static_cast<size_t>(std::max(1, sample_rate / 100));
  const std::vector<double> e = frame_powers(x, frame);
  const double max_e = e.empty() ? 0.0 : *std::max_element(e.begin(), e.end());
  if (max_e < 1e-6) return out;  // loudest 10 ms below -60 dBFS: no speech here

  const double trim_thr = std::max(max_e * 1e-4, 1e-7);
  size_t first = 0, last = e.size() - 1;
  while (e[first] < trim_thr) ++first;
  while (e[last] < trim_thr) --last;
  const size_t pre = static_cast<size_t>(0.03 * sample_rate), post = static_cast<size_t>(0.1 * sample_rate);
  const size_t start = first * frame > pre ? first * frame - pre : 0;
  const size_t end = std::min(x.size(), (last + 1) * frame + post);
  out.samples.assign(x.begin() + static_cast<ptrdiff_t>(start), x.begin() + static_cast<ptrdiff_t>(end));
  double mean = 0.0;
  for (float v : out.samples) mean += v;
  mean /= static_cast<double>(out.samples.size());

  const std::vector<double> ey = frame_powers(out.samples, frame);
  const double level = active_power(ey);
  double gain = std::pow(10.0, kActiveLevelDb / 20.0) / std::sqrt(level);
  double peak = 0.0;
  for (float v : out.samples) peak = std::max(peak, std::abs(v - mean));
  if (peak * gain > 0.95) gain = 0.95 / peak;
  out.gain_db = 20.0 * std::log10(gain);

  const size_t fade_in = std::min(out.samples.size() / 2, static_cast<size_t>(0.005 * sample_rate));
  const size_t fade_out = std::min(out.samples.size() / 2, static_cast<size_t>(0.01 * sample_rate));
  const size_t n = out.samples.size();
  for (size_t i = 0; i < n; ++i) {
    double w = 1.0;
    if (i < fade_in) w = 0.5 - 0.5 * std::cos(M_PI * (static_cast<double>(i) + 0.5) / static_cast<double>(fade_in));
    if (n - 1 - i < fade_out) {
      w *= 0.5 - 0.5 * std::cos(M_PI * (static_cast<double>(n - 1 - i) + 0.5) / static_cast<double>(fade_out));
    }
    out.samples[i] = static_cast<float>((out.samples[i] - mean) * gain * w);
  }

  const double act_thr = level * std::pow(10.0, -kMarginDb / 10.0);
  const auto bridge = static_cast<uint64_t>(0.25 * sample_rate);
  const auto pad_before = static_cast<uint64_t>(0.02 * sample_rate), pad_after = static_cast<uint64_t>(0.05 * sample_rate);
  for (size_t k = 0; k < ey.size(); ++k) {
    if (ey[k] <= act_thr) continue;
    const uint64_t a = k * frame > pad_before ? k * frame - pad_before : 0;
    const uint64_t b = std::min<uint64_t>(n, (k + 1) * frame + pad_after);
    if (!out.segments.empty() && a <= out.segments.back().second + bridge) {
      out.segments.back().second = std::max(out.segments.back().second, b);
    } else {
      out.segments.emplace_back(a, b);
    }
  }
  if (out.segments.empty() || n < static_cast<size_t>(0.1 * sample_rate)) return {};
  return out;
}

}  // namespace masa::speech
