#pragma once
// A set turned into running objects: agent hosts in process order, topic queues, audio edges.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "masa/dsp/resampler.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/bus.hpp"
#include "masa/runtime/set_config.hpp"

namespace masa::rt {

// One agent with everything the host keeps beside it.
class AgentHost {
 public:
  AgentHost(std::string name, std::string type, std::unique_ptr<Agent> agent);
  const std::string& name() const { return name_; }
  const std::string& type() const { return type_; }
  Agent& agent() { return *agent_; }
  const Agent& agent() const { return *agent_; }
  Declaration& declaration() { return decl_; }
  const Declaration& declaration() const { return decl_; }
  AgentStatistics& stats() { return stats_; }
  const AgentStatistics& stats() const { return stats_; }
  AudioInput* find_input(const std::string& port);
  AudioOutput* find_output(const std::string& port);
  // Applies one parameter; throws ConfigError naming agent, parameter and what is expected.
  void set_param(const std::string& param, const std::string& value, const std::string& where);

 private:
  std::string name_, type_;
  std::unique_ptr<Agent> agent_;
  Declaration decl_;
  AgentStatistics stats_;
};

struct AudioEdge {
  int source_agent = -1;  // index into Graph::agents, -1 = the input signal
  AudioOutput* source_port = nullptr;
  std::vector<int> channels;  // source channels taken, in order
  int dest_agent = -1;
  AudioInput* dest_port = nullptr;
  std::unique_ptr<dsp::StreamResampler> resampler;  // when the rates differ
  std::vector<float> interleaved_in, interleaved_out;
};

// One block of an edge: src[k] (`frames` samples) is the edge's k-th source channel; copies it
// into the destination port, through the edge's resampler when the rates differ (never more
// than the port holds: the converter keeps the rest for the next block). Both executors move
// audio with this. Allocation-free.
void fill_edge(AudioEdge& edge, const float* const* src, int frames);

struct GraphOptions {
  std::filesystem::path data_dir;
  int input_channels = 0;
  std::vector<ParamOverride> overrides;
};

struct Graph {
  std::string set_name;
  std::optional<ArrayGeometry> array;
  int input_channels = 0;
  std::vector<std::unique_ptr<AgentHost>> agents;  // in process order (audio sources first)
  std::vector<std::unique_ptr<TopicQueue>> topics;
  std::vector<AudioEdge> edges;
  std::vector<std::string> notices;  // things the user should know (unused topics …)

  AgentHost* find_agent(const std::string& name);
  TopicQueue* find_topic(const std::string& name);
};

// Instantiates, parameterizes and wires a set. Throws ConfigError with a message for the user.
Graph build_graph(const SetConfig& set, const GraphOptions& options);

// A single agent by type with default parameters, for `masa agents` and docs.
std::unique_ptr<AgentHost> make_declared_agent(const std::string& type);

}  // namespace masa::rt
