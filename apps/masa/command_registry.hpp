#pragma once
// Subcommands register themselves: MASA_REGISTER_COMMAND("run", "…", add_run) in cmd_run.cpp.
// `add` declares the options on the subcommand and returns the function that runs it.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace masa::cli {

// Exit codes of docs/design.md §7.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitUsage = 2;

struct CommandSpec {
  std::string name;
  std::string summary;
  std::function<std::function<int()>(CLI::App&)> add;
};

std::vector<CommandSpec>& commands();
bool register_command(CommandSpec spec);

// Runs the masa command line; used by main() and by tests.
int run_cli(int argc, const char* const* argv);

}  // namespace masa::cli

#define MASA_REGISTER_COMMAND(name, summary, fn) \
  namespace {                                    \
  [[maybe_unused]] const bool masa_command_registered = ::masa::cli::register_command({name, summary, fn}); \
  }
