// The offline executor's block step — message delivery, timers, audio edges (with rate
// conversion) and process() of real agents — allocates nothing once running.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "allocation_counter.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"

using namespace masa::rt;

TEST(RealtimeAllocation, ExecutorStepAndAgentsAllocateNothing) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 3;
  Graph g = build_graph(parse_set(R"(
array: aira3
agents:
  - {name: p, type: test_passthrough}
  - {name: lm, type: level_meter, params: {interval: 0.05}}
  - {name: a, type: test_loop_a}
  - {name: b, type: test_loop_b}
  - {name: tone, type: test_tone}
  - {name: p2, type: test_passthrough}
audio:
  - {from: input, to: p.in}
  - {from: p.out, to: lm.in}
  - {from: tone.out, to: p2.in}
topics:
  /a: {latency: 0.1}
)",
                                  "alloc.yaml"),
                        o);
  OfflineExecutor exec(g);
  exec.start({});
  std::vector<std::vector<float>> in(3, std::vector<float>(kBlockFrames, 0.1f));
  std::vector<const float*> ptrs;
  for (auto& c : in) ptrs.push_back(c.data());
  for (int i = 0; i < 20; ++i) exec.step(ptrs);  // warm-up
  masa::test::start_counting_allocations();
  for (int i = 0; i < 500; ++i) exec.step(ptrs);
  EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  // The steps did real work: messages moved and timers fired.
  EXPECT_GT(g.find_agent("lm")->stats().timer_fires, 200u);
  EXPECT_GT(g.find_agent("b")->stats().messages_received, 400u);
}

TEST(RealtimeAllocation, CounterSeesAllocations) {
  masa::test::start_counting_allocations();
  std::vector<int>* volatile v = new std::vector<int>(10);  // volatile: the pair may not be elided
  void* volatile m = std::malloc(64);  // the C allocation functions count too (Eigen, libsvm, FFTW use them)
  const long n = masa::test::stop_counting_allocations();
  delete v;
  std::free(m);
  EXPECT_GE(n, 3);
}

TEST(RealtimeAllocation, CounterIsArmedPerThreadOrWatchesOne) {
  // A thread that allocates three times when told to, then says so.
  struct Worker {
    std::atomic<int> stage{0};
    std::thread t{[this] {
      while (stage.load() < 1) std::this_thread::yield();
      for (int k = 0; k < 3; ++k) {
        void* volatile p = std::malloc(16);  // volatile: the pair may not be elided
        std::free(p);
      }
      stage.store(2);
    }};
    void run_and_join() {
      stage.store(1);
      while (stage.load() < 2) std::this_thread::yield();
      t.join();
    }
  };
  {
    Worker w;  // armed on this thread: the worker's allocations do not count
    masa::test::start_counting_allocations();
    w.run_and_join();
    EXPECT_EQ(masa::test::stop_counting_allocations(), 0);
  }
  {
    Worker w;
    masa::test::start_counting_allocations(masa::test::CountOn::every_thread);
    w.run_and_join();
    EXPECT_EQ(masa::test::stop_counting_allocations(), 3);
  }
  {
    Worker w;  // watching the worker: its allocations count, this thread's do not
    masa::test::watch_thread_allocations(w.t.native_handle());
    void* volatile mine = std::malloc(8);
    std::free(mine);
    w.run_and_join();
    EXPECT_EQ(masa::test::unwatch_thread_allocations(), 3);
  }
}
