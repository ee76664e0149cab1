// masa agents: every registered agent with its ports, topics and parameters.
#include <iostream>

#include "command_registry.hpp"
#include "masa/runtime/agent_catalog.hpp"

namespace {

std::function<int()> add_agents(CLI::App& app) {
  auto json = std::make_shared<bool>(false);
  auto markdown = std::make_shared<bool>(false);
  app.add_flag("--json", *json, "print as JSON");
  app.add_flag("--markdown", *markdown, "print docs/agents.md");
  return [=] {
    if (*json) {
      std::cout << masa::rt::agents_json().dump(2) << "\n";
    } else if (*markdown) {
      std::cout << masa::rt::agents_markdown();
    } else {
      std::cout << masa::rt::agents_text();
    }
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("agents", "list every agent with its ports, topics and parameters", add_agents)
