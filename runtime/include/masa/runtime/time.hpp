#pragma once
// Simulated/sample-clock time. Agents never read the wall clock; they ask their host.
#include <cstdint>

#include "masa/messages/messages.hpp"

namespace masa::rt {

inline constexpr int kSampleRate = msg::kSampleClockRate;  // capture rate, 48 kHz
inline constexpr int kBlockFrames = 1024;                  // capture block (21.33 ms)

struct TimePoint {
  int64_t sample = 0;  // input sample index at 48 kHz
  double seconds() const { return static_cast<double>(sample) / kSampleRate; }
  msg::Header header() const { return msg::Header{msg::sample_clock_to_time(sample), {}}; }
  friend auto operator<=>(const TimePoint&, const TimePoint&) = default;
};

inline int64_t seconds_to_samples(double s) {
  return static_cast<int64_t>(s * kSampleRate + (s >= 0 ? 0.5 : -0.5));
}

// One call of process(): the block [start, start + frames) of the input at 48 kHz.
struct Block {
  TimePoint start;
  int frames = kBlockFrames;
  TimePoint end() const { return TimePoint{start.sample + frames}; }
};

}  // namespace masa::rt
