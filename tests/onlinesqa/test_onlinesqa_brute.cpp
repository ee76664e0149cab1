// The Brute pair through the offline executor: onlinesqa_brute beamforms the last window once per
// candidate and doaoptimizer_brute walks to the best, here to a noise source at 30° from 0°.
#include <gtest/gtest.h>

#include <cmath>

#include "brute_scene.hpp"

using namespace masa;
using namespace masa::test;

namespace {

std::string config_error(const std::string& yaml) {
  try {
    rt::Graph g = brute_graph(yaml);
    rt::OfflineExecutor exec(g);
    exec.start({});
  } catch (const rt::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(OnlineSqaBrute, TheClosedLoopWalksToTheSourceByEstimatedQuality) {
  const auto model = write_test_model("brute.safetensors").string();
  rt::Graph g = brute_graph(brute_pair_yaml(
      model, "initial_doa: 0.0, quality_type: sdr, steps: 5, range_initial: 15.0, range_final: 2.0, max_iterations: 12, "
             "merge_doas: false, wait_for_qual: 0.25"));
  rt::OfflineExecutor exec(g);
  ThetaRecorder rec;
  exec.set_observer(&rec);
  exec.start({});
  const auto mics = plane_wave_noise(30.0, 9.0);
  exec.run(mics);
  // Until one window (3 s) is in, requests are answered empty; then every request is answered
  // with all five candidates.
  EXPECT_GE(counter_of(g, "onlinesqa_brute", "requests_early"), 10u);
  const uint64_t answers = counter_of(g, "onlinesqa_brute", "answers");
  EXPECT_GE(answers, 20u);
  EXPECT_EQ(counter_of(g, "onlinesqa_brute", "candidates_evaluated"), 5 * answers);
  EXPECT_EQ(counter_of(g, "doaoptimizer_brute", "answers"), answers);
  ASSERT_GT(rec.theta.size(), 20u);
  EXPECT_FLOAT_EQ(rec.theta.front(), 0.0f);
  EXPECT_NEAR(rec.theta.back(), 30.0, 3.0);
}

TEST(OnlineSqaBrute, BadSetsAreRefusedByName) {
  const auto model = write_test_model("brute_bad.safetensors").string();
  std::string no_array = brute_pair_yaml(model, "initial_doa: 0.0");
  no_array.erase(0, no_array.find('\n') + 1);
  EXPECT_NE(config_error(no_array).find("needs the set's microphone array"), std::string::npos) << config_error(no_array);
  const std::string missing = brute_pair_yaml("/nonexistent/qe.safetensors", "initial_doa: 0.0");
  EXPECT_NE(config_error(missing).find("parameter model:"), std::string::npos) << config_error(missing);
  const std::string range = brute_pair_yaml(model, "initial_doa: 0.0, range_initial: 5.0, range_final: 10.0");
  EXPECT_NE(config_error(range).find("range_final: must be in (0, range_initial] degrees"), std::string::npos) << config_error(range);
}
