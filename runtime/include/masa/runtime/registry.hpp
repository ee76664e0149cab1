#pragma once
// One-line registration: MASA_REGISTER_AGENT(SoundLoc, "soundloc") in the agent's .cpp.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "masa/runtime/agent.hpp"

namespace masa::rt {

class AgentRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Agent>()>;
  static AgentRegistry& instance();
  bool add(std::string name, Factory factory);
  std::unique_ptr<Agent> create(const std::string& name) const;  // nullptr when unknown
  bool contains(const std::string& name) const;
  std::vector<std::string> names() const;  // sorted

 private:
  std::vector<std::pair<std::string, Factory>> entries_;
};

}  // namespace masa::rt

#define MASA_REGISTER_AGENT(Class, name) MASA_REGISTER_AGENT_N_(Class, name, __COUNTER__)
#define MASA_REGISTER_AGENT_N_(Class, name, n) MASA_REGISTER_AGENT_NN_(Class, name, n)
#define MASA_REGISTER_AGENT_NN_(Class, name, n)                                                  \
  namespace {                                                                                    \
  [[maybe_unused]] const bool masa_registered_agent_##n =                                        \
      ::masa::rt::AgentRegistry::instance().add(name, [] { return std::make_unique<Class>(); }); \
  }
