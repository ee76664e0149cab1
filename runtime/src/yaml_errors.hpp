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

// A mapping key or a text field as text: a sequence or a mapping there is an error naming the
// line, not yaml-cpp's bare "bad conversion".
inline std::string scalar_text(const YAML::Node& node, const std::string& source, const std::string& field) {
  if (!node.IsScalar()) fail(source, field, node, "expected a plain value, not a list or a mapping");
  return node.Scalar();
}

// Runs a loader's body; a yaml-cpp error it lets through still names the file and the line.
template <class Body>
auto with_file_errors(const std::string& source, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

std::string read_text_file(const std::string& path, const std::string& what);

}  // namespace masa::rt::yaml_detail
