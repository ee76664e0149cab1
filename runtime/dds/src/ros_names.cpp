#include "masa/dds/ros_names.hpp"

#include <charconv>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace masa::dds {

std::string dds_topic_name(const std::string& ros_topic) {
  if (ros_topic.empty() || ros_topic == "/") throw std::invalid_argument("empty ROS topic name");
  return "rt/" + (ros_topic.front() == '/' ? ros_topic.substr(1) : ros_topic);
}

std::string dds_type_name(const std::string& ros_type) {
  const auto a = ros_type.find('/');
  const auto b = a == std::string::npos ? a : ros_type.find('/', a + 1);
  if (a == std::string::npos || b == std::string::npos || ros_type.substr(a + 1, b - a - 1) != "msg" || a == 0 ||
      b + 1 >= ros_type.size() || ros_type.find('/', b + 1) != std::string::npos) {
    throw std::invalid_argument("ROS type '" + ros_type + "': expected pkg/msg/Type");
  }
  return ros_type.substr(0, a) + "::msg::dds_::" + ros_type.substr(b + 1) + "_";
}

int parse_domain_id(const char* text) {
  if (text == nullptr || *text == '\0') return 0;
  int v = -1;
  const char* end = text + std::strlen(text);
  auto [p, ec] = std::from_chars(text, end, v);
  // ROS 2 accepts 0..232 (the RTPS port formula overflows above that).
  if (ec != std::errc() || p != end || v < 0 || v > 232) {
    throw std::invalid_argument(std::string("ROS_DOMAIN_ID='") + text + "': expected an integer from 0 to 232");
  }
  return v;
}

int ros_domain_id() { return parse_domain_id(std::getenv("ROS_DOMAIN_ID")); }

}  // namespace masa::dds
