#include "masa/runtime/parameters.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace masa::rt {

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
  }
  return "?";
}

namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::optional<double> parse_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> parse_int(const std::string& s) {
  if (s.empty()) return std::nullopt;
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

ParamDecl::ParamDecl(std::string name, bool* target, std::string doc)
    : name_(std::move(name)), type_(ParamType::Bool), target_(target), doc_(std::move(doc)) {
  default_text_ = value_text();
}
ParamDecl::ParamDecl(std::string name, int* target, std::string doc)
    : name_(std::move(name)), type_(ParamType::Int), target_(target), doc_(std::move(doc)) {
  default_text_ = value_text();
}
ParamDecl::ParamDecl(std::string name, double* target, std::string doc)
    : name_(std::move(name)), type_(ParamType::Double), target_(target), doc_(std::move(doc)) {
  default_text_ = value_text();
}
ParamDecl::ParamDecl(std::string name, std::string* target, std::string doc)
    : name_(std::move(name)), type_(ParamType::String), target_(target), doc_(std::move(doc)) {
  default_text_ = value_text();
}

ParamDecl& ParamDecl::unit(std::string u) {
  unit_ = std::move(u);
  return *this;
}
ParamDecl& ParamDecl::range(double lo, double hi) {
  min_ = lo;
  max_ = hi;
  return *this;
}
ParamDecl& ParamDecl::min(double lo) {
  min_ = lo;
  return *this;
}
ParamDecl& ParamDecl::choices(std::vector<std::string> allowed) {
  choices_ = std::move(allowed);
  return *this;
}

std::string ParamDecl::value_text() const {
  switch (type_) {
    case ParamType::Bool: return *std::get<bool*>(target_) ? "true" : "false";
    case ParamType::Int: return std::to_string(*std::get<int*>(target_));
    case ParamType::Double: return format_number(*std::get<double*>(target_));
    case ParamType::String: return *std::get<std::string*>(target_);
  }
  return {};
}

std::string ParamDecl::expectation() const {
  std::string what;
  switch (type_) {
    case ParamType::Bool: what = "true or false"; break;
    case ParamType::Int: what = "an integer"; break;
    case ParamType::Double: what = "a number"; break;
    case ParamType::String:
      if (!choices_.empty()) {
        what = "one of";
        for (size_t i = 0; i < choices_.size(); ++i) what += (i ? ", " : " ") + choices_[i];
      } else {
        what = "a text";
      }
      break;
  }
  if (min_ && max_) {
    what += " in [" + format_number(*min_) + ", " + format_number(*max_) + "]";
  } else if (min_) {
    what += " ≥ " + format_number(*min_);
  }
  if (!unit_.empty()) what += " (" + unit_ + ")";
  return what;
}

std::optional<std::string> ParamDecl::set_from_text(const std::string& text) {
  auto bad = [&]() { return std::optional<std::string>("expected " + expectation() + ", got '" + text + "'"); };
  auto in_range = [&](double v) { return std::isfinite(v) && (!min_ || v >= *min_) && (!max_ || v <= *max_); };
  switch (type_) {
    case ParamType::Bool: {
      if (text == "true" || text == "True" || text == "1" || text == "yes") {
        *std::get<bool*>(target_) = true;
      } else if (text == "false" || text == "False" || text == "0" || text == "no") {
        *std::get<bool*>(target_) = false;
      } else {
        return bad();
      }
      return std::nullopt;
    }
    case ParamType::Int: {
      auto v = parse_int(text);
      if (!v || !in_range(static_cast<double>(*v)) || *v > INT32_MAX || *v < INT32_MIN) return bad();
      *std::get<int*>(target_) = static_cast<int>(*v);
      return std::nullopt;
    }
    case ParamType::Double: {
      auto v = parse_double(text);
      if (!v || !in_range(*v)) return bad();
      *std::get<double*>(target_) = *v;
      return std::nullopt;
    }
    case ParamType::String: {
      if (!choices_.empty() && std::find(choices_.begin(), choices_.end(), text) == choices_.end()) return bad();
      *std::get<std::string*>(target_) = text;
      return std::nullopt;
    }
  }
  return bad();
}

}  // namespace masa::rt
