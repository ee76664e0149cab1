// Every shipped set (configs/sets) wires up with the real agents: agent types, parameter
// names and values, ports, channel counts and topic types are all checked by the graph
// builder (configure(), which may need model files, is not called here).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/registry.hpp"

using namespace masa::rt;

TEST(ShippedSets, BuildWithTheRealAgents) {
  const std::filesystem::path data = MASA_SOURCE_DIR;
  int built = 0;
  for (const auto& name : available_sets(data)) {
    const SetConfig set = load_set(name, data);
    std::string missing;
    for (const auto& a : set.agents)
      if (!AgentRegistry::instance().contains(a.type)) missing += " " + a.type;
    if (!missing.empty()) {
      // Agents still being built land with their own issues; the set must at least parse.
      std::printf("set %s not built: agents not registered yet:%s\n", name.c_str(), missing.c_str());
      continue;
    }
    GraphOptions o;
    o.data_dir = data;
    o.input_channels = set.array.empty() ? 3 : load_array(set.array, data).mic_count();
    EXPECT_NO_THROW(build_graph(set, o)) << name;
    ++built;
  }
  EXPECT_GE(built, 2);  // Levels and Linear at least
}

// FixedSteering (the onlinesqa sweeps, scripts/sweeps/onlinesqa_sweeps.sh): the beamformer, demucs
// and onlinesqa only, and nothing publishes /theta, so the steering stays at initial_doa.
TEST(ShippedSets, FixedSteeringNeverMovesTheBeam) {
  const std::filesystem::path data = MASA_SOURCE_DIR;
  const SetConfig set = load_set("FixedSteering", data);
  std::vector<std::string> types;
  for (const auto& a : set.agents) types.push_back(a.type);
  EXPECT_EQ(types, (std::vector<std::string>{"beamformphase", "demucs", "onlinesqa"}));
  GraphOptions o;
  o.data_dir = data;
  o.input_channels = load_array(set.array, data).mic_count();
  o.overrides = {parse_override("beamformphase.initial_doa=15"), parse_override("demucs.input_length=0.064"),
                 parse_override("onlinesqa.window=0.5"), parse_override("onlinesqa.hop=0.5")};
  const Graph g = build_graph(set, o);
  EXPECT_NE(std::find(g.notices.begin(), g.notices.end(),
                      "topic /theta has subscribers but no publisher in this set"),
            g.notices.end());
}
