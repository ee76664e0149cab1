// The one place every message type is registered with the bus: adding a type to messages.hpp
// means adding one line here.
#include "masa/runtime/topic_type.hpp"

#include <type_traits>

#include "masa/runtime/message_json.hpp"

namespace masa::rt {

template <class T>
const TopicType& topic_type_of() {
  static_assert(std::is_trivially_copyable_v<T>, "messages must be plain values");
  static const TopicType type{
      T::kRosType, sizeof(T), [](const void* m) { return field_to_json(*static_cast<const T*>(m)); },
      [](const nlohmann::json& j, void* m) { field_from_json(j, *static_cast<T*>(m), T::kRosType); }};
  return type;
}

template const TopicType& topic_type_of<msg::Float32>();
template const TopicType& topic_type_of<msg::DOA>();
template const TopicType& topic_type_of<msg::Frequencies>();
template const TopicType& topic_type_of<msg::JackAudio>();
template const TopicType& topic_type_of<msg::Tracks>();
template const TopicType& topic_type_of<msg::Levels>();
template const TopicType& topic_type_of<msg::SoundClass>();
template const TopicType& topic_type_of<msg::Quality>();
template const TopicType& topic_type_of<msg::ProcessStats>();
template const TopicType& topic_type_of<msg::BruteRequest>();
template const TopicType& topic_type_of<msg::BruteQualities>();

}  // namespace masa::rt
