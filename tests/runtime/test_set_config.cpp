#include <gtest/gtest.h>

#include "masa/runtime/agent.hpp"
#include "masa/runtime/set_config.hpp"

using namespace masa::rt;

namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_set(yaml, "sets/x.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(SetConfig, ParsesAgentsAudioAndTopics) {
  const SetConfig s = parse_set(R"(
name: T
array: aira3
agents:
  - name: a
    type: test_passthrough
    remap: {/x: /y}
  - name: lm
    type: level_meter
    params: {interval: 0.25}
audio:
  - {from: "input[0]", to: a.in}
  - {from: a.out, to: lm.in}
topics:
  /theta: {latency: 0.1, depth: 7}
)",
                                "x.yaml");
  EXPECT_EQ(s.name, "T");
  EXPECT_EQ(s.array, "aira3");
  ASSERT_EQ(s.agents.size(), 2u);
  EXPECT_EQ(s.agents[0].type, "test_passthrough");
  EXPECT_EQ(s.agents[0].remap.at("/x"), "/y");
  EXPECT_EQ(s.agents[1].params[0].first, "interval");
  EXPECT_EQ(s.agents[1].params[0].second, "0.25");
  ASSERT_EQ(s.audio.size(), 2u);
  EXPECT_EQ(s.audio[0].from, "input[0]");
  EXPECT_DOUBLE_EQ(s.topics.at("/theta").latency_s, 0.1);
  EXPECT_EQ(s.topics.at("/theta").depth, 7u);
}

TEST(SetConfig, ErrorsNameFileLineAndField) {
  EXPECT_EQ(error_of("name: T\n"), "sets/x.yaml:1: agents: expected a non-empty list of agents");
  EXPECT_EQ(error_of("agents: [a, a]\n"), "sets/x.yaml:1: agents[1]: agent name 'a' used twice");
  EXPECT_EQ(error_of("agents: [a]\nwires: []\n"),
            "sets/x.yaml:2: wires: unknown field (expected name, description, array, agents, audio, topics)");
  EXPECT_EQ(error_of("agents: [a]\ntopics:\n  /t: {latency: -1}\n"), "sets/x.yaml:3: topics./t.latency: expected seconds in [0, 60]");
  // An unknown key under topics: was ignored silently.
  EXPECT_EQ(error_of("agents: [a]\ntopics:\n  /t: {latency: 0, deep: 5}\n"),
            "sets/x.yaml:3: topics./t.deep: unknown field (expected latency, depth, channels)");
  EXPECT_EQ(error_of("agents: [a]\naudio:\n  - {from: input}\n"), "sets/x.yaml:3: audio[0]: expected {from: SOURCE, to: AGENT.PORT}");
  EXPECT_EQ(error_of("agents: [a\n"), error_of("agents: [a\n"));
  EXPECT_NE(error_of("agents: [a\n").find("not valid YAML"), std::string::npos);
  // Lists as keys escaped as yaml-cpp's bare "bad conversion" (the fuzz target's finding in arrays).
  EXPECT_EQ(error_of("agents: [a]\n? [k]\n: 1\n"), "sets/x.yaml:2: (a key): expected a plain value, not a list or a mapping");
  EXPECT_EQ(error_of("agents:\n  - {name: a, params: {[p]: 1}}\n"),
            "sets/x.yaml:2: agents[0].params (a key): expected a plain value, not a list or a mapping");
  EXPECT_EQ(error_of("agents:\n  - {name: a, remap: {/x: [y]}}\n"),
            "sets/x.yaml:2: agents[0].remap./x: expected a plain value, not a list or a mapping");
  EXPECT_EQ(error_of("agents: [a]\ntopics:\n  [t]: {latency: 0}\n"),
            "sets/x.yaml:3: topics (a key): expected a plain value, not a list or a mapping");
}

TEST(SetConfig, EveryShippedSetParses) {
  const auto dir = std::filesystem::path(MASA_SOURCE_DIR);
  const auto names = available_sets(dir);
  for (const char* required : {"Linear", "FrequencySelection", "DOACorrection", "DOACorrectionMix", "Brute", "BruteMix"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const auto& n : names) {
    const SetConfig s = load_set(n, dir);
    EXPECT_EQ(s.name, n);
    EXPECT_FALSE(s.agents.empty());
  }
}

TEST(SetConfig, UnknownSetListsKnownOnes) {
  try {
    load_set("Nope", MASA_SOURCE_DIR);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown set 'Nope'"), std::string::npos);
    EXPECT_NE(m.find("Linear"), std::string::npos);
  }
}

TEST(SetConfig, OverridesParse) {
  const ParamOverride o = parse_override("soundloc.max_sources=2");
  EXPECT_EQ(o.agent, "soundloc");
  EXPECT_EQ(o.param, "max_sources");
  EXPECT_EQ(o.value, "2");
  EXPECT_THROW(parse_override("soundloc=2"), ConfigError);
  EXPECT_THROW(parse_override(".x=2"), ConfigError);
  EXPECT_THROW(parse_override("a.x"), ConfigError);
}
