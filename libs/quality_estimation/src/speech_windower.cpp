#include "masa/quality_estimation/speech_windower.hpp"

#include <algorithm>
#include <stdexcept>

namespace masa::quality {

void SpeechWindower::configure(int window, int hop, const vad::VoiceActivityParams& vad) {
  if (window < 1 || hop < 1) throw std::invalid_argument("window and hop: at least one sample each");
  vad_.configure(vad);
  window_ = window;
  hop_ = hop;
  frame_samples_ = vad_.frame_samples();
  ring_.assign(static_cast<size_t>(window_), 0.0f);
  frame_.assign(static_cast<size_t>(frame_samples_), 0.0f);
  decisions_.assign(static_cast<size_t>(window_ / frame_samples_ + 4), 0);
  reset();
}

void SpeechWindower::reset() {
  received_ = 0;
  next_end_ = window_;
  frame_fill_ = 0;
  frames_done_ = 0;
  speech_frames_ = 0;
  std::fill(decisions_.begin(), decisions_.end(), 0);
}

void SpeechWindower::decide_frame() {
  const bool speech = vad_.process(frame_);
  decisions_[static_cast<size_t>(frames_done_ % static_cast<int64_t>(decisions_.size()))] = speech ? 1 : 0;
  ++frames_done_;
  frame_fill_ = 0;
  if (speech) ++speech_frames_;
}

void SpeechWindower::copy_window(std::span<float> out) const {
  const size_t start = static_cast<size_t>(received_ % window_);
  std::copy(ring_.begin() + static_cast<std::ptrdiff_t>(start), ring_.end(), out.begin());
  std::copy(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(start),
            out.begin() + static_cast<std::ptrdiff_t>(window_ - static_cast<int>(start)));
}

float SpeechWindower::speech_share() const {
  // Before a whole window has arrived only the frames so far exist (the division must not see a
  // negative numerator: it rounds toward zero, and a negative frame has no ring slot).
  const int64_t first = std::max<int64_t>(0, received_ - window_ + frame_samples_ - 1) / frame_samples_;
  const int64_t last = received_ / frame_samples_;  // exclusive; every frame before it is decided
  if (last <= first) return 0.0f;
  int64_t speech = 0;
  const auto n = static_cast<int64_t>(decisions_.size());
  for (int64_t f = first; f < last; ++f) speech += decisions_[static_cast<size_t>(f % n)];
  return static_cast<float>(static_cast<double>(speech) / static_cast<double>(last - first));
}

}  // namespace masa::quality
