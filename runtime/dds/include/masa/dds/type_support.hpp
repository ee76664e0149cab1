#pragma once
// The DDS mapping of every message type, keyed by ROS type name (docs/design.md §4.1). Each entry knows
// the idlc topic descriptor and how to turn a C++ message into the C sample that Cyclone
// serializes (plain CDR, XCDR1, field order of the .msg files) and back, with the checks that
// drop malformed samples.
#include <cstddef>
#include <string>
#include <vector>

#include <dds/dds.h>

namespace masa::dds {

struct TypeSupport {
  const char* ros_type;                       // "soundloc/msg/DOA"
  const dds_topic_descriptor_t* descriptor;   // idlc output, with XTypes type information
  size_t message_size;                        // sizeof the C++ message
  size_t wire_size;                           // bytes of scratch that to_c fills (C sample first)
  int depth;                                  // keep-last depth: 10, audio 100
  // Fills `wire` (wire_size bytes) from the C++ message. The C sample at the start of `wire`
  // points into the message and into `wire`: valid while both live. No allocation.
  void (*to_c)(const void* message, void* wire);
  // Fills the C++ message from a sample Cyclone deserialized. Returns nullptr when it is well
  // formed, else why it is not (a static string): a sequence longer than the message holds, a
  // `size` field that disagrees with the sequences, a NaN/Inf, a frame_id too long.
  const char* (*from_c)(const void* sample, void* message);
};

// nullptr when the type has no DDS mapping.
const TypeSupport* find_type_support(const std::string& ros_type);
const std::vector<const TypeSupport*>& all_type_supports();

// A copy of `d` without XTypes type information: what a ROS 2 middleware registers
// (docs/design.md §4.2 fact 2). Peers then match on the type name alone.
dds_topic_descriptor_t without_type_information(const dds_topic_descriptor_t& d);

}  // namespace masa::dds
