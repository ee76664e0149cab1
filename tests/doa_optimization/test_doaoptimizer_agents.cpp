// doaoptimizer and doaoptimizer_dummy through the offline executor, fed by the test agents of
// doaopt_test_agents.cpp (a soundloc stand-in and a quality landscape that answers /theta).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "doaopt_test_agents.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"

using namespace masa;
using namespace masa::rt;
using masa::doaopt::test::DoaSource;
using masa::doaopt::test::QualityLandscape;

namespace {

Graph make_graph(const std::string& yaml) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 1;
  return build_graph(parse_set(yaml, "doaopt_test.yaml"), o);
}

template <class T>
T& agent_of(Graph& g, const std::string& name) {
  return dynamic_cast<T&>(g.find_agent(name)->agent());
}

uint64_t counter(Graph& g, const std::string& agent, const std::string& name) {
  for (const auto& c : g.find_agent(agent)->declaration().counters())
    if (c.name() == name) return c.value();
  ADD_FAILURE() << "no counter " << name;
  return 0;
}

void run_seconds(OfflineExecutor& exec, double seconds) {
  std::vector<float> in(kBlockFrames, 0.0f);
  const float* p = in.data();
  const int blocks = static_cast<int>(seconds * kSampleRate / kBlockFrames);
  for (int b = 0; b < blocks; ++b) exec.step({&p, 1});
}

// The paper's good-run measure: RMS error of the last 3/4 of the θ_corr values.
double rms_last_3_4(const std::vector<float>& thetas, double truth) {
  const size_t from = thetas.size() / 4;
  double s = 0.0;
  for (size_t i = from; i < thetas.size(); ++i) s += (thetas[i] - truth) * (thetas[i] - truth);
  return thetas.size() > from ? std::sqrt(s / static_cast<double>(thetas.size() - from)) : 1e9;
}

std::string config_error(const std::string& yaml) {
  try {
    Graph g = make_graph(yaml);
    OfflineExecutor exec(g);
    exec.start({});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(DoaOptimizerDummy, PublishesTheMostConfidentEveryPeriodForever) {
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: -120.0, confidence: 9.0, rate: 5.0}}
  - {name: dummy, type: doaoptimizer_dummy, params: {wait_for_qual: 1.5}}
  - {name: rec, type: test_doaopt_landscape}
)");
  auto& src = agent_of<DoaSource>(g, "src");
  src.two = true;
  src.doa2 = 30.0;
  src.confidence2 = 4.0;
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 10.0);
  auto& rec = agent_of<QualityLandscape>(g, "rec");
  // Every 1.5 s from t = 1.5 s: 6 messages in 10 s, all the most confident (behind: no front rule).
  ASSERT_EQ(rec.thetas.size(), 6u);
  for (float th : rec.thetas) EXPECT_FLOAT_EQ(th, -120.0f);
  // The source switches preference, then goes silent: the dummy keeps the last and keeps going.
  src.confidence2 = 20.0;
  run_seconds(exec, 3.0);
  EXPECT_FLOAT_EQ(rec.thetas.back(), 30.0f);
  src.silent = true;
  const size_t before = rec.thetas.size();
  run_seconds(exec, 15.0);
  EXPECT_EQ(rec.thetas.size(), before + 10);
  EXPECT_FLOAT_EQ(rec.thetas.back(), 30.0f);
}

TEST(DoaOptimizerDummy, NothingBeforeTheFirstDoaAndNaNIsCounted) {
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 10.0, rate: 5.0}}
  - {name: dummy, type: doaoptimizer_dummy, params: {wait_for_qual: 0.5}}
  - {name: rec, type: test_doaopt_landscape}
)");
  auto& src = agent_of<DoaSource>(g, "src");
  src.doa = std::numeric_limits<double>::quiet_NaN();
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 3.0);
  EXPECT_TRUE(agent_of<QualityLandscape>(g, "rec").thetas.empty());
  EXPECT_GE(counter(g, "dummy", "theta_est_non_finite"), 14u);
}

TEST(DoaOptimizerAgent, ConvergesInTheClosedLoopWithStoi) {
  // soundloc says 12°, the quality peaks at 0°; merge off, so θ_est only starts the run.
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 12.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, merge_doas: false, opt_correction: true, eta: 0.3, wait_for_qual: 1.5}}
  - {name: land, type: test_doaopt_landscape, params: {peak_doa: 0.0, hop: 1.5, topic: stoi}}
)");
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 120.0);
  auto& land = agent_of<QualityLandscape>(g, "land");
  ASSERT_GT(land.thetas.size(), 70u);
  EXPECT_FLOAT_EQ(land.thetas[0], 0.0f);  // the waiting steering (default 0°) in the first block
  EXPECT_FLOAT_EQ(land.thetas[1], 12.0f);
  EXPECT_LT(rms_last_3_4(land.thetas, 0.0), 5.0);
  EXPECT_GT(counter(g, "opt", "windows"), 70u);
  EXPECT_EQ(counter(g, "opt", "quality_non_finite"), 0u);
}

