#include "masa/metrics/stoi.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "fft_plan.hpp"
#include "masa/metrics/octave_resample.hpp"

namespace masa::metrics {

namespace {

constexpr int kRate = 10000;
constexpr int kFrame = 256;
constexpr int kHop = 128;
constexpr int kFft = 512;
constexpr int kBins = kFft / 2 + 1;
constexpr int kBands = 15;
constexpr double kMinFreq = 150.0;
constexpr int kSegment = 30;
constexpr double kBetaDb = -15.0;
constexpr double kDynRangeDb = 40.0;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// MATLAB hanning(256): the Hann window of 258 points without its two zero end points.
const std::array<double, kFrame>& window() {
  static const std::array<double, kFrame> w = [] {
    std::array<double, kFrame> a{};
    for (int n = 0; n < kFrame; ++n) a[static_cast<size_t>(n)] = 0.5 * (1.0 - std::cos(2.0 * M_PI * (n + 1) / (kFrame + 1)));
    return a;
  }();
  return w;
}

// Band edges snapped to the nearest bin (the first of two equally near ones), upper excluded.
const std::array<BandBins, kBands>& bands() {
  static const std::array<BandBins, kBands> b = [] {
    std::array<BandBins, kBands> a{};
    auto nearest = [](double f) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (int i = 0; i < kBins; ++i) {
        // np.linspace(0, fs, nfft + 1)[i]
        const double fi = static_cast<double>(kRate) * i / kFft;
        const double d = (fi - f) * (fi - f);
        if (d < bd) {
          bd = d;
          best = i;
        }
      }
      return best;
    };
    for (int k = 0; k < kBands; ++k) {
      a[static_cast<size_t>(k)].first = nearest(kMinFreq * std::pow(2.0, (2.0 * k - 1) / 6.0));
      a[static_cast<size_t>(k)].last = nearest(kMinFreq * std::pow(2.0, (2.0 * k + 1) / 6.0));
    }
    return a;
  }();
  return b;
}

int frame_count(size_t len) {
  // Frame starts 0, hop, … while start < len - frame (strict).
  if (len <= static_cast<size_t>(kFrame)) return 0;
  return static_cast<int>((len - kFrame + kHop - 1) / kHop);
}

// Frames (by index) whose clean energy is within 40 dB of the loudest one.
std::vector<int> loud_frames(const std::vector<double>& x) {
  const auto& w = window();
  const int frames = frame_count(x.size());
  std::vector<double> energy(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    double e = 0.0;
    const double* p = x.data() + static_cast<size_t>(f) * kHop;
    for (int n = 0; n < kFrame; ++n) {
      const double v = w[static_cast<size_t>(n)] * p[n];
      e += v * v;
    }
    energy[static_cast<size_t>(f)] = 20.0 * std::log10(std::sqrt(e) + kEps);
  }
  std::vector<int> kept;
  if (frames == 0) return kept;
  const double top = *std::max_element(energy.begin(), energy.end());
  for (int f = 0; f < frames; ++f)
    if (top - kDynRangeDb - energy[static_cast<size_t>(f)] < 0) kept.push_back(f);
  return kept;
}

// One-third-octave TF units of the signal rebuilt from the kept windowed frames by overlap-add
// at hop 128 (pystoi's silence removal), band-major: tob[band * frames + frame]. The rebuilt
// signal is never stored: STFT frame f covers kept frames f and f+1 (and the tail of f-1…),
// so each of its samples is summed from the two kept frames that overlap it.
std::vector<double> third_octave_units(const std::vector<double>& x, const std::vector<int>& kept, int frames,
                                       detail::RealFft& fft) {
  const auto& w = window();
  const auto& b = bands();
  const int k = static_cast<int>(kept.size());
  std::vector<double> tob(static_cast<size_t>(kBands) * static_cast<size_t>(frames));
  std::array<double, kBins> power{};
  for (int f = 0; f < frames; ++f) {
    double* t = fft.time();
    for (int n = 0; n < kFrame; ++n) {
      const int i = f + n / kHop;  // kept frame whose first half holds this sample
      const int off = n % kHop;
      double v = 0.0;
      if (i < k) v += w[static_cast<size_t>(off)] * x[static_cast<size_t>(kept[static_cast<size_t>(i)]) * kHop + static_cast<size_t>(off)];
      if (i >= 1)
        v += w[static_cast<size_t>(off + kHop)] *
             x[static_cast<size_t>(kept[static_cast<size_t>(i - 1)]) * kHop + static_cast<size_t>(off + kHop)];
      t[n] = w[static_cast<size_t>(n)] * v;
    }
    std::fill(t + kFrame, t + kFft, 0.0);
    fft.forward();
    const auto* X = fft.freq();
    for (int i = 0; i < kBins; ++i) power[static_cast<size_t>(i)] = std::norm(X[i]);
    for (int j = 0; j < kBands; ++j) {
      double s = 0.0;
      for (int i = b[static_cast<size_t>(j)].first; i < b[static_cast<size_t>(j)].last; ++i) s += power[static_cast<size_t>(i)];
      tob[static_cast<size_t>(j) * static_cast<size_t>(frames) + static_cast<size_t>(f)] = std::sqrt(s);
    }
  }
  return tob;
}

double stoi_segments(const std::vector<double>& X, const std::vector<double>& Y, int frames) {
  const double clip = 1.0 + std::pow(10.0, -kBetaDb / 20.0);
  const int segments = frames - kSegment + 1;
  double total = 0.0;
  std::array<double, kSegment> xv{}, yv{};
  for (int m = kSegment; m <= frames; ++m) {
    for (int j = 0; j < kBands; ++j) {
      const double* xs = X.data() + static_cast<size_t>(j) * static_cast<size_t>(frames) + (m - kSegment);
      const double* ys = Y.data() + static_cast<size_t>(j) * static_cast<size_t>(frames) + (m - kSegment);
      double nx = 0.0, ny = 0.0;
      for (int n = 0; n < kSegment; ++n) {
        nx += xs[n] * xs[n];
        ny += ys[n] * ys[n];
      }
      const double alpha = std::sqrt(nx) / (std::sqrt(ny) + kEps);
      double mx = 0.0, my = 0.0;
      for (int n = 0; n < kSegment; ++n) {
        xv[static_cast<size_t>(n)] = xs[n];
        yv[static_cast<size_t>(n)] = std::min(alpha * ys[n], clip * xs[n]);
        mx += xv[static_cast<size_t>(n)];
        my += yv[static_cast<size_t>(n)];
      }
      mx /= kSegment;
      my /= kSegment;
      double sx = 0.0, sy = 0.0, sxy = 0.0;
      for (int n = 0; n < kSegment; ++n) {
        const double a = xv[static_cast<size_t>(n)] - mx, c = yv[static_cast<size_t>(n)] - my;
        sx += a * a;
        sy += c * c;
        sxy += a * c;
      }
      total += sxy / ((std::sqrt(sx) + kEps) * (std::sqrt(sy) + kEps));
    }
  }
  return total / (static_cast<double>(kBands) * segments);
}

// Normalises a 15×30 segment (band-major) to zero-mean unit-norm rows, then columns. An
// all-zero row or column stays zero (pystoi dithers by 1e-16 instead; the difference is noise).
void row_col_normalize(std::array<double, kBands * kSegment>& a) {
  for (int j = 0; j < kBands; ++j) {
    double* r = a.data() + j * kSegment;
    const double mean = std::accumulate(r, r + kSegment, 0.0) / kSegment;
    double ss = 0.0;
    for (int n = 0; n < kSegment; ++n) {
      r[n] -= mean;
      ss += r[n] * r[n];
    }
    const double inv = ss > 0.0 ? 1.0 / std::sqrt(ss) : 0.0;
    for (int n = 0; n < kSegment; ++n) r[n] *= inv;
  }
  for (int n = 0; n < kSegment; ++n) {
    double mean = 0.0;
    for (int j = 0; j < kBands; ++j) mean += a[static_cast<size_t>(j * kSegment + n)];
    mean /= kBands;
    double ss = 0.0;
    for (int j = 0; j < kBands; ++j) {
      double& v = a[static_cast<size_t>(j * kSegment + n)];
      v -= mean;
      ss += v * v;
    }
    const double inv = ss > 0.0 ? 1.0 / std::sqrt(ss) : 0.0;
    for (int j = 0; j < kBands; ++j) a[static_cast<size_t>(j * kSegment + n)] *= inv;
  }
}

double estoi_segments(const std::vector<double>& X, const std::vector<double>& Y, int frames) {
  const int segments = frames - kSegment + 1;
  std::array<double, kBands * kSegment> xs{}, ys{};
  double total = 0.0;
  for (int m = kSegment; m <= frames; ++m) {
    for (int j = 0; j < kBands; ++j)
      for (int n = 0; n < kSegment; ++n) {
        const size_t src = static_cast<size_t>(j) * static_cast<size_t>(frames) + static_cast<size_t>(m - kSegment + n);
        xs[static_cast<size_t>(j * kSegment + n)] = X[src];
        ys[static_cast<size_t>(j * kSegment + n)] = Y[src];
      }
    row_col_normalize(xs);
    row_col_normalize(ys);
    double s = 0.0;
    for (size_t i = 0; i < xs.size(); ++i) s += xs[i] * ys[i];
    total += s / kSegment;
  }
  return total / segments;
}

template <class T>
StoiResult compute(std::span<const T> cx, std::span<const T> cy, int fs, bool extended) {
  if (cx.size() != cy.size())
    throw MetricError("STOI: the signals differ in length (" + std::to_string(cx.size()) + " and " + std::to_string(cy.size()) +
                      " samples)");
  if (fs <= 0) throw MetricError("STOI: sample rate must be positive, got " + std::to_string(fs));
  for (size_t i = 0; i < cx.size(); ++i)
    if (!std::isfinite(static_cast<double>(cx[i])) || !std::isfinite(static_cast<double>(cy[i])))
      throw MetricError("STOI: sample " + std::to_string(i) + " is not finite");
  std::vector<double> x, y;
  if (fs != kRate) {
    const int g = std::gcd(kRate, fs);
    x = octave_resample(cx, kRate / g, fs / g);
    y = octave_resample(cy, kRate / g, fs / g);
  } else {
    x.assign(cx.begin(), cx.end());
    y.assign(cy.begin(), cy.end());
  }
  const std::vector<int> kept = loud_frames(x);
  StoiResult r;
  // The rebuilt signals are (K-1)*128 + 256 long, which gives K-1 STFT frames.
  r.frames = kept.size() >= 2 ? static_cast<int>(kept.size()) - 1 : 0;
  if (r.frames < kSegment) {
    r.value = 1e-5;
    r.too_short = true;
    return r;
  }
  detail::RealFft fft(kFft);
  const std::vector<double> X = third_octave_units(x, kept, r.frames, fft);
  const std::vector<double> Y = third_octave_units(y, kept, r.frames, fft);
  r.segments = r.frames - kSegment + 1;
  r.value = extended ? estoi_segments(X, Y, r.frames) : stoi_segments(X, Y, r.frames);
  return r;
}

}  // namespace

StoiResult stoi_detail(std::span<const float> clean, std::span<const float> processed, int sample_rate, bool extended) {
  return compute(clean, processed, sample_rate, extended);
}

StoiResult stoi_detail(std::span<const double> clean, std::span<const double> processed, int sample_rate, bool extended) {
  return compute(clean, processed, sample_rate, extended);
}

std::span<const BandBins> stoi_band_bins() { return {bands().data(), bands().size()}; }

}  // namespace masa::metrics
