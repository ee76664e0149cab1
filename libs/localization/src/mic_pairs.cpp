#include "masa/localization/mic_pairs.hpp"

#include <algorithm>
#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::localization {

std::vector<MicPair> geometry_to_pairs(const ArrayGeometry& array, double sample_rate) {
  std::vector<MicPair> pairs;
  const MicPosition c = array.centre();
  for (int a = 0; a < array.mic_count(); ++a) {
    for (int b = a + 1; b < array.mic_count(); ++b) {
      const auto& pa = array.mics[static_cast<size_t>(a)];
      const auto& pb = array.mics[static_cast<size_t>(b)];
      const double dx = pb.x - pa.x, dy = pb.y - pa.y;
      const double d = std::hypot(dx, dy);
      if (d < kMinPairBaselineM) continue;
      MicPair p;
      p.a = a;
      p.b = b;
      p.baseline_deg = rad_to_deg(std::atan2(dy, dx));
      p.distance_m = d;
      p.max_lag = d * sample_rate / array.speed_of_sound;
      p.ax = pa.x - c.x;
      p.ay = pa.y - c.y;
      p.bx = pb.x - c.x;
      p.by = pb.y - c.y;
      pairs.push_back(p);
    }
  }
  return pairs;
}

std::optional<std::string> check_array_for_azimuth(const ArrayGeometry& array) {
  if (array.mic_count() < 3) {
    return "needs at least 3 mics to localize in azimuth, array '" + array.name + "' has " +
           std::to_string(array.mic_count());
  }
  if (auto err = validate(array, 3)) return "array '" + array.name + "': " + *err;
  const auto pairs = geometry_to_pairs(array, 48000.0);
  if (pairs.size() < 2) return "array '" + array.name + "': fewer than 2 mic pairs have a horizontal baseline of 1 cm or more";
  // Collinear mics leave a front/back ambiguity no pair can resolve.
  double best = 0.0;
  for (size_t i = 0; i < pairs.size(); ++i)
    for (size_t j = i + 1; j < pairs.size(); ++j)
      best = std::max(best, std::abs(std::sin(deg_to_rad(pairs[i].baseline_deg - pairs[j].baseline_deg))));
  if (best < 0.1) return "array '" + array.name + "': the mics are (nearly) collinear, so front and back cannot be told apart";
  return std::nullopt;
}

double azimuth_to_lag(const MicPair& pair, double azimuth_deg, double sample_rate, double speed_of_sound) {
  return pair.distance_m * std::cos(deg_to_rad(azimuth_deg - pair.baseline_deg)) * sample_rate / speed_of_sound;
}

double source_to_lag(const MicPair& p, double azimuth_rad, double w, double rho) {
  // (|s-a|^2 - |s-b|^2) / (|s-a| + |s-b|), scaled by rho top and bottom so rho = 0 is exact.
  const double ux = w * std::cos(azimuth_rad), uy = w * std::sin(azimuth_rad), uz2 = std::max(0.0, 1.0 - w * w);
  const double num = -2.0 * (ux * (p.ax - p.bx) + uy * (p.ay - p.by)) +
                     rho * (p.ax * p.ax + p.ay * p.ay - p.bx * p.bx - p.by * p.by);
  const double da = std::sqrt((ux - rho * p.ax) * (ux - rho * p.ax) + (uy - rho * p.ay) * (uy - rho * p.ay) + uz2);
  const double db = std::sqrt((ux - rho * p.bx) * (ux - rho * p.bx) + (uy - rho * p.by) * (uy - rho * p.by) + uz2);
  return num / (da + db) * (p.max_lag / p.distance_m);
}

}  // namespace masa::localization
