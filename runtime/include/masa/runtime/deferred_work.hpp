#pragma once
// Work an agent takes off its audio path (onlinesqa's quality model over a 3-s window), run where
// the host decides. The agent fills a slot of its own, submits it with the sample-clock time by
// which it wants the result, and asks in process() for the results due by the end of the block:
//  * offline (make_synchronous_work, what every host but the live one gives): a job runs when its
//    result is first asked for at or after its due time, on the caller's thread, so where results
//    appear depends on the sample clock only: the same input gives the same output;
//  * live (make_threaded_work, the live executor's): jobs run in order on a worker thread; a
//    result is handed out once done and never waited for; a job not done by its due time is
//    reported late once.
// The agent cannot tell which it has. Slot handoff, live: single producer (the agent's thread),
// single consumer (the worker), two counters with release/acquire, C++20 atomic wait/notify for
// waking the worker: no lock, no allocation, no blocking on the agent's side.
#include <cstdint>
#include <functional>
#include <memory>

namespace masa::rt {

class DeferredWork {
 public:
  using Job = std::function<void(int slot)>;
  struct Poll {
    int slot = -1;             // the oldest job, ready to be used now; -1: none
    bool became_late = false;  // live: the oldest job passed its due time unfinished (said once)
  };
  virtual ~DeferredWork() = default;
  // Starts taking jobs; `job(slot)` does one (on whichever thread the host chose). Not real-time.
  virtual void start(Job job, int slots) = 0;
  // Stops (the live kind joins its thread); jobs not done are dropped. Idempotent.
  virtual void stop() = 0;
  // The agent's side, real-time safe:
  virtual int free_slot() = 0;                   // the slot to fill next; -1 when all are in flight
  virtual void submit(int64_t due_sample) = 0;   // hands over the slot free_slot() gave
  virtual bool pending() const = 0;              // some job not yet released
  virtual Poll poll(int64_t block_start, int64_t block_end) = 0;
  virtual void release() = 0;                    // done with the slot poll() gave
};

std::unique_ptr<DeferredWork> make_synchronous_work();
std::unique_ptr<DeferredWork> make_threaded_work();

using DeferredWorkFactory = std::function<std::unique_ptr<DeferredWork>()>;

}  // namespace masa::rt
