#pragma once
// ROS 2's mapping onto DDS names (docs/design.md §4.1): ROS topic /x is DDS topic rt/x; type pkg/msg/T
// is DDS type pkg::msg::dds_::T_; ROS_DOMAIN_ID picks the domain.
#include <string>

namespace masa::dds {

// "/theta" → "rt/theta"; "theta" → "rt/theta". Throws std::invalid_argument on an empty name.
std::string dds_topic_name(const std::string& ros_topic);
// "std_msgs/msg/Float32" → "std_msgs::msg::dds_::Float32_". Throws std::invalid_argument unless
// the name has the form pkg/msg/T.
std::string dds_type_name(const std::string& ros_type);
// ROS_DOMAIN_ID from the environment (unset or empty = 0). Throws std::invalid_argument naming
// the variable when it is not an integer in [0, 232].
int ros_domain_id();
int parse_domain_id(const char* text);

}  // namespace masa::dds
