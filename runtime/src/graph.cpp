#include "masa/runtime/graph.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <set>

#include "masa/runtime/array_config.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::rt {

AgentHost::AgentHost(std::string name, std::string type, std::unique_ptr<Agent> agent)
    : name_(std::move(name)), type_(std::move(type)), agent_(std::move(agent)) {
  agent_->declare(decl_);
}

AudioInput* AgentHost::find_input(const std::string& port) {
  for (auto& p : decl_.inputs())
    if (p->name() == port) return p.get();
  return nullptr;
}

AudioOutput* AgentHost::find_output(const std::string& port) {
  for (auto& p : decl_.outputs())
    if (p->name() == port) return p.get();
  return nullptr;
}

void AgentHost::set_param(const std::string& param, const std::string& value, const std::string& where) {
  ParamDecl* p = decl_.find_param(param);
  if (p == nullptr) {
    std::string known;
    for (const auto& q : decl_.params()) known += (known.empty() ? "" : ", ") + q.name();
    throw ConfigError(where + ": agent '" + name_ + "' (" + type_ + ") has no parameter '" + param + "'" +
                      (known.empty() ? " (it has none)" : "; its parameters: " + known));
  }
  if (auto err = p->set_from_text(value)) {
    throw ConfigError(where + ": " + name_ + "." + param + ": " + *err);
  }
}

AgentHost* Graph::find_agent(const std::string& name) {
  for (auto& a : agents)
    if (a->name() == name) return a.get();
  return nullptr;
}

TopicQueue* Graph::find_topic(const std::string& name) {
  for (auto& t : topics)
    if (t->name() == name) return t.get();
  return nullptr;
}

std::unique_ptr<AgentHost> make_declared_agent(const std::string& type) {
  auto agent = AgentRegistry::instance().create(type);
  if (!agent) return nullptr;
  return std::make_unique<AgentHost>(type, type, std::move(agent));
}

namespace {

struct Endpoint {
  std::string agent;  // "input" for the mic signal
  std::string port;
  std::vector<int> channels;  // empty = all
};

Endpoint parse_endpoint(const std::string& text, const std::string& where) {
  Endpoint e;
  std::string base = text;
  const auto br = text.find('[');
  if (br != std::string::npos) {
    if (text.back() != ']') throw ConfigError(where + ": '" + text + "': expected NAME[c, ...]");
    base = text.substr(0, br);
    const std::string list = text.substr(br + 1, text.size() - br - 2);
    size_t pos = 0;
    while (pos <= list.size()) {
      size_t comma = list.find(',', pos);
      if (comma == std::string::npos) comma = list.size();
      std::string item = list.substr(pos, comma - pos);
      item.erase(0, item.find_first_not_of(' '));
      item.erase(item.find_last_not_of(' ') + 1);
      int c = -1;
      auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), c);
      if (ec != std::errc() || p != item.data() + item.size() || c < 0) {
        throw ConfigError(where + ": '" + text + "': channel '" + item + "' is not a channel index");
      }
      e.channels.push_back(c);
      pos = comma + 1;
    }
  }
  const auto dot = base.find('.');
  if (dot == std::string::npos) {
    e.agent = base;
  } else {
    e.agent = base.substr(0, dot);
    e.port = base.substr(dot + 1);
  }
  return e;
}

std::string port_names(const auto& ports) {
  std::string s;
  for (const auto& p : ports) s += (s.empty() ? "" : ", ") + p->name();
  return s.empty() ? "none" : s;
}

}  // namespace

