#pragma once
// soundloc's whole per-block pipeline (docs/design.md §9 with docs/decisions.md D2, D3):
//   block → finite check → spectra (masked, 1–4 kHz) → energy gate → GCC-PHAT per pair →
//   peak test → coherence test → history / k-means / Kalman tracks.
// configure() validates and allocates; process() allocates nothing, locks nothing.
#include <optional>
#include <span>
#include <string>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/localization/doa_tracker.hpp"
#include "masa/localization/energy_gate.hpp"
#include "masa/localization/pair_lags_to_doa.hpp"
#include "masa/localization/spectra_to_gcc.hpp"

namespace masa::localization {

struct SoundLocParams {
  GccParams gcc;
  // Analysed blocks whose mean normalised GCC-PHAT peak over the pairs is below this are
  // rejected (the reference's gcc_th = 100 of 256 bins is 0.39 on this scale).
  double gcc_threshold = 0.1;
  double coherence_deg = 15.0;  // see pair_lags_to_doa.hpp
  DoaFitParams fit;
  // ±bins (of 23.4 Hz) ignored around each /doafrequencies entry. The reference uses 2; 4 also
  // covers the horn partials the class list misses by 40–60 Hz (pitch spread, weak harmonics
  // between the listed peaks): docs/results/freqselect.md, the horn-capture table.
  int mask_range_bins = 4;
  EnergyGateParams gate;
  TrackerParams tracker;
};

// Why params cannot be used, or nothing.
std::optional<std::string> validate(const SoundLocParams& params);

struct BlockOutcome {
  bool finite = true;     // false: the block held NaN/Inf and was skipped
  bool gate_open = false;
  bool peak_ok = false;
  bool coherent = false;  // a DOA entered the history
  double azimuth_deg = 0.0;
  double mean_peak = 0.0;
  double worst_deg = 180.0;
  double elevation_deg = 0.0;
};

class SoundLocalizer {
 public:
  // Throws std::invalid_argument with a message naming what is wrong.
  void configure(const SoundLocParams& params, const ArrayGeometry& array);
  void reset();
  // Replaces the frequency mask; returns how many entries were ignored (NaN, < 0, > Nyquist).
  int set_mask(std::span<const float> frequencies_hz);
  // One block: channels[c] holds `frames` samples of mic c; t_s is the block's end time.
  BlockOutcome process(std::span<const float* const> channels, int frames, double t_s);

  const DoaTracker& tracker() const { return tracker_; }
  const GccPhat& gcc() const { return gcc_; }
  const EnergyGate& gate() const { return gate_; }
  const SoundLocParams& params() const { return params_; }
  int channels() const { return channels_; }

 private:
  SoundLocParams params_;
  int channels_ = 0;
  GccPhat gcc_;
  PairLagsToDoa coherence_;
  EnergyGate gate_;
  DoaTracker tracker_;
};

}  // namespace masa::localization
