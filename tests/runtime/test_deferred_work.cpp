// The two kinds of deferred work an agent can be given: synchronous (offline) runs a job exactly
// when its result is first asked for at or after its due time; threaded (live) runs jobs on a
// worker, hands out only finished ones and reports a late one once. Both refuse a fifth job
// while four slots are in flight.
#include <gtest/gtest.h>

#include <atomic>
#include <semaphore>
#include <vector>

#include "masa/runtime/deferred_work.hpp"

using masa::rt::DeferredWork;

TEST(DeferredWork, SynchronousRunsAJobWhenItIsDueAndOnlyOnce) {
  auto w = masa::rt::make_synchronous_work();
  std::vector<int> ran;
  w->start([&](int slot) { ran.push_back(slot); }, 4);
  EXPECT_FALSE(w->pending());
  ASSERT_EQ(w->free_slot(), 0);
  w->submit(1500);
  EXPECT_TRUE(w->pending());
  EXPECT_EQ(w->poll(0, 1024).slot, -1);  // not due before the block ending at 2048
  EXPECT_TRUE(ran.empty());
  const auto p = w->poll(1024, 2048);
  EXPECT_EQ(p.slot, 0);
  EXPECT_FALSE(p.became_late);
  EXPECT_EQ(w->poll(1024, 2048).slot, 0);  // asked again before release: not run again
  EXPECT_EQ(ran, std::vector<int>{0});
  w->release();
  EXPECT_FALSE(w->pending());
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(w->free_slot(), (1 + i) % 4);
    w->submit(4000);
  }
  EXPECT_EQ(w->free_slot(), -1);  // four in flight
  w->stop();
}

TEST(DeferredWork, ThreadedHandsOutFinishedJobsAndSaysLateOnce) {
  auto w = masa::rt::make_threaded_work();
  std::binary_semaphore go(0);
  std::atomic<int> done{0};
  w->start(
      [&](int) {
        go.acquire();
        done.fetch_add(1);
      },
      4);
  ASSERT_EQ(w->free_slot(), 0);
  w->submit(1000);
  EXPECT_EQ(w->poll(0, 1024).slot, -1);  // not finished (held by the semaphore), not late yet
  const auto late = w->poll(2048, 3072);
  EXPECT_EQ(late.slot, -1);
  EXPECT_TRUE(late.became_late);
  EXPECT_FALSE(w->poll(3072, 4096).became_late);  // said once
  go.release();
  DeferredWork::Poll p;
  while ((p = w->poll(4096, 5120)).slot < 0) {
  }
  EXPECT_EQ(p.slot, 0);
  EXPECT_EQ(done.load(), 1);
  w->release();
  EXPECT_FALSE(w->pending());
  w->stop();
  w->stop();  // idempotent
}
