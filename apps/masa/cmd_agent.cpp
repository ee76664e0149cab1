// masa agent NAME: one agent as its own process (the distributed executor, docs/design.md §3.3). Audio
// over JACK ports (48 kHz: input_1..K and one port per output channel), messages over DDS
// under their ROS 2 names. Prints a MASA_READY line once running; SIGINT/SIGTERM stop it.
#include <fstream>
#include <iostream>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "command_registry.hpp"
#include "live_host.hpp"
#include "masa/dds/live_transport.hpp"
#include "stats_publisher.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/registry.hpp"

namespace {

namespace rt = masa::rt;
namespace fs = std::filesystem;

struct AgentRequest {
  std::string name, type, in_set, params_file, array, client, secure;
  std::vector<std::string> sets, connect;
  int channels = 0;
  bool no_jack = false, no_type_info = false, json = false;
  double duration = 0, status_interval = 0;
};

std::vector<std::pair<std::string, std::string>> read_params_file(const fs::path& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    throw rt::ConfigError("--params " + path.string() + ": cannot read the file");
  } catch (const YAML::Exception& e) {
    throw rt::ConfigError("--params " + path.string() + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw rt::ConfigError("--params " + path.string() + ": expected a mapping of parameter: value");
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (!kv.second.IsScalar()) throw rt::ConfigError("--params " + path.string() + ": " + key + ": expected a single value");
    out.emplace_back(key, kv.second.as<std::string>());
  }
  return out;
}

// The one-agent set this process runs.
rt::SetConfig agent_set(const AgentRequest& r, const fs::path& data_dir, int& input_channels) {
  rt::SetConfig set;
  rt::AgentInstanceConfig inst;
  if (!r.in_set.empty()) {
    const rt::SetConfig full = rt::load_set(r.in_set, data_dir);
    const rt::AgentInstanceConfig* found = nullptr;
    std::string names;
    for (const auto& a : full.agents) {
      names += (names.empty() ? "" : ", ") + a.name;
      if (a.name == r.name) found = &a;
    }
    if (found == nullptr) throw rt::ConfigError("--in-set " + r.in_set + ": the set has no agent '" + r.name + "' (agents: " + names + ")");
    inst = *found;
    set.name = full.name + "/" + r.name;
    set.array = full.array;
    set.topics = full.topics;
    set.source = full.source;
    for (const auto& e : full.audio) {
      if (e.to.rfind(r.name + ".", 0) != 0) continue;
      if (e.from.rfind("input", 0) != 0 || (e.from.size() > 5 && e.from[5] != '[')) {
        throw rt::ConfigError(full.source.string() + ": " + e.from + " → " + e.to +
                              ": audio between agents of different processes is not supported; use a JackAudio topic");
      }
      set.audio.push_back(e);
    }
  } else {
    inst.name = r.name;
    inst.type = r.type.empty() ? r.name : r.type;
    set.name = inst.name;
    auto probe = rt::make_declared_agent(inst.type);
    if (!probe) {
      std::string known;
      for (const auto& n : rt::AgentRegistry::instance().names()) known += (known.empty() ? "" : ", ") + n;
      throw rt::ConfigError("unknown agent type '" + inst.type + "'; known agents: " + known);
    }
    for (const auto& in : probe->declaration().inputs()) {
      std::string from = "input";
      const int want = in->spec().channels;
      if (want > 0) {
        from = "input[";
        for (int c = 0; c < want; ++c) from += (c ? "," : "") + std::to_string(c);
        from += "]";
      }
      set.audio.push_back({from, inst.name + "." + in->name()});
    }
    if (!set.audio.empty()) set.array = r.array.empty() ? (r.channels > 0 ? "" : "aira3") : r.array;
  }
  if (!r.params_file.empty())
    for (auto& kv : read_params_file(r.params_file)) inst.params.push_back(kv);
  for (const auto& s : r.sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw rt::ConfigError("--set " + s + ": expected PARAM=VALUE");
    std::string key = s.substr(0, eq);
    if (key.rfind(r.name + ".", 0) == 0) key = key.substr(r.name.size() + 1);
    inst.params.emplace_back(key, s.substr(eq + 1));
  }
  if (!r.array.empty()) set.array = r.array;
  set.agents.push_back(inst);
  input_channels = r.channels;
  if (input_channels == 0 && !set.audio.empty()) {
    input_channels = set.array.empty() ? 1 : rt::load_array(set.array, data_dir).mic_count();
  }
  return set;
}

std::function<int()> add_agent(CLI::App& app) {
  auto r = std::make_shared<AgentRequest>();
  app.add_option("name", r->name, "agent instance name (also its type unless --type or --in-set says otherwise)")->required();
  app.add_option("--type", r->type, "agent type (see `masa agents`)");
  app.add_option("--in-set", r->in_set, "take type, parameters, array and audio inputs from this set's agent NAME");
  app.add_option("--params", r->params_file, "YAML file of parameter: value");
  app.add_option("--set", r->sets, "override a parameter: PARAM=VALUE (repeatable)");
  app.add_option("--array", r->array, "array of the mic inputs (default aira3 when the agent takes audio)");
  app.add_option("--channels", r->channels, "number of JACK inputs (default: the array's mic count)")->check(CLI::Range(1, 64));
  app.add_option("--client", r->client, "JACK client name (default NAME)");
  app.add_option("--connect", r->connect, "JACK port to connect to input_1, input_2, … in order (repeatable)");
  app.add_flag("--no-jack", r->no_jack, "no JACK: periods from the system clock, silent input (message-only agents)");
  app.add_flag("--no-type-info", r->no_type_info, "register DDS types without XTypes information, as ROS 2 does");
  app.add_option("--secure", r->secure, "DDS Security with this keystore (masa keystore DIR; default $MASA_DDS_SECURITY)");
  app.add_option("--duration", r->duration, "stop after this many seconds (default: run until SIGINT/SIGTERM)")->check(CLI::NonNegativeNumber);
  app.add_option("--status-interval", r->status_interval, "log statistics this often (s)")->check(CLI::NonNegativeNumber);
  app.add_flag("--json", r->json, "print the statistics as JSON when stopping");
  app.footer("Messages go over DDS (Cyclone) on ROS_DOMAIN_ID with ROS 2 names (rt/<topic>, pkg::msg::dds_::T_).\n"
             "Once running it prints one line `MASA_READY {json}` on stdout (client, ports, pid).");
  return [r] {
    masa::cli::block_stop_signals();
    const fs::path data_dir = rt::default_data_dir();
    int input_channels = 0;
    const rt::SetConfig set = agent_set(*r, data_dir, input_channels);
    rt::GraphOptions gopt;
    gopt.data_dir = data_dir;
    gopt.input_channels = input_channels;
    rt::Graph graph = rt::build_graph(set, gopt);
    masa::dds::TransportOptions topt;
    topt.type_information = !r->no_type_info;
    topt.security_dir = r->secure;
    std::unique_ptr<masa::dds::LiveDdsTransport> dds;
    try {
      dds = std::make_unique<masa::dds::LiveDdsTransport>(topt);
    } catch (const std::runtime_error& e) {
      throw rt::ConfigError(e.what());
    }
    masa::live::LiveOptions lopt;
    lopt.client_name = r->client.empty() ? r->name : r->client;
    lopt.use_jack = !r->no_jack;
    lopt.single_agent_port_names = true;
    lopt.transport = dds.get();
    masa::live::LiveExecutor exec(graph, lopt);
    rt::ConfigureContext ctx;
    ctx.data_dir = data_dir;
    ctx.info = [](const std::string& s) { spdlog::info("{}", s); };
    ctx.warn = [](const std::string& s) { spdlog::warn("{}", s); };
    masa::cli::LiveHostOptions hopt;
    hopt.name = r->name;
    hopt.duration_s = r->duration;
    hopt.connect_inputs = r->connect;
    hopt.json = r->json;
    hopt.status_interval_s = r->status_interval;
    hopt.transport_stats = [&dds] { return dds->dds().statistics(); };
    hopt.publish_stats = masa::cli::stats_publisher(dds->dds());
    const int rc = masa::cli::run_live(exec, ctx, hopt);
    const auto tstats = dds->dds().statistics();
    for (const auto& rd : tstats["readers"]) {
      if (rd["malformed"].get<uint64_t>() > 0) {
        spdlog::warn("{}: {} malformed samples dropped on {} (last: {})", r->name, rd["malformed"].get<uint64_t>(),
                     rd["topic"].get<std::string>(), rd["last_malformed"].get<std::string>());
      }
    }
    return rc;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("agent", "run one agent as its own process (JACK audio, DDS messages)", add_agent)
