#pragma once
// MVDR (minimum variance distortionless response, docs/design.md §10.4) per frequency bin with a recursively
// smoothed spatial covariance: R_k ← α R_k + (1 − α) x xᴴ, w = (R + λI)⁻¹a / (aᴴ(R + λI)⁻¹a),
// λ = diag_loading · tr(R)/M. The distortionless constraint keeps a source exactly in the
// steered direction (wᴴa = 1); bins outside [freq_min, freq_max] or too quiet get
// reject_gain · reference.
#include <complex>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "masa/beamforming/steering.hpp"

namespace masa::beamforming {

struct MvdrParams {
  double cov_smooth = 0.999;    // α; time constant 1/(1−α) frames (0.999: ~21 s at a 1024 hop)
  double diag_loading = 1e-3;   // λ relative to the mean diagonal of R
  double freq_min = 50.0;       // Hz
  double freq_max = 6000.0;     // Hz
  double mag_threshold = 1e-4;  // mean magnitude / L at or below this: rejected
  double reject_gain = 0.01;    // gain applied to the reference outside the band / when quiet
};

std::optional<std::string> validate(const MvdrParams& p, double sample_rate);

class MvdrBeamformer {
 public:
  // Allocates the per-bin covariance state.
  void configure(int mics, int fft_size, double sample_rate, const MvdrParams& params);
  void reset();
  // spectra as for phase_mask_spectra. Writes target for every bin; returns the number of
  // bins that were beamformed. No allocation.
  int process(std::span<const std::complex<float>> spectra, const SteeringTable& steering,
              std::span<std::complex<float>> target);
  // Bins where the loaded covariance could not be factored (should stay 0).
  uint64_t factor_failures() const { return factor_failures_; }
  int first_bin() const { return kmin_; }
  int last_bin() const { return kmax_; }

 private:
  int mics_ = 0, bins_ = 0, fft_size_ = 0, kmin_ = 1, kmax_ = 0;
  MvdrParams params_;
  std::vector<std::complex<double>> cov_;  // per band bin, M×M (full, row-major)
  std::vector<std::complex<double>> work_;  // Cholesky factor + solve vectors
  uint64_t factor_failures_ = 0;
};

}  // namespace masa::beamforming
