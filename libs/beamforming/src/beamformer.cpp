#include "masa/beamforming/beamformer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace masa::beamforming {

std::optional<std::string> validate(const BeamformerParams& params, const ArrayGeometry& array) {
  if (auto e = masa::validate(array, 2)) return "array '" + array.name + "': " + *e;
  if (array.mic_count() > kMaxMics) {
    return "array '" + array.name + "' has " + std::to_string(array.mic_count()) + " mics; at most " +
           std::to_string(kMaxMics) + " are supported";
  }
  if (params.hop <= 0) return "hop must be positive";
  if (!(params.sample_rate > 0.0)) return "sample_rate must be positive";
  if (!std::isfinite(params.initial_doa_deg)) return "initial_doa must be finite";
  if (params.method == Method::PhaseMask) return validate(params.phase);
  return validate(params.mvdr, params.sample_rate);
}

void Beamformer::configure(const ArrayGeometry& array, const BeamformerParams& params) {
  if (auto e = validate(params, array)) throw std::invalid_argument(*e);
  params_ = params;
  const int L = 2 * params.hop;
  steering_.configure(array, L, params.sample_rate);
  // Largest |arrival delay| relative to mic0, over every direction: |p_m - p_0| / c.
  double far = 0.0;
  for (int m = 1; m < array.mic_count(); ++m) far = std::max(far, array.distance(0, m));
  max_shift_ = params.align_windows ? std::min(params.hop, static_cast<int>(std::ceil(far / array.speed_of_sound * params.sample_rate)) + 1) : 0;
  shifts_.assign(static_cast<size_t>(array.mic_count()), 0);
  analysis_.configure(array.mic_count(), params.hop, max_shift_);
  target_synth_.configure(params.hop);
  if (params.interference) interf_synth_.configure(params.hop);
  if (params.method == Method::Mvdr) mvdr_.configure(array.mic_count(), L, params.sample_rate, params.mvdr);
  steer(params.initial_doa_deg);
  reset();
}

void Beamformer::steer(double theta_deg) {
  steering_.steer(theta_deg);
  if (max_shift_ == 0) return;
  for (int m = 0; m < steering_.mics(); ++m) {
    shifts_[static_cast<size_t>(m)] = static_cast<int>(std::lround(steering_.delay(m) * params_.sample_rate));
  }
  analysis_.set_shifts(shifts_);
}

void Beamformer::reset() {
  analysis_.reset();
  target_synth_.reset();
  if (params_.interference) interf_synth_.reset();
  if (params_.method == Method::Mvdr) mvdr_.reset();
  last_selected_ = 0;
}

void Beamformer::process(std::span<const float* const> mics, std::span<float> target, std::span<float> interference) {
  analysis_.push(mics);
  const auto spectra = analysis_.spectra();
  const auto y = target_synth_.spectrum();
  const bool mix = params_.interference && !interference.empty();
  if (params_.method == Method::PhaseMask) {
    last_selected_ = phase_mask_spectra(spectra, steering_, 2 * params_.hop, params_.phase, y,
                                        mix ? interf_synth_.spectrum() : std::span<std::complex<float>>{},
                                        params_.interference_rule);
  } else {
    last_selected_ = mvdr_.process(spectra, steering_, y);
    if (mix) {
      // Reference − target, bin by bin: after the (linear) synthesis the two outputs sum to the
      // delayed reference mic.
      const auto i = interf_synth_.spectrum();
      for (size_t k = 0; k < i.size(); ++k) i[k] = spectra[k] - y[k];
    }
  }
  target_synth_.emit(target);
  if (mix) interf_synth_.emit(interference);
}

}  // namespace masa::beamforming
