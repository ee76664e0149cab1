#pragma once
// The coherence test: do the pairs' lags agree on one direction, and which one?
//
// Model (docs/design.md §2.2, §9.3). Directions are seen from the array's centre. A planar
// array hears a source at azimuth θ and elevation φ through the in-plane vector
// v = cos φ · u(θ): in the far field the lag of pair (a, b) is g_ab · v, with
// g_ab = (b − a)·fs/c (samples). Elevation shortens v but does not turn it, so the azimuth is
// atan2(v), whatever the talker's height; the array cannot tell φ from −φ.
//
// Fit. v is the least-squares solution of the pairs' lags (one 2 × 2 system, no search and no
// front/back ambiguity); |v| = cos φ is then clamped to [cos(max_elevation), 1] (a longer v
// cannot be physical, a much shorter one is a talker overhead or noise). With `near_field` on,
// (θ, cos φ) are refined by Gauss-Newton on the spherical-wave lags of a source `range_m` from
// the centre: curvature biases a far-field fit by up to ~1° per metre⁻¹ of inverse range on the
// shipped triangles, and three mics give two independent lags, too few to fit range as well as
// elevation, so range is assumed (the error left is proportional to 1/r − 1/range_m).
//
// Coherence. A pair's disagreement is the error of its pair angle that its lag residual implies
// at the fitted direction: asin(|residual| / max_lag) / max(cos φ·|sin(θ − ψ)|, 0.5), the
// sensitivity floored at its value 30° from end-fire (a pair seeing the source end-on, where
// sub-sample delay errors are large angle errors, counts at most twice its delay error). Three
// mics leave one redundant lag (the loop τ01 + τ12 + τ20 = 0) and the clamp on |v|; more mics
// leave more. The DOA is coherent when every pair's disagreement is at most `threshold_deg`
// (default 15°, the paper's ±15° on pair angles).
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "masa/localization/mic_pairs.hpp"
#include "masa/localization/spectra_to_gcc.hpp"

namespace masa::localization {

struct DoaFitParams {
  bool near_field = true;          // refine for the curvature of a source range_m away
  double range_m = 1.5;            // the range assumed by the near-field refinement
  double max_elevation_deg = 45.0; // |elevation| above this is clamped (and shows as disagreement)
};

// Why params cannot be used, or nothing.
std::optional<std::string> validate(const DoaFitParams& params);

struct CoherentDoa {
  bool valid = false;
  double azimuth_deg = 0.0;    // the fitted azimuth, (-180, 180], seen from the array centre
  double elevation_deg = 0.0;  // |elevation| of the fit, [0, max_elevation]
  double worst_deg = 180.0;    // largest pair-angle disagreement, degrees
  double far_field_deg = 0.0;  // the far-field least-squares azimuth
};

class PairLagsToDoa {
 public:
  // Allocates the scratch. Throws std::invalid_argument when the pairs cannot fix a direction
  // (fewer than 2, or all parallel) or params are bad.
  void configure(std::vector<MicPair> pairs, const DoaFitParams& params = {});
  // Allocation-free.
  CoherentDoa operator()(std::span<const PairLag> lags, double threshold_deg);
  // The same with plain lags (samples), for tests.
  CoherentDoa from_lags(std::span<const double> lags, double threshold_deg);

 private:
  CoherentDoa solve(double threshold_deg);

  std::vector<MicPair> pairs_;
  std::vector<double> lag_;       // per pair, measured lag (samples)
  std::vector<double> gx_, gy_;   // per pair, its baseline b - a in samples (lag = g . v)
  DoaFitParams params_;
  double inv_[3] = {0, 0, 0};  // inverse of sum g g^T: xx, xy, yy
  double min_horizontal_ = 0.0;
  double rho_ = 0.0;  // 1 / range_m, or 0 for the far field
};

}  // namespace masa::localization
