#pragma once
// Frame-by-frame voice activity of mono audio, decided by WebRTC's voice detector (the GMM
// sub-band classifier of libwebrtc-audio-processing, used through the AudioProcessing module's
// public VoiceDetection interface). One binary decision per 10 ms frame; no probability.
//
// configure() validates the parameters and creates the WebRTC object (allocates); reset()
// forgets the adapted noise model; process() takes exactly frame_samples() samples, allocates
// nothing and returns true when the frame holds voice.
//
// The detector tells speech from silence well, not speech from loud noise
// (docs/quality_estimation.md §5: white noise at -15 dBFS is "voice" at every likelihood).
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

namespace masa::vad {

// WebRTC's likelihood setting: how likely the caller expects voice to be. high calls the most
// frames voice, very_low the fewest; likelihood L decides frame for frame as the C VAD in mode
// 3 - L (docs/quality_estimation.md §5).
enum class Likelihood { very_low, low, moderate, high };

// "very_low", "low", "moderate", "high"; throws std::invalid_argument naming the choices.
Likelihood likelihood_from_string(const std::string& name);
const char* to_string(Likelihood l);

struct VoiceActivityParams {
  int sample_rate = 16000;  // 8000, 16000, 32000 or 48000 Hz
  int frame_ms = 10;        // the APM processes 10 ms frames only
  Likelihood likelihood = Likelihood::low;  // WebRTC's default
};

class VoiceActivityDetector {
 public:
  VoiceActivityDetector();
  ~VoiceActivityDetector();
  VoiceActivityDetector(VoiceActivityDetector&&) noexcept;
  VoiceActivityDetector& operator=(VoiceActivityDetector&&) noexcept;
  VoiceActivityDetector(const VoiceActivityDetector&) = delete;
  VoiceActivityDetector& operator=(const VoiceActivityDetector&) = delete;

  // Throws std::invalid_argument naming the parameter and what is accepted, or std::runtime_error
  // when WebRTC refuses the setting.
  void configure(const VoiceActivityParams& params);
  bool configured() const { return impl_ != nullptr; }
  const VoiceActivityParams& params() const { return params_; }
  // Samples per frame: sample_rate * frame_ms / 1000.
  int frame_samples() const { return frame_samples_; }

  // Back to the state right after configure() (the noise model starts over).
  void reset();

  // One frame of float samples in [-1, 1] (clamped; NaN/Inf count as 0). Returns true for voice.
  // Throws std::invalid_argument when frame.size() != frame_samples() or before configure().
  bool process(std::span<const float> frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  VoiceActivityParams params_;
  int frame_samples_ = 0;
};

}  // namespace masa::vad