TEST(DoaOptimizerAgent, SdrUsesTheSdrTopicAndIgnoresStoi) {
  const std::string set = R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: -15.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: sdr, merge_doas: false, wait_for_qual: 1.5}}
  - {name: land, type: test_doaopt_landscape, params: {peak_doa: 0.0, peak: 16.0, floor: 2.0, hop: 1.5, topic: TOPIC}}
)";
  auto with = [&](const std::string& topic) {
    std::string s = set;
    s.replace(s.find("TOPIC"), 5, topic);
    return s;
  };
  {
    Graph g = make_graph(with("sdr"));
    OfflineExecutor exec(g);
    exec.start({});
    run_seconds(exec, 120.0);
    EXPECT_LT(rms_last_3_4(agent_of<QualityLandscape>(g, "land").thetas, 0.0), 5.0);
  }
  {
    // Only /STOI arrives: no window, θ stays where soundloc put it, republished every t_h.
    Graph g = make_graph(with("stoi"));
    OfflineExecutor exec(g);
    exec.start({});
    run_seconds(exec, 30.0);
    auto& land = agent_of<QualityLandscape>(g, "land");
    EXPECT_EQ(counter(g, "opt", "windows"), 0u);
    EXPECT_GE(land.thetas.size(), 20u);
    for (size_t k = 1; k < land.thetas.size(); ++k) EXPECT_FLOAT_EQ(land.thetas[k], -15.0f);
  }
}

TEST(DoaOptimizerAgent, NoQualityYetKeepsPublishingTheLastTheta) {
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 20.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, wait_for_qual: 1.0}}
  - {name: rec, type: test_doaopt_landscape, params: {hop: 60.0}}
)");
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 20.0);
  auto& rec = agent_of<QualityLandscape>(g, "rec");
  ASSERT_GE(rec.thetas.size(), 20u);
  EXPECT_FLOAT_EQ(rec.thetas.front(), 0.0f);  // the waiting steering, until the first DOA
  for (size_t k = 1; k < rec.thetas.size(); ++k) EXPECT_FLOAT_EQ(rec.thetas[k], 20.0f);
  // The republished θ comes every wait_for_qual (1 s = 46.875 blocks).
  const auto& at = rec.theta_samples;
  for (size_t k = 3; k < at.size(); ++k) EXPECT_NEAR(static_cast<double>(at[k] - at[k - 1]), 48000.0, 1024.0);
}

TEST(DoaOptimizerAgent, InitialDoaStartsWithoutSoundloc) {
  Graph g = make_graph(R"(
agents:
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, initial_doa: -10.0, wait_for_qual: 1.5}}
  - {name: land, type: test_doaopt_landscape, params: {peak_doa: 5.0, hop: 1.5}}
)");
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 120.0);
  auto& land = agent_of<QualityLandscape>(g, "land");
  ASSERT_FALSE(land.thetas.empty());
  EXPECT_FLOAT_EQ(land.thetas.front(), -10.0f);
  EXPECT_LE(land.theta_samples.front(), 2 * kBlockFrames);  // sent in the first block
  EXPECT_LT(rms_last_3_4(land.thetas, 5.0), 5.0);
}

TEST(DoaOptimizerAgent, NaNQualityAndThetaEstAreIgnoredAndCounted) {
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 10.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, wait_for_qual: 1.5}}
  - {name: land, type: test_doaopt_landscape, params: {hop: 1.5}}
)");
  auto& src = agent_of<DoaSource>(g, "src");
  auto& land = agent_of<QualityLandscape>(g, "land");
  land.send_nan = true;
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 15.0);
  EXPECT_GE(counter(g, "opt", "quality_non_finite"), 8u);
  EXPECT_EQ(counter(g, "opt", "windows"), 0u);
  ASSERT_GE(land.thetas.size(), 2u);
  for (size_t k = 1; k < land.thetas.size(); ++k) EXPECT_FLOAT_EQ(land.thetas[k], 10.0f);
  src.two = true;
  src.doa2 = std::numeric_limits<double>::quiet_NaN();
  src.confidence2 = 9.0;
  run_seconds(exec, 2.0);
  EXPECT_GE(counter(g, "opt", "theta_est_non_finite"), 9u);
  for (float th : land.thetas) EXPECT_TRUE(std::isfinite(th));
}

