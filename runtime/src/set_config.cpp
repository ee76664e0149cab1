#include "masa/runtime/set_config.hpp"

#include "yaml_errors.hpp"

namespace masa::rt {

std::filesystem::path resolve_set_path(const std::string& name_or_path, const std::filesystem::path& data_dir);

using yaml_detail::fail;
using yaml_detail::scalar_text;

namespace {

SetConfig parse_set_yaml(const std::string& text, const std::filesystem::path& source_path) {
  const std::string source = source_path.string();
  YAML::Node root = yaml_detail::load_text(text, source);
  if (!root.IsMap()) fail(source, "(top level)", root, "expected a mapping with name, agents, audio, topics");
  SetConfig set;
  set.source = source_path;
  set.name = root["name"] ? scalar_text(root["name"], source, "name") : source_path.stem().string();
  if (root["description"]) set.description = scalar_text(root["description"], source, "description");
  if (root["array"]) set.array = scalar_text(root["array"], source, "array");

  const YAML::Node agents = root["agents"];
  if (!agents || !agents.IsSequence() || agents.size() == 0) {
    fail(source, "agents", agents ? agents : root, "expected a non-empty list of agents");
  }
  for (size_t i = 0; i < agents.size(); ++i) {
    const std::string field = "agents[" + std::to_string(i) + "]";
    const YAML::Node a = agents[i];
    AgentInstanceConfig inst;
    if (a.IsScalar()) {
      inst.name = inst.type = a.Scalar();
    } else if (a.IsMap()) {
      if (!a["name"] && !a["type"]) fail(source, field, a, "needs a name or a type");
      inst.type = a["type"] ? scalar_text(a["type"], source, field + ".type") : scalar_text(a["name"], source, field + ".name");
      inst.name = a["name"] ? scalar_text(a["name"], source, field + ".name") : inst.type;
      if (const YAML::Node p = a["params"]) {
        if (!p.IsMap()) fail(source, field + ".params", p, "expected a mapping of parameter: value");
        for (const auto& kv : p) {
          const std::string key = scalar_text(kv.first, source, field + ".params (a key)");
          inst.params.emplace_back(key, scalar_text(kv.second, source, field + ".params." + key));
        }
      }
      if (const YAML::Node r = a["remap"]) {
        if (!r.IsMap()) fail(source, field + ".remap", r, "expected a mapping of topic: topic");
        for (const auto& kv : r) {
          const std::string from = scalar_text(kv.first, source, field + ".remap (a key)");
          inst.remap[from] = scalar_text(kv.second, source, field + ".remap." + from);
        }
      }
    } else {
      fail(source, field, a, "expected an agent name or a mapping");
    }
    for (const auto& other : set.agents)
      if (other.name == inst.name) fail(source, field, a, "agent name '" + inst.name + "' used twice");
    set.agents.push_back(std::move(inst));
  }

  if (const YAML::Node audio = root["audio"]) {
    if (!audio.IsSequence()) fail(source, "audio", audio, "expected a list of {from, to}");
    for (size_t i = 0; i < audio.size(); ++i) {
      const std::string field = "audio[" + std::to_string(i) + "]";
      const YAML::Node e = audio[i];
      if (!e.IsMap() || !e["from"] || !e["to"]) fail(source, field, e, "expected {from: SOURCE, to: AGENT.PORT}");
      set.audio.push_back({scalar_text(e["from"], source, field + ".from"), scalar_text(e["to"], source, field + ".to")});
    }
  }

  if (const YAML::Node topics = root["topics"]) {
    if (!topics.IsMap()) fail(source, "topics", topics, "expected a mapping of topic: {latency, depth}");
    for (const auto& kv : topics) {
      const std::string name = scalar_text(kv.first, source, "topics (a key)");
      const std::string field = "topics." + name;
      TopicSettings ts;
      const YAML::Node t = kv.second;
      if (!t.IsMap()) fail(source, field, t, "expected {latency: seconds, depth: count}");
      for (const auto& f : t) {
        const std::string k = scalar_text(f.first, source, field + " (a key)");
        if (k != "latency" && k != "depth" && k != "channels")
          fail(source, field + "." + k, f.first, "unknown field (expected latency, depth, channels)");
      }
      try {
        if (t["latency"]) ts.latency_s = t["latency"].as<double>();
        if (t["depth"]) ts.depth = t["depth"].as<size_t>();
        if (t["channels"]) ts.audio_channels = t["channels"].as<int>();
      } catch (const YAML::Exception&) {
        fail(source, field, t, "latency must be seconds ≥ 0, depth and channels positive integers");
      }
      if (!(ts.latency_s >= 0) || ts.latency_s > 60) fail(source, field + ".latency", t, "expected seconds in [0, 60]");
      if (ts.depth == 0 || ts.depth > 100000) fail(source, field + ".depth", t, "expected a count in [1, 100000]");
      if (ts.audio_channels < 1 || ts.audio_channels > 16) fail(source, field + ".channels", t, "expected 1 to 16");
      set.topics[name] = ts;
    }
  }
  for (const auto& kv : root) {
    const std::string key = scalar_text(kv.first, source, "(a key)");
    if (key != "name" && key != "description" && key != "array" && key != "agents" && key != "audio" && key != "topics") {
      fail(source, key, kv.first, "unknown field (expected name, description, array, agents, audio, topics)");
    }
  }
  return set;
}

}  // namespace

SetConfig parse_set(const std::string& text, const std::filesystem::path& source_path) {
  return yaml_detail::with_file_errors(source_path.string(), [&] { return parse_set_yaml(text, source_path); });
}

SetConfig load_set(const std::string& name_or_path, const std::filesystem::path& data_dir) {
  const auto path = resolve_set_path(name_or_path, data_dir);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    std::string known;
    for (const auto& n : available_sets(data_dir)) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError("unknown set '" + name_or_path + "' (no " + path.string() + "); known sets: " + known);
  }
  return parse_set(yaml_detail::read_text_file(path.string(), "the set file"), path);
}

ParamOverride parse_override(const std::string& text) {
  const auto eq = text.find('=');
  const auto dot = text.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
    throw ConfigError("--set " + text + ": expected AGENT.PARAM=VALUE");
  }
  return {text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1)};
}

}  // namespace masa::rt
