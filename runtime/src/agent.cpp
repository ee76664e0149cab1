#include "masa/runtime/agent.hpp"

#include <cmath>

namespace masa::rt {

int max_frames_per_block(int rate) {
  // A resampler may hand over a few frames more than the average in one block.
  return static_cast<int>(std::ceil(static_cast<double>(kBlockFrames) * rate / kSampleRate)) + 64;
}

void AudioBuffer::allocate(int channels) {
  channels_ = channels;
  max_frames_ = max_frames_per_block(spec_.rate);
  data_.assign(static_cast<size_t>(channels) * static_cast<size_t>(max_frames_), 0.0f);
  frames_ = 0;
}

AudioInput& Declaration::audio_input(std::string name, AudioPortSpec spec) {
  inputs_.push_back(std::make_unique<AudioInput>(std::move(name), std::move(spec)));
  return *inputs_.back();
}

AudioOutput& Declaration::audio_output(std::string name, AudioPortSpec spec) {
  outputs_.push_back(std::make_unique<AudioOutput>(std::move(name), std::move(spec)));
  return *outputs_.back();
}

Timer& Declaration::timer(std::string name, std::string doc, double period_s, std::function<void(TimePoint)> cb) {
  timers_.emplace_back(std::move(name), std::move(doc), period_s, std::move(cb));
  return timers_.back();
}

Counter& Declaration::counter(std::string name, std::string doc) {
  counters_.emplace_back(std::move(name), std::move(doc));
  return counters_.back();
}

Warning& Declaration::warning(std::string name, std::string text) {
  warnings_.emplace_back(std::move(name), std::move(text));
  return warnings_.back();
}

ParamDecl* Declaration::find_param(const std::string& name) {
  for (auto& p : params_)
    if (p.name() == name) return &p;
  return nullptr;
}

}  // namespace masa::rt
