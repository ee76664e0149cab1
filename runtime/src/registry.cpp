#include "masa/runtime/registry.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace masa::rt {

AgentRegistry& AgentRegistry::instance() {
  static AgentRegistry registry;
  return registry;
}

bool AgentRegistry::add(std::string name, Factory factory) {
  if (contains(name)) {
    // Two agents with one name is a build defect; stop before anything runs.
    std::fprintf(stderr, "masa: agent '%s' registered twice\n", name.c_str());
    std::abort();
  }
  entries_.emplace_back(std::move(name), std::move(factory));
  return true;
}

std::unique_ptr<Agent> AgentRegistry::create(const std::string& name) const {
  for (const auto& [n, f] : entries_)
    if (n == name) return f();
  return nullptr;
}

bool AgentRegistry::contains(const std::string& name) const {
  return std::any_of(entries_.begin(), entries_.end(), [&](const auto& e) { return e.first == name; });
}

std::vector<std::string> AgentRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e.first);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace masa::rt
