#pragma once
// Agents that exist only for tests: pass-through, tone source, recording sink, a two-agent
// feedback loop, and a timer probe. Registered under names starting with "test_".
#include <vector>

#include "masa/runtime/registry.hpp"

namespace masa::test {

// Copies its input to its output (same rate, same channels).
class Passthrough : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void process(const rt::Block&) override;
  rt::AudioInput* in = nullptr;
  rt::AudioOutput* out = nullptr;
};

// A sine of `frequency` Hz at 48 kHz, one channel; no inputs.
class Tone : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void process(const rt::Block&) override;
  rt::AudioOutput* out = nullptr;
  double frequency = 440.0;
  double amplitude = 0.5;
  int64_t n = 0;
};

// Records whatever arrives at its 16 kHz mono input (test-only: allocates freely).
class Sink16k : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void process(const rt::Block&) override;
  rt::AudioInput* in = nullptr;
  std::vector<float> received;
};

// Feedback loop, agent A: every block publishes x = gain * b + offset on /a, where b is the
// last value received on /b (0 before any). Records what it published.
class LoopA : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  // Reserves the recordings so the real-time allocation test sees only the runtime's own.
  void configure(const rt::ConfigureContext&) override {
    published.reserve(1 << 16);
    received_at.reserve(1 << 16);
  }
  void process(const rt::Block&) override;
  rt::Publisher<msg::Float32>* pub = nullptr;
  double gain = 0.5, offset = 1.0;
  float last_b = 0.0f;
  std::vector<float> published;
  std::vector<int64_t> received_at;  // delivery sample of each /b message
};

// Agent B: republishes every /a value on /b at once (from the callback).
class LoopB : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  rt::Publisher<msg::Float32>* pub = nullptr;
};

// Records the sample clock of every timer firing.
class TimerProbe : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void configure(const rt::ConfigureContext&) override;
  double period = 0.1;
  rt::Timer* timer = nullptr;
  std::vector<int64_t> fired;
};

}  // namespace masa::test
