// Candidate evaluation allocates nothing: offline it runs inside process() (the host's deferred
// work, synchronous), so the executor's steps while requests are answered must not allocate.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "brute_scene.hpp"

using namespace masa;
using namespace masa::test;

class OnlineSqaBruteAllocation : public ::testing::TestWithParam<const char*> {};

TEST_P(OnlineSqaBruteAllocation, CandidateEvaluationAllocatesNothing) {
  const auto model = write_test_model("brute_alloc.safetensors").string();
  std::string yaml = brute_pair_yaml(model, "initial_doa: 0.0, quality_type: sdr, wait_for_qual: 0.25");
  yaml.replace(yaml.find("method: phase"), 13, std::string("method: ") + GetParam());
  rt::Graph g = brute_graph(yaml);
  rt::OfflineExecutor exec(g);
  ThetaRecorder rec;
  exec.set_observer(&rec);
  exec.start({});
  const auto mics = plane_wave_noise(-20.0, 8.0);
  std::vector<const float*> ptrs(3);
  const size_t blocks = mics[0].size() / rt::kBlockFrames;
  auto step = [&](size_t b) {
    for (size_t c = 0; c < 3; ++c) ptrs[c] = mics[c].data() + b * rt::kBlockFrames;
    exec.step(ptrs);
  };
  size_t b = 0;
  for (; b < 160; ++b) step(b);  // past the first window: answers with candidates from here
  const uint64_t before = counter_of(g, "onlinesqa_brute", "answers");
  start_counting_allocations();
  for (; b < blocks; ++b) step(b);
  EXPECT_EQ(stop_counting_allocations(), 0);
  EXPECT_GE(counter_of(g, "onlinesqa_brute", "answers") - before, 10u);
}

INSTANTIATE_TEST_SUITE_P(BothBeamformers, OnlineSqaBruteAllocation, ::testing::Values("phase", "mvdr"));
