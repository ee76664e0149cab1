#pragma once
// How the bus stores, records and maps one message type. Messages are trivially copyable
// values (fixed-capacity arrays), so queues hold raw bytes and copying never allocates.
#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "masa/runtime/agent.hpp"

namespace masa::rt {

struct TopicType {
  const char* ros_type;  // "pkg/msg/T"
  size_t size;           // sizeof the C++ message
  nlohmann::json (*to_json)(const void* message);
  // Fills `message` from JSON; throws std::runtime_error naming the field on a mismatch.
  void (*from_json)(const nlohmann::json& j, void* message);
};

}  // namespace masa::rt
