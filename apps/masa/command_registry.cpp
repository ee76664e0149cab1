#include "command_registry.hpp"

#include <algorithm>
#include <iostream>
#include <stdexcept>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "masa/audio_io/wav_file.hpp"
#include "masa/runtime/agent.hpp"

namespace masa::cli {

std::vector<CommandSpec>& commands() {
  static std::vector<CommandSpec> all;
  return all;
}

bool register_command(CommandSpec spec) {
  commands().push_back(std::move(spec));
  return true;
}

int run_cli(int argc, const char* const* argv) {
  CLI::App app{"masa — multi-agent auditory scene analysis (MASA in C++)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("masa ") + MASA_VERSION + " (" + MASA_GIT_HASH + ")");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "log debug messages");

  auto specs = commands();
  std::sort(specs.begin(), specs.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::vector<std::pair<CLI::App*, std::function<int()>>> handlers;
  for (auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.summary);
    handlers.emplace_back(sub, spec.add(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  // Diagnostics go to stderr so stdout stays clean for data (--json, --markdown).
  static const auto logger = [] {
    auto l = spdlog::stderr_color_mt("masa");
    spdlog::set_default_logger(l);
    return l;
  }();
  spdlog::set_pattern("%^%l%$: %v");
  spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  for (auto& [sub, run] : handlers) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const rt::ConfigError& e) {
      spdlog::error("{}", e.what());
      return kExitBadInput;
    } catch (const audio_io::AudioFileError& e) {
      spdlog::error("{}", e.what());
      return kExitBadInput;
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return kExitBadInput;
    }
  }
  return kExitUsage;
}

}  // namespace masa::cli
