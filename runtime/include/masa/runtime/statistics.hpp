#pragma once
// Per-agent statistics. Counters are relaxed atomics so an agent may bump them from process()
// (no lock, no allocation) while another thread reads them.
#include <atomic>
#include <cstdint>
#include <string>

namespace masa::rt {

// A named count an agent declares (e.g. "blocks skipped for NaN/Inf").
class Counter {
 public:
  Counter(std::string name, std::string doc) : name_(std::move(name)), doc_(std::move(doc)) {}
  void add(uint64_t n = 1) { value_.fetch_add(n, std::memory_order_relaxed); }
  uint64_t value() const { return value_.load(std::memory_order_relaxed); }
  const std::string& name() const { return name_; }
  const std::string& doc() const { return doc_; }

 private:
  std::string name_, doc_;
  std::atomic<uint64_t> value_{0};
};

// A warning an agent may raise from the real-time path: it only counts; the host logs the text
// once, off the audio path, when the count first moves, and reports the total.
class Warning {
 public:
  Warning(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {}
  void raise() { count_.fetch_add(1, std::memory_order_relaxed); }
  uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }
  // Host side: true once, the first time the warning is seen raised.
  bool take_first_report() {
    if (count() == 0 || reported_) return false;
    reported_ = true;
    return true;
  }

 private:
  std::string name_, text_;
  std::atomic<uint64_t> count_{0};
  bool reported_ = false;
};

// What the host measures around every agent.
struct AgentStatistics {
  uint64_t process_calls = 0;
  double process_seconds_total = 0.0;  // CPU time inside process(), host-measured
  double process_seconds_max = 0.0;
  uint64_t messages_received = 0;
  uint64_t messages_dropped = 0;  // overwritten in a full topic queue before delivery
  uint64_t messages_late = 0;     // delivered after their due time
  uint64_t messages_published = 0;
  uint64_t timer_fires = 0;
  // Offline: wall time inside message callbacks and timers (an agent that works on messages,
  // such as an enhancer, spends its time there rather than in process()).
  double callback_seconds_total = 0.0;

  double mean_process_seconds() const {
    return process_calls ? process_seconds_total / static_cast<double>(process_calls) : 0.0;
  }
};

}  // namespace masa::rt
