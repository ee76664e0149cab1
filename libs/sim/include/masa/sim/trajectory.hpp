#pragma once
// Azimuth over time of a source on a circle around the array: [t, degrees] knots, linear in
// between (in the degrees as written, so [[0, 170], [10, 190]] passes through 180), held
// before the first and after the last knot.
#include <utility>
#include <vector>

namespace masa::sim {

struct AzimuthKnot {
  double t = 0.0;    // seconds
  double deg = 0.0;  // azimuth (docs/design.md §2.2)
};

double azimuth_at(const std::vector<AzimuthKnot>& knots, double t);
bool is_moving(const std::vector<AzimuthKnot>& knots);

// The knots as truth.json gives them: wrapped to (-180, 180], with knots added so consecutive
// ones differ by at most 90 degrees (the shortest-arc interpolation then follows the path),
// starting at 0 and ending at duration.
std::vector<AzimuthKnot> truth_knots(const std::vector<AzimuthKnot>& knots, double duration_s);

}  // namespace masa::sim
