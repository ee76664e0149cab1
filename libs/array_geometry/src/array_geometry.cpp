#include "masa/array_geometry/array_geometry.hpp"

#include <cmath>

#include "masa/core/angles.hpp"

namespace masa {

double ArrayGeometry::distance(int a, int b) const {
  const auto& p = mics[static_cast<size_t>(a)];
  const auto& q = mics[static_cast<size_t>(b)];
  return std::sqrt((p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) + (p.z - q.z) * (p.z - q.z));
}

double ArrayGeometry::aperture() const {
  double d = 0.0;
  for (int a = 0; a < mic_count(); ++a)
    for (int b = a + 1; b < mic_count(); ++b) d = std::max(d, distance(a, b));
  return d;
}

MicPosition ArrayGeometry::centre() const {
  MicPosition c;
  if (mics.empty()) return c;
  for (const auto& m : mics) {
    c.x += m.x;
    c.y += m.y;
    c.z += m.z;
  }
  const double n = static_cast<double>(mics.size());
  return {c.x / n, c.y / n, c.z / n};
}

double ArrayGeometry::arrival_time(int mic, double azimuth_deg) const {
  const auto& p = mics[static_cast<size_t>(mic)];
  const MicPosition c = centre();
  const double t = deg_to_rad(azimuth_deg);
  return -((p.x - c.x) * std::cos(t) + (p.y - c.y) * std::sin(t)) / speed_of_sound;
}

std::optional<std::string> validate(const ArrayGeometry& array, int min_mics) {
  if (array.mic_count() < min_mics) {
    return "needs at least " + std::to_string(min_mics) + " mics, has " + std::to_string(array.mic_count());
  }
  if (!(array.speed_of_sound > 0.0) || !std::isfinite(array.speed_of_sound)) {
    return "speed_of_sound must be a positive number of m/s";
  }
  // Bounds that keep every lag in samples far inside an int (absurd values overflowed the
  // float-to-int conversions downstream): air and water, an array not a building.
  if (array.speed_of_sound < 100.0 || array.speed_of_sound > 2000.0) {
    return "speed_of_sound must be within [100, 2000] m/s";
  }
  for (int m = 0; m < array.mic_count(); ++m) {
    const auto& p = array.mics[static_cast<size_t>(m)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return "mic " + std::to_string(m) + " has a non-finite coordinate";
    }
    if (std::abs(p.x) > 10.0 || std::abs(p.y) > 10.0 || std::abs(p.z) > 10.0) {
      return "mic " + std::to_string(m) + " lies more than 10 m from the origin on an axis (coordinates are metres)";
    }
  }
  for (int a = 0; a < array.mic_count(); ++a) {
    for (int b = a + 1; b < array.mic_count(); ++b) {
      if (array.distance(a, b) < 1e-3) {
        return "mics " + std::to_string(a) + " and " + std::to_string(b) + " coincide (closer than 1 mm)";
      }
    }
  }
  return std::nullopt;
}

}  // namespace masa
