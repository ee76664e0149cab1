#pragma once
// Shared by the YAML loaders: errors that name the file, the field and the line.
#include <string>

#include <yaml-cpp/yaml.h>

#include "masa/runtime/agent.hpp"

namespace masa::rt::yaml_detail {

[[noreturn]] inline void fail(const std::string& source, const std::string& field, const YAML::Node& node,
                              const std::string& what) {
  std::string where = source;
  if (node.IsDefined() && node.Mark().line >= 0) where += ":" + std::to_string(node.Mark().line + 1);
  throw ConfigError(where + ": " + field + ": " + what);
}

inline YAML::Node load_text(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg + ")");
  }
}

std::string read_text_file(const std::string& path, const std::string& what);

}  // namespace masa::rt::yaml_detail
