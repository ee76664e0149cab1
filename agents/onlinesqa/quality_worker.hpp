#pragma once
// onlinesqa's worker: windows go to a thread of their own through a fixed ring of job slots, so
// the model never runs on the agent's real-time path.
//
// Handoff (single producer = the agent's thread, single consumer = the worker): two counters.
// The agent fills the slot free_slot() gives and submit()s it (`submitted` += 1, release); the
// worker estimates slots in order and bumps `done` (release). The agent collects results oldest
// first. A slot is reused only after it was collected, so neither side ever sees a slot the other
// is writing. Waking uses C++20 atomic wait/notify on 32-bit counters (a futex on Linux: no lock,
// no allocation on the notifying side). Only the offline path waits (wait_oldest()).
#include <atomic>
#include <cstdint>
#include <span>
#include <thread>
#include <vector>

#include "quality_estimator.hpp"

namespace masa::agents::sqa {

// One window handed to the worker.
struct QualityJob {
  std::vector<float> samples;  // the window (sized at start())
  // Written by the agent before submit().
  int64_t window_end_clock = 0;  // sample clock (48 kHz) just after the window's last sample
  int64_t completed_at = 0;      // host clock when the window completed at the agent
  float speech_share = 0.0f;
  bool late = false;             // live: not ready when its deadline passed (agent-side flag)
  // Written by the worker.
  WindowQuality result;
  bool failed = false;  // the estimator threw or returned a non-finite value
};

class QualityWorker {
 public:
  QualityWorker() = default;
  ~QualityWorker() { stop(); }
  QualityWorker(const QualityWorker&) = delete;
  QualityWorker& operator=(const QualityWorker&) = delete;

  // Allocates `slots` windows of `window_samples` and starts the thread. Not real-time.
  void start(QualityEstimator& estimator, int window_samples, int slots);
  // Joins the thread; jobs not yet estimated are dropped. Idempotent.
  void stop();
  bool running() const { return thread_.joinable(); }

  // Agent side (one thread). Real-time: no allocation, no lock, never blocks.
  QualityJob* free_slot();  // nullptr when every slot is in flight
  void submit();            // hands over the slot free_slot() returned
  bool pending() const { return submitted_.load(std::memory_order_relaxed) != collected_; }
  // The oldest job not yet collected (pending() must be true); its result is valid once ready().
  QualityJob& oldest() { return slots_[collected_ % slots_.size()]; }
  bool oldest_ready() const { return done_.load(std::memory_order_acquire) != collected_; }
  // Offline only: blocks until the oldest pending job is estimated.
  void wait_oldest();
  void collect();  // frees the oldest job's slot

 private:
  void run();

  QualityEstimator* estimator_ = nullptr;
  std::vector<QualityJob> slots_;
  std::thread thread_;
  alignas(64) std::atomic<uint32_t> submitted_{0};
  alignas(64) std::atomic<uint32_t> done_{0};
  alignas(64) std::atomic<uint32_t> wake_{0};
  std::atomic<bool> stopping_{false};
  uint32_t collected_ = 0;  // agent thread only
};

}  // namespace masa::agents::sqa