TEST(DoaOptimizerAgent, SoundlocBehindTheArrayIsNotAStartButTheWaitingSteeringGoesOut) {
  // No DOA in front: the optimizer never starts, and the beamformer still gets /theta (the
  // waiting steering) from the first block and every wait_for_qual, counted as waiting.
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 100.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, waiting_doa: 15.0, wait_for_qual: 1.5}}
  - {name: rec, type: test_doaopt_landscape}
)");
  auto& src = agent_of<DoaSource>(g, "src");
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 6.0);
  auto& rec = agent_of<QualityLandscape>(g, "rec");
  ASSERT_GE(rec.thetas.size(), 4u);
  EXPECT_LE(rec.theta_samples.front(), 2 * kBlockFrames);
  for (float th : rec.thetas) EXPECT_FLOAT_EQ(th, 15.0f);
  EXPECT_GE(counter(g, "opt", "theta_est_rejected"), 20u);
  EXPECT_GE(counter(g, "opt", "waiting_periods"), 3u);
  // A DOA in front ends the wait: the optimizer starts there.
  src.doa = 20.0;
  const size_t before = rec.thetas.size();
  const uint64_t waited = counter(g, "opt", "waiting_periods");
  run_seconds(exec, 3.0);
  ASSERT_GT(rec.thetas.size(), before);
  size_t k = before;
  while (k < rec.thetas.size() && rec.thetas[k] == 15.0f) ++k;  // a tick may come before the DOA
  ASSERT_LT(k, rec.thetas.size());
  EXPECT_FLOAT_EQ(rec.thetas[k], 20.0f);
  EXPECT_LE(counter(g, "opt", "waiting_periods"), waited + 1);
}

TEST(DoaOptimizerAgent, WaitingDoaUnsetPublishesNothingBeforeTheFirstDoa) {
  Graph g = make_graph(R"(
agents:
  - {name: src, type: test_doaopt_source, params: {doa: 100.0, rate: 5.0}}
  - {name: opt, type: doaoptimizer, params: {quality_type: stoi, waiting_doa: 1000.0}}
  - {name: rec, type: test_doaopt_landscape}
)");
  OfflineExecutor exec(g);
  exec.start({});
  run_seconds(exec, 5.0);
  EXPECT_TRUE(agent_of<QualityLandscape>(g, "rec").thetas.empty());
  EXPECT_EQ(counter(g, "opt", "waiting_periods"), 0u);
}

TEST(DoaOptimizerAgent, BadParametersNameTheParameter) {
  const std::string e1 = config_error("agents: [{name: opt, type: doaoptimizer, params: {initial_doa: 500.0}}]\n");
  EXPECT_NE(e1.find("initial_doa"), std::string::npos) << e1;
  EXPECT_NE(e1.find("1000"), std::string::npos) << e1;
  const std::string e2 = config_error("agents: [{name: opt, type: doaoptimizer, params: {quality_type: pesq}}]\n");
  EXPECT_NE(e2.find("quality_type"), std::string::npos) << e2;
  const std::string e3 = config_error("agents: [{name: opt, type: doaoptimizer, params: {eta: 0.0}}]\n");
  EXPECT_NE(e3.find("eta"), std::string::npos) << e3;
  const std::string e5 = config_error("agents: [{name: opt, type: doaoptimizer, params: {waiting_doa: -200.0}}]\n");
  EXPECT_NE(e5.find("waiting_doa"), std::string::npos) << e5;
  const std::string e4 = config_error("agents: [{name: d, type: doaoptimizer_dummy, params: {wait_for_qual: 0.0}}]\n");
  EXPECT_NE(e4.find("wait_for_qual"), std::string::npos) << e4;
}

TEST(DoaOptimizerAgents, TheSetFilesParametersAreAccepted) {
  // Every doaoptimizer / doaoptimizer_dummy line of configs/sets builds and starts on its own.
  int found = 0;
  for (const std::string& set : available_sets(MASA_SOURCE_DIR)) {
    const SetConfig cfg = load_set(set, MASA_SOURCE_DIR);
    for (const auto& a : cfg.agents) {
      if (a.type != "doaoptimizer" && a.type != "doaoptimizer_dummy") continue;
      ++found;
      std::string yaml = "agents:\n  - name: " + a.name + "\n    type: " + a.type + "\n    params: {";
      for (size_t i = 0; i < a.params.size(); ++i) yaml += (i ? ", " : "") + a.params[i].first + ": " + a.params[i].second;
      yaml += "}\n";
      EXPECT_EQ(config_error(yaml), "") << set << ": " << yaml;
    }
  }
  EXPECT_GE(found, 4);
}
