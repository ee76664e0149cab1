#pragma once
// /masa/stats: a live process's statistics (LiveExecutor::statistics()) as a
// masa_msgs/ProcessStats message on DDS, for `masa dashboard` and ROS 2 tools.
#include <functional>

#include <nlohmann/json.hpp>

#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"

namespace masa::cli {

inline constexpr const char* kStatsTopic = "/masa/stats";

// Names longer than 32 characters are cut; agents past the 16th are left out.
msg::ProcessStats process_stats_message(const nlohmann::json& statistics);

// Adds a /masa/stats writer to `dds` and returns the function that publishes one message.
std::function<void(const nlohmann::json&)> stats_publisher(dds::DdsTransport& dds);

}  // namespace masa::cli
