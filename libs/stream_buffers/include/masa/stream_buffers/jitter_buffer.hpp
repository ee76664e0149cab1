#pragma once
// The jitter buffer of the DDS→JACK bridge (docs/decisions.md D5): messages arrive in bursts, JACK takes
// a fixed block every period. Output starts once the buffer holds `target` samples (the
// start-up fill target), and starts again the same way after an underrun; a push beyond the
// capacity drops the oldest samples (an overrun). The counters say what was lost.
// configure() allocates; push/pull do not (they run in an agent's real-time path).
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace masa::buffers {

struct JitterBufferParams {
  size_t capacity = 48000;  // samples held at most (1 s at 48 kHz)
  size_t target = 24000;    // fill reached before output (re)starts
};

class JitterBuffer {
 public:
  void configure(const JitterBufferParams& p) {
    if (p.capacity == 0) throw std::invalid_argument("jitter buffer capacity must be positive");
    if (p.target > p.capacity) throw std::invalid_argument("jitter buffer target must not exceed its capacity");
    params_ = p;
    data_.assign(p.capacity, 0.0f);
    reset();
  }
  void reset() {
    head_ = fill_ = 0;
    playing_ = false;
  }

  void push(std::span<const float> x) {
    for (float v : x) {
      if (fill_ == params_.capacity) {  // full: the oldest sample goes
        head_ = head_ + 1 == params_.capacity ? 0 : head_ + 1;
        --fill_;
        ++dropped_samples_;
        if (!in_overrun_) ++overruns_;
        in_overrun_ = true;
      }
      size_t w = head_ + fill_;
      if (w >= params_.capacity) w -= params_.capacity;
      data_[w] = v;
      ++fill_;
    }
    in_overrun_ = false;
  }

  // Fills `out` completely: buffered samples while playing, zeros while (re)filling.
  void pull(std::span<float> out) {
    if (!playing_ && fill_ >= params_.target && fill_ > 0) playing_ = true;
    size_t i = 0;
    if (playing_) {
      const size_t n = out.size() < fill_ ? out.size() : fill_;
      for (; i < n; ++i) {
        out[i] = data_[head_];
        head_ = head_ + 1 == params_.capacity ? 0 : head_ + 1;
      }
      fill_ -= n;
      if (i < out.size()) {
        ++underruns_;
        playing_ = false;
      }
    }
    silence_samples_ += out.size() - i;
    for (; i < out.size(); ++i) out[i] = 0.0f;
  }

  size_t fill() const { return fill_; }
  bool playing() const { return playing_; }
  uint64_t underruns() const { return underruns_; }
  uint64_t overruns() const { return overruns_; }
  uint64_t dropped_samples() const { return dropped_samples_; }
  uint64_t silence_samples() const { return silence_samples_; }
  const JitterBufferParams& params() const { return params_; }

 private:
  JitterBufferParams params_;
  std::vector<float> data_;
  size_t head_ = 0, fill_ = 0;
  bool playing_ = false, in_overrun_ = false;
  uint64_t underruns_ = 0, overruns_ = 0, dropped_samples_ = 0, silence_samples_ = 0;
};

}  // namespace masa::buffers
