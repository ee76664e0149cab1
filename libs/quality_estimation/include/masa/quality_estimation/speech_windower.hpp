#pragma once
// The capture window of online quality assessment (onlinesqa): a stream of 16-kHz samples kept in
// a ring of one window, decided frame by frame by a voice-activity detector, and a window
// completed every `hop` samples, sample-accurately. What the agent does with a window (checks,
// the model, smoothing) is its own; the schedule and the speech share are here.
//
//   SpeechWindower w;
//   w.configure(48000, 24000, vad_params);  // allocates
//   w.push(samples, [&](size_t i) { ... w.speech_share() ... w.copy_window(dst) ... });
//   // i: index in `samples` of the sample that completed the window
#include <cstdint>
#include <span>
#include <vector>

#include "masa/voice_activity/voice_activity_detector.hpp"

namespace masa::quality {

class SpeechWindower {
 public:
  // window, hop: samples. Throws std::invalid_argument (the detector's, or a bad length).
  void configure(int window, int hop, const vad::VoiceActivityParams& vad);
  void reset();

  template <class OnWindow>
  void push(std::span<const float> x, OnWindow&& on_window) {
    for (size_t i = 0; i < x.size(); ++i) {
      ring_[static_cast<size_t>(received_ % window_)] = x[i];
      frame_[static_cast<size_t>(frame_fill_++)] = x[i];
      ++received_;
      if (frame_fill_ == frame_samples_) decide_frame();
      if (received_ == next_end_) {
        on_window(i);
        next_end_ += hop_;
      }
    }
  }

  // The last window in time order (window() samples).
  void copy_window(std::span<float> out) const;
  // The ring itself, in storage order: for checks that need no order (levels).
  std::span<const float> ring() const { return ring_; }
  // The share of the VAD frames lying wholly inside the last window that were speech.
  float speech_share() const;

  int window() const { return window_; }
  int hop() const { return hop_; }
  int frame_samples() const { return frame_samples_; }
  uint64_t frames_decided() const { return static_cast<uint64_t>(frames_done_); }
  uint64_t speech_frames() const { return speech_frames_; }

 private:
  void decide_frame();

  vad::VoiceActivityDetector vad_;
  int window_ = 0, hop_ = 0, frame_samples_ = 0, frame_fill_ = 0;
  std::vector<float> ring_, frame_;
  std::vector<uint8_t> decisions_;  // ring of the last frames' decisions
  int64_t received_ = 0, next_end_ = 0, frames_done_ = 0;
  uint64_t speech_frames_ = 0;
};

}  // namespace masa::quality
