// PESQ's level alignment and filters: the FFT-domain filters given as (Hz, dB) curves, the
// wideband high-pass, and the pre-filter of the time alignment.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "fft_plan.hpp"
#include "pesq_internal.hpp"

namespace masa::metrics::pesq_internal {

namespace {

struct CurvePoint {
  double hz, db;
};
using Curve = std::array<CurvePoint, 26>;

// The band the level is measured in: 350-3250 Hz, with linear slopes to -500 dB at 300 and 3500 Hz.
constexpr Curve kLevelBand = {{{0, -500},    {50, -500},   {100, -500},  {125, -500},  {160, -500},  {200, -500},
                               {250, -500},  {300, -500},  {350, 0},     {400, 0},     {500, 0},     {600, 0},
                               {630, 0},     {800, 0},     {1000, 0},    {1250, 0},    {1600, 0},    {2000, 0},
                               {2500, 0},    {3000, 0},    {3250, 0},    {3500, -500}, {4000, -500}, {5000, -500},
                               {6300, -500}, {8000, -500}}};

// The IRS receive characteristic of the narrowband listening path.
constexpr Curve kIrsReceive = {{{0, -200},    {50, -40},    {100, -20},   {125, -12},   {160, -6},    {200, 0},
                                {250, 4},     {300, 6},     {350, 8},     {400, 10},    {500, 11},    {600, 12},
                                {700, 12},    {800, 12},    {1000, 12},   {1300, 12},   {1600, 12},   {2000, 12},
                                {2500, 12},   {3000, 12},   {3250, 12},   {3500, 4},    {4000, -200}, {5000, -200},
                                {6300, -200}, {8000, -200}}};

// P.862.2's wideband listening path: a second-order 100 Hz high-pass ([b0 b1 b2 a1 a2]).
constexpr std::array<double, 5> kWidebandHighPass = {2.740826, -5.4816519, 2.740826, -1.9444777, 0.94597794};

// The alignment pre-filter of the reference implementation (a telephone-band shaping), by rate.
constexpr std::array<double, 40> kAlignFilter8k = {
    0.885535424, -0.885535424, 0.000000000,  -0.771070709, 0.000000000,  0.895092588,  1.292907193,
    0.449260174, 1.268869037,  0.442025372,  4.049527940,  -7.865190042, 3.815662102,  -1.746859852,
    0.786305963, 0.500002353,  -0.500002353, 0.000000000,  0.000000000,  0.000000000,  0.565002834,
    -0.241585934, -0.306009671, 0.259688659, 0.249979657,  2.115237288,  0.919935084,  1.141240051,
    -1.587313419, 0.665935315, 0.912224584,  -0.224397719, -0.641121413, -0.246029464, -0.556720590,
    0.444617727, -0.307589321, 0.141638062,  -0.996391149, 0.502251622};
constexpr std::array<double, 60> kAlignFilter16k = {
    0.325631521,  -0.086782860, -0.238848661, -1.079416490, 0.434583902,  0.403961804,  -0.556985881,
    0.153024077,  -0.415115835, 0.696590244,  4.736162769,  3.287251046,  1.753289019,  -1.859599046,
    0.876284034,  0.365373469,  0.000000000,  0.000000000,  -0.634626531, 0.000000000,  0.884811506,
    0.000000000,  0.000000000,  -0.256725271, 0.141536777,  0.723593055,  -1.447186099, 0.723593044,
    -1.129587469, 0.657232737,  1.644910855,  -1.817280902, 1.249658063,  -1.778403899, 0.801724355,
    0.633692689,  -0.284644314, -0.319789663, 0.000000000,  0.000000000,  1.032763031,  0.268428979,
    0.602913323,  0.000000000,  0.000000000,  1.001616361,  -0.823749013, 0.439731942,  -0.885778255,
    0.000000000,  0.752472096,  -0.375388990, 0.188977609,  -0.077258216, 0.247230734,  1.023700575,
    0.001661628,  0.521284240,  -0.183867259, 0.354324187};

constexpr double kTargetPower = 1e7;

// The curve's dB value at f: linear between its points, extended by the end segments.
double curve_db(const Curve& c, double f) {
  size_t hi = 1;
  while (hi + 1 < c.size() && c[hi].hz < f) ++hi;
  const CurvePoint& a = c[hi - 1];
  const CurvePoint& b = c[hi];
  return ((f - a.hz) * b.db + (b.hz - f) * a.db) / (b.hz - a.hz);
}

// The curve's gains at the n/2 + 1 bins of an n-point FFT, normalised to 0 dB at 1 kHz (both
// signals of a call, and the calls after, share them).
const std::vector<double>& curve_gains(const Curve& curve, long n, int rate) {
  thread_local std::map<std::tuple<const Curve*, long, int>, std::vector<double>> cache;
  auto [it, added] = cache.try_emplace({&curve, n, rate});
  if (added) {
    const double gain_1k = curve_db(curve, 1000.0);
    it->second.resize(static_cast<size_t>(n / 2 + 1));
    for (long k = 0; k <= n / 2; ++k) {
      const double db = curve_db(curve, static_cast<double>(k) * rate / static_cast<double>(n)) - gain_1k;
      it->second[k] = std::pow(10.0, db / 20.0) / static_cast<double>(n);  // 1/n: FFTW's inverse is unscaled
    }
  }
  return it->second;
}

// x[begin, begin + count) filtered by the curve through one FFT of the next power of two (the
// zeros after the signal absorb the filter's spread); the result is the returned buffer's first
// count values, valid until the next transform of that size.
const double* curve_filtered(const std::vector<double>& x, long begin, long count, const Curve& curve, int rate) {
  const long n = next_pow2(count);
  detail::RealFft& fft = cached_fft(n, kCurveSlot);
  double* t = fft.time();
  std::copy(x.begin() + begin, x.begin() + begin + count, t);
  std::fill(t + count, t + n, 0.0);
  fft.forward();
  const std::vector<double>& gains = curve_gains(curve, n, rate);
  auto* f = fft.freq();
  for (long k = 0; k <= n / 2; ++k) f[k] *= gains[k];
  fft.inverse();
  return t;
}

// The samples plus the tail: the stretch the FFT filters work on.
long filtered_count(const Padded& s, const Layout& l) { return s.span - 2 * l.lead + l.tail; }

template <size_t N>
void run_cascade(const double* c, std::span<double> x) {
  std::array<double, N> w1{}, w2{};  // direct form II state per section
  for (double& v : x) {
    double y = v;
    for (size_t k = 0; k < N; ++k) {
      const double* s = c + 5 * k;
      const double w0 = y - s[3] * w1[k] - s[4] * w2[k];
      y = s[0] * w0 + s[1] * w1[k] + s[2] * w2[k];
      w2[k] = w1[k];
      w1[k] = w0;
    }
    v = y;
  }
}

}  // namespace

long next_pow2(long n) {
  long p = 1;
  while (p < n) p <<= 1;
  return p;
}

void biquad_cascade(std::span<const double> sections, std::span<double> x) {
  // Sample by sample through all sections: one pass over the data, the sections' recursions overlap.
  switch (sections.size() / 5) {
    case 1: return run_cascade<1>(sections.data(), x);
    case 8: return run_cascade<8>(sections.data(), x);
    case 12: return run_cascade<12>(sections.data(), x);
    default: throw std::logic_error("pesq: biquad_cascade supports 1, 8 or 12 sections");
  }
}

detail::RealFft& cached_fft(long n, int slot) {
  thread_local std::map<std::pair<long, int>, std::unique_ptr<detail::RealFft>> pool;
  auto& fft = pool[{n, slot}];
  if (!fft) fft = std::make_unique<detail::RealFft>(static_cast<size_t>(n), slot == kCurveSlot);
  return *fft;
}

double align_level(Padded& s, long longest_span, const Layout& l) {
  const long count = filtered_count(s, l);
  const double* band = curve_filtered(s.x, l.lead, count, kLevelBand, l.rate);
  double energy = 0.0;
  for (long i = 0; i < count; ++i) energy += band[i] * band[i];
  // Averaged over the longer signal's length, so a shorter signal is not scaled up for being short.
  const double power = energy / static_cast<double>(longest_span - 2 * l.lead + l.tail);
  if (power > 0.0) {
    const double gain = std::sqrt(kTargetPower / power);
    for (double& v : s.x) v *= gain;
  }
  return power;
}

void apply_input_filter(Padded& s, PesqMode mode, const Layout& l) {
  if (mode == PesqMode::narrowband) {
    const long count = filtered_count(s, l);
    const double* y = curve_filtered(s.x, l.lead, count, kIrsReceive, l.rate);
    std::copy(y, y + count, s.x.begin() + l.lead);
    return;
  }
  // Wideband: fade the first and last 15 samples in and out over 16 steps, then high-pass the
  // samples (not the padding, which stays zero).
  const long n = s.span - 2 * l.lead;
  double* first = s.x.data() + l.lead;
  for (long i = 0; i < 15 && i < n; ++i) {
    first[i] *= static_cast<double>(i + 1) / 16.0;
    first[n - 1 - i] *= static_cast<double>(i + 1) / 16.0;
  }
  biquad_cascade(kWidebandHighPass, std::span<double>(first, static_cast<size_t>(n)));
}

void alignment_copy(const Padded& s, Padded& a, const Layout& l) {
  // The alignment reads no further than the span, so the tail is left out.
  a.span = s.span;
  a.x.assign(s.x.begin(), s.x.begin() + s.span);
  const long n = s.span - 2 * l.lead;
  double* first = a.x.data() + l.lead;
  // The standard divides the samples' sum by the padded length: a slightly small mean.
  double sum = 0.0;
  for (long i = 0; i < n; ++i) sum += first[i];
  const double mean = sum / static_cast<double>(s.span);
  for (long i = 0; i < n; ++i) first[i] -= mean;
  // Fade over one envelope window at each end, so the edges do not read as onsets.
  for (long i = 0; i < l.window && i < n; ++i) {
    const double g = (0.5 + static_cast<double>(i)) / static_cast<double>(l.window);
    first[i] *= g;
    first[n - 1 - i] *= g;
  }
  // The leading zeros leave the filter at rest, so it starts with the samples.
  const std::span<double> filtered(first, static_cast<size_t>(s.span - l.lead));
  if (l.rate == 8000)
    biquad_cascade(kAlignFilter8k, filtered);
  else
    biquad_cascade(kAlignFilter16k, filtered);
}

}  // namespace masa::metrics::pesq_internal
