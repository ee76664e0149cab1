#include "masa/localization/sound_localizer.hpp"

#include <cmath>
#include <stdexcept>

namespace masa::localization {

std::optional<std::string> validate(const SoundLocParams& p) {
  if (!(p.gcc.freq_min >= 0.0) || !(p.gcc.freq_max > p.gcc.freq_min)) return "freq_min must be below freq_max";
  if (p.gcc.freq_max > p.gcc.sample_rate / 2) return "freq_max must not exceed the Nyquist frequency";
  if (!(p.gcc_threshold >= 0.0 && p.gcc_threshold <= 1.0)) return "gcc_threshold must be in [0, 1]";
  if (!(p.coherence_deg > 0.0 && p.coherence_deg <= 90.0)) return "coherence threshold must be in (0, 90] degrees";
  if (auto err = validate(p.fit)) return err;
  if (p.mask_range_bins < 0) return "mask range must be >= 0 bins";
  if (p.tracker.max_sources < 1 || p.tracker.max_sources > 16) return "max_sources must be in [1, 16]";
  if (p.tracker.history_length < 1) return "history_length must be >= 1";
  if (p.tracker.min_cluster_size < 1 || p.tracker.min_cluster_size > p.tracker.history_length) {
    return "min_cluster_size must be in [1, history_length]";
  }
  if (!(p.tracker.kalman.measurement_var > 0.0) || !(p.tracker.kalman.acceleration_var >= 0.0)) {
    return "Kalman variances must be positive";
  }
  if (!(p.tracker.kalman.huber_deg >= 0.0)) {
    return "kalman_huber must be >= 0 degrees";
  }
  return std::nullopt;
}

void SoundLocalizer::configure(const SoundLocParams& params, const ArrayGeometry& array) {
  if (auto err = validate(params)) throw std::invalid_argument(*err);
  if (auto err = check_array_for_azimuth(array)) throw std::invalid_argument(*err);
  params_ = params;
  channels_ = array.mic_count();
  auto pairs = geometry_to_pairs(array, params.gcc.sample_rate);
  gcc_.configure(params.gcc, channels_, pairs);
  coherence_.configure(pairs, params.fit);
  gate_.configure(params.gate);
  tracker_.configure(params.tracker);
}

void SoundLocalizer::reset() {
  gcc_.reset();
  gate_.reset();
  tracker_.reset();
}

int SoundLocalizer::set_mask(std::span<const float> frequencies_hz) {
  return gcc_.set_mask(frequencies_hz, params_.mask_range_bins);
}

BlockOutcome SoundLocalizer::process(std::span<const float* const> channels, int frames, double t_s) {
  BlockOutcome out;
  for (int c = 0; c < channels_ && out.finite; ++c) {
    const float* x = channels[static_cast<size_t>(c)];
    for (int n = 0; n < frames; ++n) {
      if (!std::isfinite(x[n])) {
        out.finite = false;
        break;
      }
    }
  }
  if (!out.finite) {
    tracker_.advance(t_s);
    return out;
  }
  gcc_.analyse_spectra(channels, frames);
  out.gate_open = gate_.update(gcc_.band_power(), frames / params_.gcc.sample_rate);
  if (out.gate_open) {
    gcc_.spectra_to_lags();
    double sum = 0.0;
    for (const auto& l : gcc_.lags()) sum += l.peak;
    out.mean_peak = gcc_.lags().empty() ? 0.0 : sum / static_cast<double>(gcc_.lags().size());
    out.peak_ok = out.mean_peak >= params_.gcc_threshold;
    if (out.peak_ok) {
      const CoherentDoa doa = coherence_(gcc_.lags(), params_.coherence_deg);
      out.worst_deg = doa.worst_deg;
      out.azimuth_deg = doa.azimuth_deg;
      out.elevation_deg = doa.elevation_deg;
      out.coherent = doa.valid;
      if (doa.valid) {
        tracker_.add(doa.azimuth_deg, t_s);
        return out;
      }
    }
  }
  tracker_.advance(t_s);
  return out;
}

}  // namespace masa::localization
