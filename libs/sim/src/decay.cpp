#include "masa/sim/decay.hpp"

#include <algorithm>

namespace masa::sim {

std::vector<double> energy_decay_curve_db(std::span<const double> energy) {
  std::vector<double> edc(energy.size());
  double acc = 0.0;
  for (size_t i = energy.size(); i-- > 0;) {
    acc += energy[i];
    edc[i] = acc;
  }
  const double total = acc;
  for (double& v : edc) v = (total > 0.0 && v > 0.0) ? 10.0 * std::log10(v / total) : -INFINITY;
  return edc;
}

namespace {

// First index where the curve is at or below level (dB), or npos.
size_t crossing(const std::vector<double>& edc, double level) {
  for (size_t i = 0; i < edc.size(); ++i)
    if (edc[i] <= level) return i;
  return static_cast<size_t>(-1);
}

// Least-squares slope (dB per sample) of edc over [a, b].
double slope(const std::vector<double>& edc, size_t a, size_t b) {
  const double n = static_cast<double>(b - a + 1);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = a; i <= b; ++i) {
    const double x = static_cast<double>(i - a), y = edc[i];
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double den = n * sxx - sx * sx;
  return den > 0 ? (n * sxy - sx * sy) / den : 0.0;
}

double decay_time(const std::vector<double>& edc, double from_db, double to_db, int fs) {
  const size_t a = crossing(edc, from_db), b = crossing(edc, to_db);
  if (a == static_cast<size_t>(-1) || b == static_cast<size_t>(-1) || b <= a + 1) return DecayMeasurement::kNaN;
  // The curve must keep falling after `to_db` for a while, or the response was cut short.
  const double s = slope(edc, a, b);
  if (!(s < 0)) return DecayMeasurement::kNaN;
  return -60.0 / s / fs;
}

}  // namespace

DecayMeasurement measure_decay_energy(std::span<const double> energy, int fs) {
  DecayMeasurement m;
  const std::vector<double> edc = energy_decay_curve_db(energy);
  if (edc.empty() || !std::isfinite(edc[0])) return m;
  // The dynamic range: how far the energy envelope falls from its loudest 10 ms to the last
  // 10 ms of the response. Where the response is cut short the curve bends down early, so a
  // fit to -35 dB needs about 10 dB more than that.
  const size_t win = std::max<size_t>(1, static_cast<size_t>(0.01 * fs));
  double loudest = 0.0, last = 0.0;
  {
    double acc = 0.0;
    for (size_t i = 0; i < energy.size(); ++i) {
      acc += energy[i];
      if (i >= win) acc -= energy[i - win];
      loudest = std::max(loudest, acc);
    }
    for (size_t i = energy.size() > win ? energy.size() - win : 0; i < energy.size(); ++i) last += energy[i];
  }
  m.dynamic_range_db = last > 0 ? 10.0 * std::log10(loudest / last) : 300.0;
  m.edt = decay_time(edc, 0.0, -10.0, fs);
  // Start of the fit at the first sample of the sound (the curve is flat at 0 dB before it).
  if (m.dynamic_range_db >= 25.0 + 10.0) m.t20 = decay_time(edc, -5.0, -25.0, fs);
  if (m.dynamic_range_db >= 35.0 + 10.0) m.t30 = decay_time(edc, -5.0, -35.0, fs);
  return m;
}

DecayMeasurement measure_decay(std::span<const float> rir, int fs) {
  std::vector<double> e(rir.size());
  for (size_t i = 0; i < rir.size(); ++i) e[i] = static_cast<double>(rir[i]) * rir[i];
  return measure_decay_energy(e, fs);
}

}  // namespace masa::sim
