#include "masa/messages/messages.hpp"

namespace masa::msg {

Time sample_clock_to_time(int64_t sample) {
  int64_t sec = sample / kSampleClockRate;
  int64_t rem = sample % kSampleClockRate;
  if (rem < 0) {
    rem += kSampleClockRate;
    --sec;
  }
  // rem / 48000 s in ns, rounded: rem * 1e9 / 48000 = rem * 62500 / 3.
  const int64_t ns = (rem * 62500 + 1) / 3;
  return Time{static_cast<int32_t>(sec), static_cast<uint32_t>(ns)};
}

int64_t time_to_sample_clock(const Time& t) {
  const int64_t rem = (static_cast<int64_t>(t.nanosec) * 3 + 31250) / 62500;
  return static_cast<int64_t>(t.sec) * kSampleClockRate + rem;
}

}  // namespace masa::msg
