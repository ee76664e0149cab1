#pragma once
// The output side shared by the enhancer agents (demucs, demucsmix, lstmmask, lstmmaskmix):
// enhanced 16 kHz samples wait in a FIFO and go out in message_frames-sample /jackaudio_filtered
// messages, each stamped with the sample clock of the input sample it came from (the input
// messages' stamps are remembered in a ring). Sized once by configure(); nothing allocates after.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "masa/messages/messages.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class EnhancedStream {
 public:
  static constexpr int kRate = 16000;
  static constexpr int64_t kClockPerSample = msg::kSampleClockRate / kRate;  // 3

  // fifo_capacity: the most samples that can wait at once.
  void configure(int message_frames, size_t fifo_capacity) {
    message_frames_ = message_frames;
    fifo_.assign(fifo_capacity + static_cast<size_t>(message_frames), 0.0f);
    stamps_.assign(kStampRing, Stamp{});
    reset();
  }
  void reset() {
    received_ = 0;
    published_ = 0;
    count_ = 0;
    stamp_head_ = 0;
    std::fill(stamps_.begin(), stamps_.end(), Stamp{});
  }
  // An input message of `frames` samples stamped `stamp` arrived (call before its samples are
  // counted in).
  void note_input(const msg::Time& stamp, size_t frames) {
    stamps_[stamp_head_ % kStampRing] = Stamp{received_, msg::time_to_sample_clock(stamp)};
    ++stamp_head_;
    received_ += static_cast<int64_t>(frames);
  }
  int64_t received() const { return received_; }
  // Appends enhanced samples; their stream positions follow the ones pushed before.
  void push(std::span<const float> samples) {
    std::copy(samples.begin(), samples.end(), fifo_.begin() + static_cast<std::ptrdiff_t>(count_));
    count_ += samples.size();
  }
  // Publishes whole messages whose last sample lies before stream position `due`.
  void publish_ready(rt::Publisher<msg::JackAudio>& pub, int64_t due) {
    const auto mf = static_cast<size_t>(message_frames_);
    while (count_ >= mf && published_ + static_cast<int64_t>(mf) <= due) {
      message_.data.assign(std::span<const float>(fifo_.data(), mf));
      message_.size = static_cast<uint16_t>(mf);
      message_.header.stamp = msg::sample_clock_to_time(clock_of(published_));
      pub.publish(message_);
      published_ += static_cast<int64_t>(mf);
      count_ -= mf;
      std::copy(fifo_.begin() + static_cast<std::ptrdiff_t>(mf), fifo_.begin() + static_cast<std::ptrdiff_t>(mf + count_),
                fifo_.begin());
    }
  }

 private:
  struct Stamp {
    int64_t first_sample = -1;  // stream index (16 kHz) of the message's first sample
    int64_t clock = 0;          // its header stamp on the 48 kHz sample clock
  };
  static constexpr size_t kStampRing = 4096;

  // Sample clock of stream sample p, from the stamp of the input message that carried it.
  int64_t clock_of(int64_t p) const {
    const size_t n = std::min(stamp_head_, kStampRing);
    for (size_t k = 1; k <= n; ++k) {
      const Stamp& s = stamps_[(stamp_head_ - k) % kStampRing];
      if (s.first_sample <= p) return s.clock + (p - s.first_sample) * kClockPerSample;
    }
    const Stamp& oldest = stamps_[(stamp_head_ - n) % kStampRing];
    return oldest.clock + (p - oldest.first_sample) * kClockPerSample;
  }

  int message_frames_ = 1024;
  std::vector<float> fifo_;
  size_t count_ = 0;
  int64_t received_ = 0, published_ = 0;
  std::vector<Stamp> stamps_;
  size_t stamp_head_ = 0;
  msg::JackAudio message_;
};

}  // namespace masa::agents
