// Interop with Fast DDS (ROS 2's default middleware): a Fast DDS subscriber receives /theta and
// /theta_est from `masa agent`, and our soundloc receives /doafrequencies published by Fast DDS.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "live_test_support.hpp"

using masa::testing::Child;

namespace {

const std::string kHost = MASA_TEST_HOST;
const std::string kProbe = FASTDDS_PROBE;

nlohmann::json stats_of(const std::string& out) {
  const auto a = out.find("\n{\n");
  const auto b = out.find("\n}\n", a == std::string::npos ? 0 : a);
  if (a == std::string::npos || b == std::string::npos) return {};
  return nlohmann::json::parse(out.substr(a + 1, b - a + 1));
}

const nlohmann::json* agent_stats(const nlohmann::json& st, const std::string& name) {
  for (const auto& a : st["agents"])
    if (a["name"] == name) return &a;
  return nullptr;
}

class FastDds : public ::testing::Test {
 protected:
  void SetUp() override { masa::testing::use_loopback_dds(); }
};

}  // namespace

TEST_F(FastDds, FastDdsSubscriberReceivesThetaAndThetaEst) {
  Child probe({kProbe, "listen", "25", "5"});
  std::string rest;
  ASSERT_TRUE(probe.wait_for("PROBE_READY", rest, 10)) << probe.read_rest(1);
  Child agent({kHost, "agent", "test_doa_source", "--no-jack", "--duration", "40", "--set", "period=0.05"});
  ASSERT_TRUE(agent.wait_for("MASA_READY ", rest, 15)) << agent.read_rest(1);
  EXPECT_EQ(probe.wait(30), 0) << probe.read_rest(1);
  const std::string got = probe.output();
  EXPECT_NE(got.find("theta_est n=2 size=2 "), std::string::npos) << got;
  EXPECT_NE(got.find("/3 -45/1 stamp="), std::string::npos) << got;
  EXPECT_NE(got.find("theta "), std::string::npos) << got;
  agent.signal(SIGTERM);
  EXPECT_EQ(agent.wait(10), 0);
}

TEST_F(FastDds, SoundlocReceivesDoafrequenciesFromFastDds) {
  Child soundloc({kHost, "agent", "soundloc", "--no-jack", "--json"});
  Child sink({kHost, "agent", "test_doa_sink", "--no-jack", "--json"});
  std::string rest;
  ASSERT_TRUE(soundloc.wait_for("MASA_READY ", rest, 20)) << soundloc.read_rest(1);
  ASSERT_TRUE(sink.wait_for("MASA_READY ", rest, 20)) << sink.read_rest(1);
  Child probe({kProbe, "send-freq", "3"});
  EXPECT_EQ(probe.wait(40), 0) << probe.read_rest(1);
  soundloc.signal(SIGTERM);
  sink.signal(SIGTERM);
  ASSERT_EQ(soundloc.wait(10), 0);
  ASSERT_EQ(sink.wait(10), 0);
  const auto ss = stats_of(soundloc.read_rest(1));
  const auto* s = agent_stats(ss, "soundloc");
  ASSERT_NE(s, nullptr) << soundloc.output();
  EXPECT_EQ((*s)["messages_received"], 3) << soundloc.output();
  const auto ks = stats_of(sink.read_rest(1));
  const auto* k = agent_stats(ks, "test_doa_sink");
  ASSERT_NE(k, nullptr) << sink.output();
  EXPECT_EQ((*k)["counters"]["doafrequencies_received"], 3);
  EXPECT_EQ((*k)["counters"]["doafrequencies_sum_hz"], 9000);
}
