#pragma once
// The coherence test: do the pairs' lags agree on one direction, and which one?
//
// Each pair's lag gives two candidate azimuths (mic_pairs.hpp). For every candidate as an
// anchor, every other pair contributes its candidate nearest the anchor; the circular mean of
// those picks starts a Gauss-Newton fit of one azimuth to all pairs' delays (least squares,
// each pair weighted by its baseline squared, since delay noise in samples is about the same
// for every pair). The anchor whose fit leaves the smallest worst-pair disagreement wins.
//
// A pair's disagreement is |measured cos(theta - psi) - cos(theta_fit - psi)|: the delay error
// in units of the pair's largest delay. It is expressed as the angle whose sine it is, i.e. the
// turn that would cause it at broadside, where a pair is most sensitive. The DOA is coherent
// when every pair's disagreement is at most `threshold_deg` (default 15°). Near a pair's end-fire
// the same delay error is a larger angle error, so judging delays rather than raw pair angles
// keeps end-fire pairs from failing the test for sub-sample errors.
#include <span>
#include <vector>

#include "masa/localization/mic_pairs.hpp"
#include "masa/localization/spectra_to_gcc.hpp"

namespace masa::localization {

struct CoherentDoa {
  bool valid = false;
  double azimuth_deg = 0.0;   // the fitted azimuth, (-180, 180]
  double worst_deg = 180.0;   // largest pair disagreement, broadside-equivalent degrees
};

class PairLagsToDoa {
 public:
  void configure(std::vector<MicPair> pairs);  // allocates the scratch
  // Allocation-free.
  CoherentDoa operator()(std::span<const PairLag> lags, double threshold_deg);
  // The same with plain lags (samples), for tests.
  CoherentDoa from_lags(std::span<const double> lags, double threshold_deg);

 private:
  CoherentDoa solve(double threshold_deg);

  std::vector<MicPair> pairs_;
  std::vector<double> cosine_;    // per pair, measured cos(theta - psi)
  std::vector<double> cand_;      // per pair, 2 candidates
  std::vector<double> weight_;
};

}  // namespace masa::localization
