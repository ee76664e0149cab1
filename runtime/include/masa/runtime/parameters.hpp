#pragma once
// Parameters are declared once by the agent, bound to a member of its plain parameter struct.
// The declaration (type, unit, range, default, doc) drives `masa agents`, docs/agents.md, set
// files and `--set` overrides; values are validated before configure() sees them.
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace masa::rt {

enum class ParamType { Bool, Int, Double, String };
const char* to_string(ParamType t);

class ParamDecl {
 public:
  ParamDecl(std::string name, bool* target, std::string doc);
  ParamDecl(std::string name, int* target, std::string doc);
  ParamDecl(std::string name, double* target, std::string doc);
  ParamDecl(std::string name, std::string* target, std::string doc);

  // Builder calls used in Agent::declare().
  ParamDecl& unit(std::string u);
  ParamDecl& range(double min, double max);  // inclusive
  ParamDecl& min(double min);
  ParamDecl& choices(std::vector<std::string> allowed);

  const std::string& name() const { return name_; }
  ParamType type() const { return type_; }
  const std::string& unit() const { return unit_; }
  const std::string& doc() const { return doc_; }
  const std::optional<double>& min_value() const { return min_; }
  const std::optional<double>& max_value() const { return max_; }
  const std::vector<std::string>& allowed() const { return choices_; }
  // The default (the bound member's value at declaration) and the current value, as text.
  const std::string& default_text() const { return default_text_; }
  std::string value_text() const;
  // One-line description of what is accepted, e.g. "a number in [0, 1] (s)".
  std::string expectation() const;

  // Parses and validates `text`; assigns only when valid. Returns an error text otherwise.
  std::optional<std::string> set_from_text(const std::string& text);

 private:
  std::string name_;
  ParamType type_;
  std::variant<bool*, int*, double*, std::string*> target_;
  std::string doc_;
  std::string unit_;
  std::optional<double> min_, max_;
  std::vector<std::string> choices_;
  std::string default_text_;
};

}  // namespace masa::rt
