#pragma once
// Phase-based binary frequency masking (docs/design.md §10.2): a bin belongs to the steered source when the
// steering-compensated mic phases agree. Output magnitude = mean mic magnitude, output phase =
// the reference mic's; rejected bins are attenuated by mag_mult, not removed.
#include <complex>
#include <optional>
#include <span>
#include <string>

#include "masa/beamforming/steering.hpp"

namespace masa::beamforming {

struct PhaseMaskParams {
  double min_phase_deg = 20.0;  // accept when the mean pairwise phase difference is below this
  double mag_mult = 0.1;        // gain of rejected (and too quiet) bins
  double mag_threshold = 1e-4;  // bins whose mean magnitude / L is at or below this are rejected
};

std::optional<std::string> validate(const PhaseMaskParams& p);

// What the interference spectrum holds (mix variant).
enum class InterferenceRule {
  Complement,   // reference − target on every bin: target + interference = reference exactly
  RejectedBins  // the reference bin where rejected, 0 where accepted (the reference code's rule)
};

// spectra: mics × bins, mic-major (WolaAnalysis::spectra()), unnormalised L-point FFT bins
// 0..L/2. Writes target (and interference when not empty). Bin 0 (DC) passes the reference
// unchanged. Returns the number of accepted bins. No allocation.
int phase_mask_spectra(std::span<const std::complex<float>> spectra, const SteeringTable& steering, int fft_size,
                       const PhaseMaskParams& params, std::span<std::complex<float>> target,
                       std::span<std::complex<float>> interference = {},
                       InterferenceRule rule = InterferenceRule::Complement);

}  // namespace masa::beamforming
