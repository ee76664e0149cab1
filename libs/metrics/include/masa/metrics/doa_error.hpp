#pragma once
// DOA error of an azimuth stream against the truth over a time window.
// The estimate is a sequence of messages (time, azimuth) held piecewise-constant from each
// message to the next (undefined before the first). The truth is a list of (time, azimuth)
// knots, linear in between along the shorter arc, held constant outside the knots.
// Both are sampled on a uniform grid of `step_s` over [t0, t1) (grid points at t0 + (k+0.5) step).
#include <span>
#include <vector>

#include "masa/metrics/stoi.hpp"  // MetricError

namespace masa::metrics {

struct TimedAngle {
  double t = 0.0;    // seconds
  double deg = 0.0;  // azimuth, degrees
};

struct DoaErrorParams {
  double t0 = 0.0, t1 = 0.0;   // window, seconds (t1 > t0)
  double step_s = 0.001;       // grid step
  double within_deg = 5.0;     // "share of time within ±within_deg"
};

struct DoaErrorResult {
  double mean_abs_deg = 0.0;     // mean |wrap180(est - truth)| over grid points with an estimate
  double median_abs_deg = 0.0;   // median of the same (mean of the two middle values for an even count)
  double within_share = 0.0;     // share of the whole window with an estimate within ±within_deg
  double coverage = 0.0;         // share of the window with an estimate at all
  int points = 0;                // grid points with an estimate
};

// Interpolated truth azimuth at time t (wrapped to (-180, 180]).
double truth_azimuth_at(std::span<const TimedAngle> knots, double t);

// Messages must be in non-decreasing time order; throws MetricError otherwise, on an empty
// truth, or on a bad window. When no estimate falls into the window, mean/median are NaN.
DoaErrorResult doa_error(std::span<const TimedAngle> estimates, std::span<const TimedAngle> truth, const DoaErrorParams& params);

}  // namespace masa::metrics
