// `masa agent` as its own process against a ROS 2 stand-in (ros2_probe: plain Cyclone C, types
// from `idlc -t`, i.e. without XTypes type information, as ROS 2 registers them). Loopback only.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "live_test_support.hpp"

using masa::testing::Child;

namespace {

const std::string kHost = MASA_TEST_HOST;
const std::string kProbe = ROS2_PROBE;

class Ros2Probe : public ::testing::Test {
 protected:
  void SetUp() override { masa::testing::use_loopback_dds(); }
};

// The statistics JSON that `masa agent --json` prints when it stops (a block from "{" to "}").
nlohmann::json stats_of(const std::string& out) {
  const auto a = out.find("\n{\n");
  const auto b = out.find("\n}\n", a == std::string::npos ? 0 : a);
  if (a == std::string::npos || b == std::string::npos) return {};
  return nlohmann::json::parse(out.substr(a + 1, b - a + 1));
}

uint64_t counter(const nlohmann::json& st, const std::string& agent, const std::string& name) {
  for (const auto& a : st["agents"])
    if (a["name"] == agent) return a["counters"][name].get<uint64_t>();
  return 0;
}

}  // namespace

TEST_F(Ros2Probe, ReaderWithoutTypeInformationReceivesThetaAndThetaEst) {
  Child probe({kProbe, "listen", "25", "5"});
  std::string rest;
  ASSERT_TRUE(probe.wait_for("PROBE_READY", rest, 10)) << probe.output();
  Child agent({kHost, "agent", "test_doa_source", "--no-jack", "--duration", "40", "--set", "period=0.05"});
  ASSERT_TRUE(agent.wait_for("MASA_READY ", rest, 15)) << agent.read_rest(1);
  const auto ready = nlohmann::json::parse(rest);
  EXPECT_EQ(ready["name"], "test_doa_source");
  EXPECT_EQ(probe.wait(30), 0) << probe.read_rest(1);
  const std::string got = probe.output();
  // Values in .msg field order: doas {k, -45}, confs {3, 1}, size 2; theta 0.5 k.
  EXPECT_NE(got.find("theta_est n=2 size=2 "), std::string::npos) << got;
  EXPECT_NE(got.find("/3 -45/1 stamp="), std::string::npos) << got;
  EXPECT_NE(got.find("theta "), std::string::npos) << got;
  agent.signal(SIGTERM);
  EXPECT_EQ(agent.wait(10), 0) << agent.read_rest(1);
}

TEST_F(Ros2Probe, MalformedSamplesFromRos2AreDroppedAndCountedAndFrequenciesArrive) {
  Child agent({kHost, "agent", "test_doa_sink", "--no-jack", "--json"});
  std::string rest;
  ASSERT_TRUE(agent.wait_for("MASA_READY ", rest, 15)) << agent.read_rest(1);
  Child doa({kProbe, "send-doa"});
  EXPECT_EQ(doa.wait(40), 0) << doa.read_rest(1);
  Child freq({kProbe, "send-freq", "3"});
  EXPECT_EQ(freq.wait(40), 0) << freq.read_rest(1);
  agent.signal(SIGINT);
  ASSERT_EQ(agent.wait(10), 0) << agent.read_rest(1);
  const std::string out = agent.read_rest(1);
  const auto st = stats_of(out);
  ASSERT_FALSE(st.is_null()) << out;
  EXPECT_EQ(counter(st, "test_doa_sink", "theta_est_received"), 2u) << out;
  EXPECT_EQ(counter(st, "test_doa_sink", "doafrequencies_received"), 3u) << out;
  EXPECT_EQ(counter(st, "test_doa_sink", "doafrequencies_sum_hz"), 9000u) << out;
  bool seen = false;
  for (const auto& r : st["transport"]["readers"]) {
    if (r["topic"] != "/theta_est") continue;
    seen = true;
    EXPECT_EQ(r["malformed"], 4) << out;
    EXPECT_EQ(r["received"], 2) << out;
  }
  EXPECT_TRUE(seen) << out;
  EXPECT_NE(out.find("4 malformed samples dropped on /theta_est"), std::string::npos) << out;
}

TEST(MasaAgentCli, BadInputNamesTheProblem) {
  {
    Child c({kHost, "agent", "no_such_agent", "--no-jack"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("unknown agent type 'no_such_agent'; known agents: "), std::string::npos) << c.output();
  }
  {
    Child c({kHost, "agent", "nobody", "--in-set", "Levels", "--no-jack"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("--in-set Levels: the set has no agent 'nobody' (agents: level_meter)"), std::string::npos)
        << c.output();
  }
  {
    Child c({kHost, "agent", "test_doa_source", "--no-jack", "--set", "period"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("--set period: expected PARAM=VALUE"), std::string::npos) << c.output();
  }
  {
    Child c({kHost, "agent", "test_doa_source", "--no-jack", "--set", "period=-3"});
    EXPECT_EQ(c.wait(20), 1);
    EXPECT_NE(c.read_rest(1).find("test_doa_source.period"), std::string::npos) << c.output();
  }
}
