#pragma once
// Generic JSON for every message type, written against visit_fields() (messages.hpp).
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "masa/messages/messages.hpp"

namespace masa::rt {

template <class T>
concept HasFields = requires(T& m) { visit_fields(m, [](const char*, auto&) {}); };

template <class T>
nlohmann::json field_to_json(const T& v);

template <class T, size_t N>
nlohmann::json field_to_json(const msg::FixedVector<T, N>& v) {
  if constexpr (std::is_same_v<T, char>) {
    return std::string(v.begin(), v.end());
  } else {
    nlohmann::json a = nlohmann::json::array();
    for (const T& x : v) a.push_back(field_to_json(x));
    return a;
  }
}

inline nlohmann::json field_to_json(const msg::Time& t) { return {{"sec", t.sec}, {"nanosec", t.nanosec}}; }

template <class T>
nlohmann::json field_to_json(const T& v) {
  if constexpr (std::is_arithmetic_v<T>) {
    return v;
  } else {
    static_assert(HasFields<T>, "message field type without visit_fields");
    nlohmann::json o = nlohmann::json::object();
    visit_fields(const_cast<T&>(v), [&](const char* name, auto& f) { o[name] = field_to_json(f); });
    return o;
  }
}

template <class T>
void field_from_json(const nlohmann::json& j, T& v, const std::string& path);

template <class T, size_t N>
void field_from_json(const nlohmann::json& j, msg::FixedVector<T, N>& v, const std::string& path) {
  if constexpr (std::is_same_v<T, char>) {
    if (!j.is_string()) throw std::runtime_error(path + ": expected a string");
    const std::string s = j.get<std::string>();
    if (s.size() > N) throw std::runtime_error(path + ": longer than " + std::to_string(N) + " characters");
    v.assign({s.data(), s.size()});
  } else {
    if (!j.is_array()) throw std::runtime_error(path + ": expected an array");
    if (j.size() > N) throw std::runtime_error(path + ": more than " + std::to_string(N) + " elements");
    v.resize(j.size());
    for (size_t i = 0; i < j.size(); ++i) field_from_json(j[i], v[i], path + "[" + std::to_string(i) + "]");
  }
}

inline void field_from_json(const nlohmann::json& j, msg::Time& t, const std::string& path) {
  if (!j.is_object() || !j.contains("sec") || !j.contains("nanosec")) {
    throw std::runtime_error(path + ": expected {sec, nanosec}");
  }
  t.sec = j["sec"].get<int32_t>();
  t.nanosec = j["nanosec"].get<uint32_t>();
}

template <class T>
void field_from_json(const nlohmann::json& j, T& v, const std::string& path) {
  if constexpr (std::is_arithmetic_v<T>) {
    if (!j.is_number()) throw std::runtime_error(path + ": expected a number");
    v = j.get<T>();
  } else {
    if (!j.is_object()) throw std::runtime_error(path + ": expected an object");
    visit_fields(v, [&](const char* name, auto& f) {
      if (!j.contains(name)) throw std::runtime_error(path + "." + name + ": missing");
      field_from_json(j[name], f, path + "." + name);
    });
  }
}

}  // namespace masa::rt
