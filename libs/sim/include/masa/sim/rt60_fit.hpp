#pragma once
// Wall absorption for a target reverberation time: Sabine inversion for the start, then
// refinement until the T30 (or T20) measured on the simulated responses is within tolerance.
#include <span>

#include "masa/sim/decay.hpp"
#include "masa/sim/image_source.hpp"

namespace masa::sim {

struct Rt60FitOptions {
  double tolerance = 0.05;  // accepted relative error of the measured RT60
  double aim = 0.01;        // refinement stops once within this
  int max_iterations = 12;
  // Relative absorptivity of the walls (x0, x1, y0, y1, floor, ceiling): wall w absorbs
  // 1 - exp(-s * weight_w) for the common s found here. All ones = uniform absorption.
  WallArray weights{1, 1, 1, 1, 1, 1};
};

struct Rt60Fit {
  WallArray absorption{};
  double sabine_absorption = 0.0;  // the starting point (uniform Sabine inversion)
  DecayMeasurement measured;       // of the energy summed over the probe responses
  int iterations = 0;
};

// Probes are the responses from each probe source to probe_mic. Throws SceneError when the
// target cannot be reached (drier than fully absorbing walls allow, or not within tolerance).
Rt60Fit fit_absorption_to_rt60(const std::array<double, 3>& size, double target_rt60,
                               std::span<const Vec3> probe_sources, Vec3 probe_mic, const ImageSourceOptions& options,
                               const Rt60FitOptions& fit = {});

// The energy h^2 summed over the responses from each source to mic (for measure_decay_energy).
std::vector<double> probe_energy(const ShoeboxRoom& room, std::span<const Vec3> sources, Vec3 mic,
                                 const ImageSourceOptions& options);

}  // namespace masa::sim
