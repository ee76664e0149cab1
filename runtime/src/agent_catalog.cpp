#include "masa/runtime/agent_catalog.hpp"

#include <sstream>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/registry.hpp"
#include "masa/runtime/topic_type.hpp"

namespace masa::rt {

namespace {

std::string channels_text(int ch) { return ch == 0 ? "any" : std::to_string(ch); }

std::string range_text(const ParamDecl& p) {
  std::ostringstream os;
  os.precision(10);
  if (!p.allowed().empty()) {
    for (size_t i = 0; i < p.allowed().size(); ++i) os << (i ? " \\| " : "") << p.allowed()[i];
  } else if (p.min_value() && p.max_value()) {
    os << "[" << *p.min_value() << ", " << *p.max_value() << "]";
  } else if (p.min_value()) {
    os << "≥ " << *p.min_value();
  }
  return os.str();
}

}  // namespace

nlohmann::json agents_json() {
  nlohmann::json all = nlohmann::json::array();
  for (const auto& name : AgentRegistry::instance().names()) {
    auto host = make_declared_agent(name);
    const Declaration& d = host->declaration();
    nlohmann::json a;
    a["name"] = name;
    a["doc"] = d.doc();
    a["latency"] = d.latency_doc();
    for (const auto& p : d.inputs())
      a["audio_inputs"].push_back({{"name", p->name()}, {"rate", p->spec().rate}, {"channels", p->spec().channels}, {"doc", p->spec().doc}});
    for (const auto& p : d.outputs())
      a["audio_outputs"].push_back({{"name", p->name()}, {"rate", p->spec().rate}, {"channels", p->spec().channels}, {"doc", p->spec().doc}});
    for (const auto& p : d.publishers())
      a["publishes"].push_back({{"topic", p->topic()}, {"type", p->ros_type()}, {"doc", p->doc()}});
    for (const auto& s : d.subscriptions())
      a["subscribes"].push_back({{"topic", s->topic()}, {"type", s->ros_type()}, {"doc", s->doc()}});
    for (const auto& p : d.params()) {
      nlohmann::json j{{"name", p.name()}, {"type", to_string(p.type())}, {"default", p.default_text()},
                       {"unit", p.unit()}, {"doc", p.doc()}};
      if (p.min_value()) j["min"] = *p.min_value();
      if (p.max_value()) j["max"] = *p.max_value();
      if (!p.allowed().empty()) j["choices"] = p.allowed();
      a["params"].push_back(j);
    }
    for (const auto& t : d.timers())
      a["timers"].push_back({{"name", t.name()}, {"period_s", t.period_seconds()}, {"doc", t.doc()}});
    for (const auto& c : d.counters()) a["counters"].push_back({{"name", c.name()}, {"doc", c.doc()}});
    for (const auto& w : d.warnings()) a["warnings"].push_back({{"name", w.name()}, {"text", w.text()}});
    all.push_back(a);
  }
  return all;
}

std::string agents_text() {
  std::ostringstream os;
  for (const auto& name : AgentRegistry::instance().names()) {
    auto host = make_declared_agent(name);
    const Declaration& d = host->declaration();
    os << name << " — " << d.doc() << "\n";
    for (const auto& p : d.inputs())
      os << "  audio in   " << p->name() << "  " << p->spec().rate << " Hz, " << channels_text(p->spec().channels) << " ch  " << p->spec().doc << "\n";
    for (const auto& p : d.outputs())
      os << "  audio out  " << p->name() << "  " << p->spec().rate << " Hz, " << channels_text(p->spec().channels) << " ch  " << p->spec().doc << "\n";
    for (const auto& p : d.publishers()) os << "  publishes  " << p->topic() << " (" << p->ros_type() << ")  " << p->doc() << "\n";
    for (const auto& s : d.subscriptions()) os << "  subscribes " << s->topic() << " (" << s->ros_type() << ")  " << s->doc() << "\n";
    for (const auto& p : d.params()) {
      os << "  param      " << p.name() << " = " << p.default_text() << "  (" << p.expectation() << ")  " << p.doc() << "\n";
    }
    for (const auto& t : d.timers()) os << "  timer      " << t.name() << " every " << t.period_seconds() << " s  " << t.doc() << "\n";
    if (!d.latency_doc().empty()) os << "  latency    " << d.latency_doc() << "\n";
    os << "\n";
  }
  return os.str();
}

std::string agents_markdown() {
  std::ostringstream os;
  os << "# Agents\n\n"
     << "Generated from the agents' own declarations by `masa agents --markdown`; do not edit by hand\n"
     << "(a test fails when this file is stale). Audio rates are in Hz; `any` channels means the port\n"
     << "takes as many channels as its source has.\n\n";
  for (const auto& name : AgentRegistry::instance().names()) {
    auto host = make_declared_agent(name);
    const Declaration& d = host->declaration();
    os << "## " << name << "\n\n" << d.doc() << "\n\n";
    if (!d.inputs().empty() || !d.outputs().empty()) {
      os << "| audio port | direction | rate | channels | what |\n|---|---|---|---|---|\n";
      for (const auto& p : d.inputs())
        os << "| `" << p->name() << "` | in | " << p->spec().rate << " | " << channels_text(p->spec().channels) << " | " << p->spec().doc << " |\n";
      for (const auto& p : d.outputs())
        os << "| `" << p->name() << "` | out | " << p->spec().rate << " | " << channels_text(p->spec().channels) << " | " << p->spec().doc << " |\n";
      os << "\n";
    }
    if (!d.publishers().empty() || !d.subscriptions().empty()) {
      os << "| topic | direction | type | what |\n|---|---|---|---|\n";
      for (const auto& p : d.publishers()) os << "| `" << p->topic() << "` | publishes | `" << p->ros_type() << "` | " << p->doc() << " |\n";
      for (const auto& s : d.subscriptions()) os << "| `" << s->topic() << "` | subscribes | `" << s->ros_type() << "` | " << s->doc() << " |\n";
      os << "\n";
    }
    if (!d.params().empty()) {
      os << "| parameter | type | default | unit | range | what |\n|---|---|---|---|---|---|\n";
      for (const auto& p : d.params()) {
        os << "| `" << p.name() << "` | " << to_string(p.type()) << " | " << (p.default_text().empty() ? "\"\"" : p.default_text())
           << " | " << p.unit() << " | " << range_text(p) << " | " << p.doc() << " |\n";
      }
      os << "\n";
    }
    for (const auto& t : d.timers()) os << "- timer `" << t.name() << "`, every " << t.period_seconds() << " s by default: " << t.doc() << "\n";
    for (const auto& c : d.counters()) os << "- counter `" << c.name() << "`: " << c.doc() << "\n";
    for (const auto& w : d.warnings()) os << "- warning `" << w.name() << "`: " << w.text() << "\n";
    if (!d.latency_doc().empty()) os << "- latency: " << d.latency_doc() << "\n";
    os << "\n";
  }
  return os.str();
}

}  // namespace masa::rt
