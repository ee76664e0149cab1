#pragma once
// An agent set (configs/sets/*.yaml) as plain data, and its loader.
//
//   name: Linear
//   description: soundloc → dummy optimizer → phase beamformer → demucs
//   array: aira3                      # configs/arrays/aira3.yaml
//   agents:
//     - name: soundloc                # instance name (type defaults to it)
//       type: soundloc
//       params: {max_sources: 3}
//       remap: {/theta_est: /theta_est}
//   audio:                            # audio edges; `input` is the mic signal
//     - {from: input, to: soundloc.mics}
//     - {from: "input[0]", to: freqselect.mic}
//   topics:
//     /theta: {latency: 0.0, depth: 64}
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "masa/runtime/bus.hpp"

namespace masa::rt {

struct AgentInstanceConfig {
  std::string name;
  std::string type;
  std::vector<std::pair<std::string, std::string>> params;  // in file order
  std::map<std::string, std::string> remap;                 // declared topic → actual topic
};

struct AudioEdgeConfig {
  std::string from;  // "input", "input[0,1]", "agent.port", "agent.port[1]"
  std::string to;    // "agent.port"
};

struct SetConfig {
  std::string name;
  std::string description;
  std::string array;  // array name (configs/arrays/NAME.yaml) or a path; empty = none
  std::vector<AgentInstanceConfig> agents;
  std::vector<AudioEdgeConfig> audio;
  std::map<std::string, TopicSettings> topics;
  std::filesystem::path source;  // the file it came from, for messages
};

// Loads a set by name (data_dir/configs/sets/NAME.yaml) or by path. Throws ConfigError naming
// the file and field.
SetConfig load_set(const std::string& name_or_path, const std::filesystem::path& data_dir);
SetConfig parse_set(const std::string& yaml_text, const std::filesystem::path& source);
std::vector<std::string> available_sets(const std::filesystem::path& data_dir);

// A `--set agent.param=value` override.
struct ParamOverride {
  std::string agent, param, value;
};
ParamOverride parse_override(const std::string& text);  // throws ConfigError

}  // namespace masa::rt
