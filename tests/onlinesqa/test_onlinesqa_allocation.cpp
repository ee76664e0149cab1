// onlinesqa's message callback and process() allocate nothing once running, offline (waiting for
// the worker at the deadline) and live, with windows completing, estimated and published inside
// the counted stretch. Counted on every thread, so the worker's estimate is covered too.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "allocation_counter.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"
#include "sqa_harness.hpp"

using namespace masa;

namespace {
std::vector<float> speech_signal() {
  speech::CorpusOptions o;
  o.cache_dir = MASA_TEST_CACHE_DIR;
  speech::SpeechCorpus c(o);
  return c.speech_stream("en", 30.0, 16000, 11, 0.05, 0.1);
}
}  // namespace

class OnlineSqaAllocation : public ::testing::TestWithParam<bool> {};

TEST_P(OnlineSqaAllocation, CallbackAndProcessAllocateNothing) {
  const bool realtime = GetParam();
  const auto x = speech_signal();
  test::SqaHarness h;
  h.set("model", test::write_test_model("alloc.safetensors").string());
  h.configure(realtime);
  // Live, the worker runs beside the steps: pace them a little so results come back in time.
  auto pace = [&] {
    if (realtime && h.block % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  };
  while (h.block < 200) {
    h.step(x);  // warm-up: the first window (3 s) went through
    pace();
  }
  ASSERT_GE(h.count, 3u);
  const size_t before = h.count;
  test::start_counting_allocations(test::CountOn::every_thread);
  while (h.block < 2600) {
    h.step(x);  // to ~27.7 s: 16 more windows
    pace();
  }
  const long n = test::stop_counting_allocations();
  EXPECT_EQ(n, 0);
  EXPECT_GE(h.counter("windows_assessed"), 16u);
  EXPECT_GE(h.count - before, 3u * 15u);
}

INSTANTIATE_TEST_SUITE_P(OfflineAndLive, OnlineSqaAllocation, ::testing::Values(false, true));

TEST(OnlineSqaAllocationCounter, SeesAllocations) {
  test::start_counting_allocations();
  std::vector<int>* volatile v = new std::vector<int>(10);  // volatile: the pair may not be elided
  const long n = test::stop_counting_allocations();
  delete v;
  EXPECT_GE(n, 1);
}
