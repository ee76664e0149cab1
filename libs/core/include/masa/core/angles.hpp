#pragma once
// Azimuth conventions of docs/design.md §2.2: degrees, counter-clockwise positive, wrapped to (-180, 180].
#include <span>

namespace masa {

inline constexpr double kPi = 3.14159265358979323846;

constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

// Wraps any finite angle in degrees to (-180, 180].
double wrap180(double deg);

// Smallest absolute difference between two azimuths, in [0, 180].
double angular_distance(double a_deg, double b_deg);

// Signed difference a - b wrapped to (-180, 180].
double angular_difference(double a_deg, double b_deg);

// Circular mean of azimuths (optionally weighted); returns 0 for an empty or balanced set.
double circular_mean(std::span<const double> deg);
double circular_mean(std::span<const double> deg, std::span<const double> weights);

}  // namespace masa
