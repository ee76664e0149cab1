#pragma once
// A microphone array as plain data (docs/design.md §2.1: metres; x front, y left, z up; mic0 =
// phase reference). Directions are seen from the array's centre (the centroid of its mics),
// wherever the coordinates put their origin.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace masa {

inline constexpr double kSpeedOfSound = 343.0;  // m/s, the one shared constant (docs/design.md §2.3)

struct MicPosition {
  double x = 0.0, y = 0.0, z = 0.0;
};

struct ArrayGeometry {
  std::string name;
  std::vector<MicPosition> mics;
  double speed_of_sound = kSpeedOfSound;

  int mic_count() const { return static_cast<int>(mics.size()); }
  double distance(int a, int b) const;
  // Largest distance between any two mics, in metres.
  double aperture() const;
  // The centroid of the mics: the point every direction is seen from.
  MicPosition centre() const;
  // Far-field arrival time at mic m relative to the centre for a source at azimuth theta
  // (degrees, elevation 0): t_m = -((p_m - centre) . u) / c.
  double arrival_time(int mic, double azimuth_deg) const;
};

// Checks the geometry: at least min_mics mics, finite coordinates, no two mics closer than
// 1 mm, positive speed of sound. Returns an error text, or nothing when valid.
std::optional<std::string> validate(const ArrayGeometry& array, int min_mics = 2);

}  // namespace masa
