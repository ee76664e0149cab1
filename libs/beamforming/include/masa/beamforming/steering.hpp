#pragma once
// Far-field steering weights for an L-point real FFT (bins 0..L/2): w_m[k] = exp(-j 2π f_k τ_m),
// τ_m = arrival time at mic m minus arrival time at mic0 for a source at azimuth θ
// (docs/design.md §10.1). conj(w_m[k]) · X_m[k] aligns mic m onto mic0.
#include <complex>
#include <span>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"

namespace masa::beamforming {

class SteeringTable {
 public:
  // Allocates the table; geometry must already be valid.
  void configure(const ArrayGeometry& array, int fft_size, double sample_rate);
  // Rebuilds every weight for azimuth theta_deg (degrees). No allocation.
  void steer(double theta_deg);

  double theta_deg() const { return theta_deg_; }
  int mics() const { return mics_; }
  int bins() const { return bins_; }
  // The bins() weights of one mic.
  std::span<const std::complex<float>> weights(int mic) const {
    return {table_.data() + static_cast<size_t>(mic) * static_cast<size_t>(bins_), static_cast<size_t>(bins_)};
  }
  // Relative delay τ_m in seconds for the current steering.
  double delay(int mic) const { return delays_[static_cast<size_t>(mic)]; }

 private:
  ArrayGeometry array_;
  int mics_ = 0;
  int bins_ = 0;
  int fft_size_ = 0;
  double sample_rate_ = 0.0;
  double theta_deg_ = 0.0;
  std::vector<double> delays_;
  std::vector<std::complex<float>> table_;  // mic-major: [mic][bin]
};

}  // namespace masa::beamforming
