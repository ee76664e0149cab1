#pragma once
// Every registered agent described from its own declaration: `masa agents` and docs/agents.md
// are both generated here, so they cannot drift from the code.
#include <string>

#include <nlohmann/json.hpp>

namespace masa::rt {

std::string agents_text();      // for the terminal
std::string agents_markdown();  // docs/agents.md
nlohmann::json agents_json();

}  // namespace masa::rt
