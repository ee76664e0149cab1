#include <gtest/gtest.h>

#include "masa/runtime/graph.hpp"

using namespace masa::rt;

namespace {

GraphOptions options(int channels) {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = channels;
  return o;
}

std::string error_of(const std::string& yaml, int channels = 1, std::vector<std::string> overrides = {}) {
  try {
    GraphOptions o = options(channels);
    for (const auto& s : overrides) o.overrides.push_back(parse_override(s));
    build_graph(parse_set(yaml, "x.yaml"), o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Graph, OrdersAgentsByAudioFlow) {
  Graph g = build_graph(parse_set(R"(
agents:
  - {name: c, type: test_passthrough}
  - {name: b, type: test_passthrough}
  - {name: a, type: test_passthrough}
audio:
  - {from: b.out, to: c.in}
  - {from: a.out, to: b.in}
  - {from: input, to: a.in}
)",
                                  "x.yaml"),
                        options(2));
  ASSERT_EQ(g.agents.size(), 3u);
  EXPECT_EQ(g.agents[0]->name(), "a");
  EXPECT_EQ(g.agents[1]->name(), "b");
  EXPECT_EQ(g.agents[2]->name(), "c");
  // Outputs declared with 0 channels follow their input.
  EXPECT_EQ(g.agents[2]->declaration().outputs()[0]->channels(), 2);
}

TEST(Graph, MatchesTopicsByNameAndRemaps) {
  Graph g = build_graph(parse_set(R"(
agents:
  - {name: a, type: test_loop_a}
  - {name: b, type: test_loop_b, remap: {/b: /b2}}
topics:
  /a: {latency: 0.5}
)",
                                  "x.yaml"),
                        options(1));
  ASSERT_NE(g.find_topic("/a"), nullptr);
  EXPECT_DOUBLE_EQ(g.find_topic("/a")->settings().latency_s, 0.5);
  ASSERT_NE(g.find_topic("/b2"), nullptr);
  EXPECT_EQ(g.find_topic("/b2")->publishers().size(), 1u);
  EXPECT_TRUE(g.find_topic("/b2")->subscribers().empty());
  EXPECT_EQ(g.find_topic("/b")->subscribers().size(), 1u);
  EXPECT_TRUE(g.find_topic("/b")->publishers().empty());
}

TEST(Graph, UnknownAgentListsKnownOnes) {
  const std::string e = error_of("agents: [{name: x, type: nope}]\n");
  EXPECT_NE(e.find("x.yaml: unknown agent type 'nope'; known agents: "), std::string::npos) << e;
  EXPECT_NE(e.find("level_meter"), std::string::npos) << e;
}

TEST(Graph, UnknownParameterListsKnownOnes) {
  EXPECT_EQ(error_of("agents: [{name: t, type: test_tone, params: {freq: 3}}]\n"),
            "x.yaml: agent 't' (test_tone) has no parameter 'freq'; its parameters: frequency");
}

TEST(Graph, OutOfRangeParameter) {
  EXPECT_EQ(error_of("agents: [{name: t, type: test_tone, params: {frequency: 30000}}]\n"),
            "x.yaml: t.frequency: expected a number in [1, 20000] (Hz), got '30000'");
  EXPECT_EQ(error_of("agents: [{name: t, type: test_tone}]\n", 1, {"t.frequency=-5"}),
            "--set: t.frequency: expected a number in [1, 20000] (Hz), got '-5'");
  EXPECT_EQ(error_of("agents: [{name: t, type: test_tone}]\n", 1, {"u.frequency=5"}),
            "--set u.frequency: set x has no agent 'u'");
}

TEST(Graph, WiringErrors) {
  EXPECT_EQ(error_of("agents: [{name: p, type: test_passthrough}]\n"),
            "x.yaml: audio input p.in is not connected (add it under audio:)");
  EXPECT_EQ(error_of("agents: [{name: p, type: test_passthrough}]\naudio: [{from: input, to: p.mics}]\n"),
            "x.yaml: audio[0]: agent 'p' has no audio input 'mics' (inputs: in)");
  EXPECT_EQ(error_of("agents: [{name: p, type: test_passthrough}]\naudio: [{from: 'input[3]', to: p.in}]\n", 2),
            "x.yaml: audio[0]: 'input[3]' asks for channel 3 but the source has 2");
  EXPECT_EQ(error_of("agents: [{name: s, type: test_sink16k}]\naudio: [{from: input, to: s.in}]\n", 3),
            "x.yaml: audio[0]: s.in takes 1 channel(s), 'input' gives 3");
  EXPECT_EQ(error_of(R"(
agents: [{name: a, type: test_passthrough}, {name: b, type: test_passthrough}]
audio: [{from: a.out, to: b.in}, {from: b.out, to: a.in}]
)"),
            "x.yaml: audio[0]: the source's channel count depends on inputs that are never connected (or on a cycle)");
}

TEST(Graph, InputChannelsMustMatchTheArray) {
  EXPECT_EQ(error_of("array: aira3\nagents: [{name: l, type: level_meter}]\naudio: [{from: input, to: l.in}]\n", 2),
            "the input has 2 channels but array 'aira3' has 3 mics (one channel per mic)");
}
