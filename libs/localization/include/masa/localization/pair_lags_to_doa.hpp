#pragma once
// The coherence test: do the pairs' lags agree on one direction, and which one?
//
// Each pair's lag gives two candidate azimuths (mic_pairs.hpp). For every candidate as an
// anchor, every other pair contributes its candidate nearest the anchor; the circular mean of
// those picks starts a Gauss-Newton fit of one azimuth to all pairs' delays (least squares,
// each pair weighted by its baseline squared, since delay noise in samples is about the same
// for every pair). The anchor whose fit leaves the smallest worst-pair disagreement wins.
//
// A pair's disagreement is the error of its pair angle (its angle to the baseline) that its
// delay implies, measured against the fitted azimuth: asin|measured cos(theta - psi) -
// cos(theta_fit - psi)| / |sin(theta_fit - psi)|, the sensitivity floored at its value 30° from
// end-fire (so a pair seeing the source end-on, where sub-sample delay errors are large angle
// errors, counts at most twice its delay error). The DOA is coherent when every pair's
// disagreement is at most `threshold_deg` (default 15°, the paper's ±15° on pair angles).
//
// Near field. A pair's delay tells the direction seen from the pair's midpoint, and the
// midpoints lie a few cm from the array origin, so a source 1.5 m away is seen from the origin
// up to ~4° off the far-field fit (parallax). With `near_field` on, the fitted far-field
// azimuth is refined by a Gauss-Newton fit of azimuth and inverse range rho (1/m, spherical
// wave from a point u(theta)/rho of the array frame) to all delays, with a Gaussian prior on
// rho (prior_range_m, prior_rho_sigma) that keeps it sane when the delays say little about
// range. The azimuth then is the one seen from the array origin, as the truth of every scene
// and docs/design.md §2.2 define it.
#include <span>
#include <vector>

#include "masa/localization/mic_pairs.hpp"
#include "masa/localization/spectra_to_gcc.hpp"

namespace masa::localization {

struct NearFieldParams {
  bool enabled = true;
  double prior_range_m = 1.5;     // the prior's centre, as a range
  double prior_rho_sigma = 0.35;  // its spread in 1/m
  double lag_sigma = 0.25;        // delay noise assumed per pair, samples
  double min_range_m = 0.3;
};

struct CoherentDoa {
  bool valid = false;
  double azimuth_deg = 0.0;   // the fitted azimuth, (-180, 180]
  double worst_deg = 180.0;   // largest pair-angle disagreement, degrees (far-field fit)
  double far_field_deg = 0.0; // the far-field fit's azimuth
  double range_m = 0.0;       // the near-field fit's range (0 = far field / not fitted)
};

class PairLagsToDoa {
 public:
  void configure(std::vector<MicPair> pairs, const NearFieldParams& near = {});  // allocates the scratch
  // Allocation-free.
  CoherentDoa operator()(std::span<const PairLag> lags, double threshold_deg);
  // The same with plain lags (samples), for tests.
  CoherentDoa from_lags(std::span<const double> lags, double threshold_deg);

 private:
  CoherentDoa solve(double threshold_deg);
  void refine_near_field(CoherentDoa& doa) const;

  std::vector<MicPair> pairs_;
  std::vector<double> cosine_;    // per pair, measured cos(theta - psi)
  std::vector<double> cand_;      // per pair, 2 candidates
  std::vector<double> weight_;
  std::vector<double> lag_;       // per pair, measured lag (samples)
  NearFieldParams near_;
};

}  // namespace masa::localization
