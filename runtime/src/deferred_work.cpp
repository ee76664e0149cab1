#include "masa/runtime/deferred_work.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <thread>
#include <vector>

namespace masa::rt {

namespace {
constexpr int kWorkerNice = 10;  // about a tenth of a normal thread's share when both want the CPU
}  // namespace

namespace {

// Slots in a ring, oldest first; a slot is reused only after release().
class SlotRing {
 protected:
  void reset_ring(int slots) {
    due_.assign(static_cast<size_t>(slots < 1 ? 1 : slots), 0);
    submitted_.store(0);
    released_ = 0;
  }
  int next_free() const {
    const uint32_t s = submitted_.load(std::memory_order_relaxed);
    if (due_.empty() || s - released_ >= due_.size()) return -1;
    return static_cast<int>(s % due_.size());
  }
  int oldest() const { return static_cast<int>(released_ % due_.size()); }
  std::vector<int64_t> due_;
  alignas(64) std::atomic<uint32_t> submitted_{0};
  uint32_t released_ = 0;  // agent thread only
};

class SynchronousWork final : public DeferredWork, SlotRing {
 public:
  void start(Job job, int slots) override {
    job_ = std::move(job);
    reset_ring(slots);
    run_ = 0;
  }
  void stop() override {}
  int free_slot() override { return next_free(); }
  void submit(int64_t due) override {
    due_[static_cast<size_t>(next_free())] = due;
    submitted_.store(submitted_.load() + 1);
  }
  bool pending() const override { return submitted_.load() != released_; }
  Poll poll(int64_t, int64_t block_end) override {
    if (!pending() || block_end < due_[static_cast<size_t>(oldest())]) return {};
    if (run_ == released_) {  // not run yet: run it now, at a point fixed on the sample clock
      job_(oldest());
      ++run_;
    }
    return {oldest(), false};
  }
  void release() override { ++released_; }

 private:
  Job job_;
  uint32_t run_ = 0;
};

class ThreadedWork final : public DeferredWork, SlotRing {
 public:
  ~ThreadedWork() override { stop(); }
  void start(Job job, int slots) override {
    stop();
    job_ = std::move(job);
    reset_ring(slots);
    done_.store(0);
    late_said_ = false;
    stopping_.store(false);
    thread_ = std::thread([this] { run(); });
  }
  void stop() override {
    if (!thread_.joinable()) return;
    stopping_.store(true, std::memory_order_release);
    wake_.fetch_add(1, std::memory_order_release);
    wake_.notify_one();
    thread_.join();
  }
  int free_slot() override { return next_free(); }
  void submit(int64_t due) override {
    due_[static_cast<size_t>(next_free())] = due;
    submitted_.fetch_add(1, std::memory_order_release);
    wake_.fetch_add(1, std::memory_order_release);
    wake_.notify_one();
  }
  bool pending() const override { return submitted_.load(std::memory_order_relaxed) != released_; }
  Poll poll(int64_t block_start, int64_t) override {
    if (!pending()) return {};
    if (done_.load(std::memory_order_acquire) != released_) return {oldest(), false};
    Poll p;
    if (block_start > due_[static_cast<size_t>(oldest())] && !late_said_) {
      late_said_ = true;
      p.became_late = true;
    }
    return p;
  }
  void release() override {
    ++released_;
    late_said_ = false;
  }

 private:
  void run() {
    // Background by design: the agents' audio work (their own threads, here and in the other
    // agent processes) must win the CPU when a long job (onlinesqa_brute's five beams, about
    // 36 ms) is running. Best effort: an unprivileged thread may always lower its priority.
    setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), kWorkerNice);
    uint32_t done = done_.load(std::memory_order_relaxed);
    for (;;) {
      const uint32_t w = wake_.load(std::memory_order_acquire);
      if (stopping_.load(std::memory_order_acquire)) return;
      if (submitted_.load(std::memory_order_acquire) == done) {
        wake_.wait(w, std::memory_order_acquire);
        continue;
      }
      job_(static_cast<int>(done % due_.size()));
      done_.store(++done, std::memory_order_release);
    }
  }

  Job job_;
  std::thread thread_;
  alignas(64) std::atomic<uint32_t> done_{0};
  alignas(64) std::atomic<uint32_t> wake_{0};
  std::atomic<bool> stopping_{false};
  bool late_said_ = false;  // agent thread only
};

}  // namespace

std::unique_ptr<DeferredWork> make_synchronous_work() { return std::make_unique<SynchronousWork>(); }
std::unique_ptr<DeferredWork> make_threaded_work() { return std::make_unique<ThreadedWork>(); }

}  // namespace masa::rt
