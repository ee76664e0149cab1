#pragma once
// Reverberation time of an impulse response (ISO 3382-1 style): Schroeder backward
// integration, then a least-squares line through the energy decay curve between -5 dB and
// -25 dB (T20) or -35 dB (T30), extrapolated to 60 dB.
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace masa::sim {

struct DecayMeasurement {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double edt = kNaN;  // early decay time (0 to -10 dB), extrapolated to 60 dB
  double t20 = kNaN;
  double t30 = kNaN;
  double dynamic_range_db = 0.0;  // how far the curve falls before the response ends
  // T30 when the curve reaches -35 dB, else T20 (NaN when neither can be measured).
  double rt60() const { return std::isfinite(t30) ? t30 : t20; }
};

// Schroeder energy decay curve in dB re the total energy (first value 0 dB).
std::vector<double> energy_decay_curve_db(std::span<const double> energy);

// Of one response.
DecayMeasurement measure_decay(std::span<const float> rir, int sample_rate);
// Of an energy envelope h^2 (summed over several responses for a spatial average).
DecayMeasurement measure_decay_energy(std::span<const double> energy, int sample_rate);

}  // namespace masa::sim
