#pragma once
// A streaming beamformer: multichannel 48 kHz blocks of N samples in, the target estimate (and
// optionally an interference estimate) out, delayed by exactly N samples. WOLA framing
// (wola.hpp) around a per-bin rule: the phase mask (phase_mask.hpp) or MVDR (mvdr.hpp).
//
//   Beamformer bf;
//   bf.configure(array, params);   // allocates, plans the FFTs
//   bf.steer(30.0);                // at a block boundary
//   bf.process(mics, out, interf); // every block; no allocation
#include <complex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/beamforming/mvdr.hpp"
#include "masa/beamforming/phase_mask.hpp"
#include "masa/beamforming/steering.hpp"
#include "masa/beamforming/wola.hpp"

namespace masa::beamforming {

inline constexpr int kMaxMics = 16;

enum class Method { PhaseMask, Mvdr };

struct BeamformerParams {
  Method method = Method::PhaseMask;
  bool interference = false;  // also estimate the interference (the *mix variants)
  // Phase mask only; MVDR's interference is always reference − target.
  InterferenceRule interference_rule = InterferenceRule::Complement;
  int hop = 1024;                // block length N; frames are 2N
  double sample_rate = 48000.0;
  double initial_doa_deg = 0.0;  // steering before the first steer()
  // Shift each mic's analysis window by the steered integer arrival delay (wola.hpp), so the
  // steered source fills every mic's window alike: the mean magnitude then matches the
  // reference mic's. false = every mic framed at the same samples (the reference code).
  bool align_windows = true;
  PhaseMaskParams phase;
  MvdrParams mvdr;
};

// Checks parameters and geometry together (2..16 mics). Returns an error text or nothing.
std::optional<std::string> validate(const BeamformerParams& params, const ArrayGeometry& array);

class Beamformer {
 public:
  // Throws std::invalid_argument with validate()'s text.
  void configure(const ArrayGeometry& array, const BeamformerParams& params);
  // Clears the frame history, the overlap tails and the MVDR covariance; keeps the steering.
  void reset();
  // Re-steers to theta_deg (any finite angle). Call between blocks. No allocation.
  void steer(double theta_deg);
  double steering_deg() const { return steering_.theta_deg(); }
  // One block: mics = M pointers to hop() samples each. target gets hop() samples;
  // interference too when it was configured (otherwise pass an empty span). No allocation.
  void process(std::span<const float* const> mics, std::span<float> target, std::span<float> interference = {});

  int mics() const { return steering_.mics(); }
  int hop() const { return params_.hop; }
  int latency_samples() const { return params_.hop; }
  const BeamformerParams& params() const { return params_; }
  // Bins accepted by the phase mask / beamformed by MVDR in the last block (diagnostics).
  int last_selected_bins() const { return last_selected_; }
  const SteeringTable& steering() const { return steering_; }

 private:
  BeamformerParams params_;
  SteeringTable steering_;
  WolaAnalysis analysis_;
  WolaSynthesis target_synth_, interf_synth_;
  MvdrBeamformer mvdr_;
  int last_selected_ = 0;
  int max_shift_ = 0;
  std::vector<int> shifts_;
};

}  // namespace masa::beamforming
