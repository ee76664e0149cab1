#pragma once
// Microphone pairs from an array's geometry, and the lag a source gives a pair.
//
// Positions are taken relative to the array's centre (the centroid of its mics), the point
// directions are seen from (docs/design.md §2.2). Far field, elevation 0: the delay of mic a
// behind mic b is tau_ab = t_a - t_b = d * cos(theta - psi) / c, where psi is the azimuth of
// the vector from a to b in the xy plane and d its length.
#include <optional>
#include <string>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"

namespace masa::localization {

struct MicPair {
  int a = 0, b = 0;           // channel indices; the pair's lag is t_a - t_b
  double baseline_deg = 0.0;  // psi: azimuth of the vector from mic a to mic b (xy plane)
  double distance_m = 0.0;    // length of that vector in the xy plane
  double max_lag = 0.0;       // distance_m * fs / c: the largest physical lag, samples
  double ax = 0.0, ay = 0.0, bx = 0.0, by = 0.0;  // the mics' xy positions relative to the array centre
};

// Lag (samples, a behind b) of a source at azimuth_rad, horizontal share w = cos(elevation) and
// inverse range rho (1/m) from the array centre, spherical wave: (|s - a| - |s - b|)·fs/c with
// s = (w·u(theta), sqrt(1 - w²))/rho, mics in the plane of the centre. rho = 0 is the far
// field, where the lag is w times the in-plane one.
double source_to_lag(const MicPair& pair, double azimuth_rad, double w, double rho);

// Pairs shorter than this in the xy plane (e.g. one mic above another) cannot see azimuth.
inline constexpr double kMinPairBaselineM = 0.01;

// Every pair a < b with a usable horizontal baseline.
std::vector<MicPair> geometry_to_pairs(const ArrayGeometry& array, double sample_rate);

// Why the array cannot localize in azimuth (fewer than 3 mics, coincident mics, collinear
// mics, no horizontal baseline), or nothing when it can.
std::optional<std::string> check_array_for_azimuth(const ArrayGeometry& array);

// Lag (samples, a behind b) expected for a source at azimuth_deg.
double azimuth_to_lag(const MicPair& pair, double azimuth_deg, double sample_rate, double speed_of_sound);

}  // namespace masa::localization