Graph build_graph(const SetConfig& set, const GraphOptions& options) {
  const std::string where = set.source.empty() ? "set " + set.name : set.source.string();
  Graph g;
  g.set_name = set.name;
  g.input_channels = options.input_channels;

  // 1. Agents, with the set's parameters and then the command line's.
  std::vector<std::unique_ptr<AgentHost>> hosts;
  for (const auto& inst : set.agents) {
    auto agent = AgentRegistry::instance().create(inst.type);
    if (!agent) {
      std::string known;
      for (const auto& n : AgentRegistry::instance().names()) known += (known.empty() ? "" : ", ") + n;
      throw ConfigError(where + ": unknown agent type '" + inst.type + "'; known agents: " + known);
    }
    auto host = std::make_unique<AgentHost>(inst.name, inst.type, std::move(agent));
    for (const auto& [k, v] : inst.params) host->set_param(k, v, where);
    hosts.push_back(std::move(host));
  }
  auto host_index = [&](const std::string& name) -> int {
    for (size_t i = 0; i < hosts.size(); ++i)
      if (hosts[i]->name() == name) return static_cast<int>(i);
    return -1;
  };
  for (const auto& o : options.overrides) {
    const int i = host_index(o.agent);
    if (i < 0) throw ConfigError("--set " + o.agent + "." + o.param + ": set " + set.name + " has no agent '" + o.agent + "'");
    hosts[static_cast<size_t>(i)]->set_param(o.param, o.value, "--set");
  }

  // 2. The array, checked against the input.
  if (!set.array.empty()) {
    g.array = load_array(set.array, options.data_dir);
    if (options.input_channels > 0 && g.array->mic_count() != options.input_channels) {
      throw ConfigError("the input has " + std::to_string(options.input_channels) + " channels but array '" +
                        g.array->name + "' has " + std::to_string(g.array->mic_count()) + " mics (one channel per mic)");
    }
  }

  // 3. Audio edges. An output declared with 0 channels has as many as its agent's first input,
  // so edges are wired in passes until every source's channel count is known.
  auto output_channels = [&](AgentHost& h, const AudioOutput& out) -> int {
    if (out.spec().channels > 0) return out.spec().channels;
    if (h.declaration().inputs().empty()) {
      throw ConfigError("agent " + h.type() + ": output '" + out.name() + "' declares no channels and has no input to follow");
    }
    const AudioInput& first = *h.declaration().inputs().front();
    return first.connected() ? first.channels() : 0;  // 0 = not known yet
  };
  std::vector<std::pair<int, int>> deps;  // (source host, dest host)
  std::vector<AudioEdge> edges;
  std::vector<size_t> pending;
  for (size_t i = 0; i < set.audio.size(); ++i) pending.push_back(i);
  while (!pending.empty()) {
    std::vector<size_t> later;
    for (size_t i : pending) {
      const std::string ew = where + ": audio[" + std::to_string(i) + "]";
      const Endpoint from = parse_endpoint(set.audio[i].from, ew);
      const Endpoint to = parse_endpoint(set.audio[i].to, ew);
      AudioEdge e;
      int source_channels = 0;
      int source_rate = kSampleRate;
      if (from.agent == "input" && from.port.empty()) {
        e.source_agent = -1;
        source_channels = options.input_channels;
      } else {
        e.source_agent = host_index(from.agent);
        if (e.source_agent < 0) throw ConfigError(ew + ": from '" + set.audio[i].from + "': no agent '" + from.agent + "' in the set");
        auto& src = *hosts[static_cast<size_t>(e.source_agent)];
        e.source_port = src.find_output(from.port);
        if (e.source_port == nullptr) {
          throw ConfigError(ew + ": agent '" + from.agent + "' has no audio output '" + from.port +
                            "' (outputs: " + port_names(src.declaration().outputs()) + ")");
        }
        source_channels = output_channels(src, *e.source_port);
        source_rate = e.source_port->spec().rate;
        if (source_channels == 0) {
          later.push_back(i);
          continue;
        }
      }
      if (from.channels.empty()) {
        for (int c = 0; c < source_channels; ++c) e.channels.push_back(c);
      } else {
        for (int c : from.channels) {
          if (c >= source_channels) {
            throw ConfigError(ew + ": '" + set.audio[i].from + "' asks for channel " + std::to_string(c) + " but the source has " +
                              std::to_string(source_channels));
          }
        }
        e.channels = from.channels;
      }
      e.dest_agent = host_index(to.agent);
      if (e.dest_agent < 0) throw ConfigError(ew + ": to '" + set.audio[i].to + "': no agent '" + to.agent + "' in the set");
      auto& dst = *hosts[static_cast<size_t>(e.dest_agent)];
      e.dest_port = dst.find_input(to.port);
      if (e.dest_port == nullptr) {
        throw ConfigError(ew + ": agent '" + to.agent + "' has no audio input '" + to.port + "' (inputs: " +
                          port_names(dst.declaration().inputs()) + ")");
      }
      if (e.dest_port->connected()) throw ConfigError(ew + ": " + set.audio[i].to + " is already connected");
      const int want = e.dest_port->spec().channels;
      const int got = static_cast<int>(e.channels.size());
      if (got == 0) throw ConfigError(ew + ": '" + set.audio[i].from + "' gives no channels");
      if (want > 0 && want != got) {
        throw ConfigError(ew + ": " + set.audio[i].to + " takes " + std::to_string(want) + " channel(s), '" + set.audio[i].from +
                          "' gives " + std::to_string(got));
      }
      e.dest_port->allocate(got);
      e.dest_port->mark_connected();
      if (source_rate != e.dest_port->spec().rate) {
        e.resampler = std::make_unique<dsp::StreamResampler>();
        e.resampler->configure({static_cast<double>(source_rate), static_cast<double>(e.dest_port->spec().rate), got,
                                static_cast<size_t>(max_frames_per_block(source_rate))});
        e.interleaved_in.resize(static_cast<size_t>(got) * static_cast<size_t>(max_frames_per_block(source_rate)));
        e.interleaved_out.resize(static_cast<size_t>(got) * e.resampler->max_output_frames());
      }
      if (e.source_agent >= 0) deps.emplace_back(e.source_agent, e.dest_agent);
      edges.push_back(std::move(e));
    }
    if (later.size() == pending.size()) {
      throw ConfigError(where + ": audio[" + std::to_string(later.front()) + "]: the source's channel count depends on inputs " +
                        "that are never connected (or on a cycle)");
    }
    pending = std::move(later);
  }
  for (auto& h : hosts) {
    for (auto& in : h->declaration().inputs()) {
      if (!in->connected()) {
        throw ConfigError(where + ": audio input " + h->name() + "." + in->name() + " is not connected (add it under audio:)");
      }
    }
    for (auto& out : h->declaration().outputs()) out->allocate(output_channels(*h, *out));
  }

  // 4. Process order: audio sources before their consumers, otherwise as listed.
  const size_t n = hosts.size();
  std::vector<int> indegree(n, 0);
  for (auto [a, b] : deps) ++indegree[static_cast<size_t>(b)];
  std::vector<int> order;
  std::vector<bool> done(n, false);
  while (order.size() < n) {
    bool progressed = false;
    for (size_t i = 0; i < n; ++i) {
      if (done[i] || indegree[i] != 0) continue;
      done[i] = true;
      order.push_back(static_cast<int>(i));
      for (auto [a, b] : deps)
        if (a == static_cast<int>(i)) --indegree[static_cast<size_t>(b)];
      progressed = true;
      break;
    }
    if (!progressed) {
      std::string cyc;
      for (size_t i = 0; i < n; ++i)
        if (!done[i]) cyc += (cyc.empty() ? "" : ", ") + hosts[i]->name();
      throw ConfigError(where + ": audio edges form a cycle among " + cyc + "; feedback must go through a topic");
    }
  }
  std::vector<int> new_index(n);
  for (size_t k = 0; k < n; ++k) new_index[static_cast<size_t>(order[k])] = static_cast<int>(k);
  for (auto& e : edges) {
    if (e.source_agent >= 0) e.source_agent = new_index[static_cast<size_t>(e.source_agent)];
    e.dest_agent = new_index[static_cast<size_t>(e.dest_agent)];
  }
  for (int i : order) g.agents.push_back(std::move(hosts[static_cast<size_t>(i)]));
  // Edges grouped by destination in process order, so the executor fills inputs just in time.
  std::stable_sort(edges.begin(), edges.end(), [](const AudioEdge& a, const AudioEdge& b) { return a.dest_agent < b.dest_agent; });
  g.edges = std::move(edges);

  // 5. Topics: matched by (remapped) name; one type per topic.
  std::map<std::string, size_t> topic_index;
  auto remapped = [&](const AgentHost& h, const std::string& topic) {
    for (const auto& inst : set.agents) {
      if (inst.name != h.name()) continue;
      auto it = inst.remap.find(topic);
      if (it != inst.remap.end()) return it->second;
    }
    return topic;
  };
  auto topic_for = [&](const std::string& name, const TopicType& type, const std::string& who) -> TopicQueue& {
    auto it = topic_index.find(name);
    if (it == topic_index.end()) {
      TopicSettings ts;
      if (auto s = set.topics.find(name); s != set.topics.end()) ts = s->second;
      g.topics.push_back(std::make_unique<TopicQueue>(name, type, ts));
      it = topic_index.emplace(name, g.topics.size() - 1).first;
    }
    TopicQueue& q = *g.topics[it->second];
    if (std::string(q.type().ros_type) != type.ros_type) {
      throw ConfigError(where + ": topic " + name + " carries " + q.type().ros_type + " but " + who + " uses it as " + type.ros_type);
    }
    return q;
  };
  for (auto& h : g.agents) {
    for (auto& p : h->declaration().publishers()) {
      const std::string name = remapped(*h, p->topic());
      TopicQueue& q = topic_for(name, p->type(), h->name());
      q.publishers().push_back(h.get());
      p->bind(nullptr, static_cast<int>(topic_index[name]), name);
    }
  }
  for (auto& h : g.agents) {
    for (auto& s : h->declaration().subscriptions()) {
      const std::string name = remapped(*h, s->topic());
      TopicQueue& q = topic_for(name, s->type(), h->name());
      q.subscribers().push_back({s.get(), h.get()});
    }
  }
  for (const auto& [name, ts] : set.topics) {
    if (!topic_index.count(name)) g.notices.push_back("topics." + name + ": no agent of the set uses this topic");
  }
  for (auto& q : g.topics) {
    if (q->publishers().empty() && !q->subscribers().empty()) {
      g.notices.push_back("topic " + q->name() + " has subscribers but no publisher in this set");
    }
  }
  return g;
}

}  // namespace masa::rt
