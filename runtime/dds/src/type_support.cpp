#include "masa/dds/type_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "BruteQualities.h"
#include "BruteRequest.h"
#include "DOA.h"
#include "Float32.h"
#include "Frequencies.h"
#include "JackAudio.h"
#include "Levels.h"
#include "ProcessStats.h"
#include "Quality.h"
#include "SoundClass.h"
#include "Tracks.h"
#include "masa/messages/messages.hpp"

namespace masa::dds {
namespace {

using msg::FixedVector;

// Room for frame_id plus its terminating NUL: the C sample needs a C string.
struct FrameScratch {
  char text[msg::Header{}.frame_id.capacity() + 1];
};

template <size_t N>
char* text_to_c(const FixedVector<char, N>& v, FrameScratch& s) {
  static_assert(N < sizeof s.text);
  std::copy_n(v.data(), v.size(), s.text);
  s.text[v.size()] = '\0';
  return s.text;
}
template <size_t N>
const char* text_from_c(const char* c, FixedVector<char, N>& v, const char* too_long) {
  const char* t = c ? c : "";
  const size_t n = std::strlen(t);
  if (n > N) return too_long;
  v.assign({t, n});
  return nullptr;
}

void header_to_c(const msg::Header& h, std_msgs_msg_dds__Header_& c, FrameScratch& s) {
  c.stamp.sec = h.stamp.sec;
  c.stamp.nanosec = h.stamp.nanosec;
  c.frame_id = text_to_c(h.frame_id, s);
}

const char* header_from_c(const std_msgs_msg_dds__Header_& c, msg::Header& h) {
  h.stamp.sec = c.stamp.sec;
  h.stamp.nanosec = c.stamp.nanosec;
  // ROS allows nanosec up to 999999999 only.
  if (c.stamp.nanosec >= 1000000000u) return "header.stamp.nanosec is 1e9 or more";
  return text_from_c(c.frame_id, h.frame_id, "header.frame_id is longer than 32 characters");
}

template <size_t N>
void seq_to_c(const FixedVector<float, N>& v, dds_sequence_float& s) {
  s._maximum = s._length = static_cast<uint32_t>(v.size());
  s._buffer = const_cast<float*>(v.data());  // read only by dds_write
  s._release = false;
}

template <size_t N>
const char* seq_from_c(const dds_sequence_float& s, FixedVector<float, N>& v, const char* too_long) {
  if (s._length > N) return too_long;
  for (uint32_t i = 0; i < s._length; ++i)
    if (!std::isfinite(s._buffer[i])) return "a float is NaN or infinite";
  v.assign({s._buffer, s._length});
  return nullptr;
}

// ---- std_msgs/Float32
void float32_to_c(const void* m, void* w) {
  static_cast<std_msgs_msg_dds__Float32_*>(w)->data = static_cast<const msg::Float32*>(m)->data;
}
const char* float32_from_c(const void* s, void* m) {
  const float v = static_cast<const std_msgs_msg_dds__Float32_*>(s)->data;
  if (!std::isfinite(v)) return "data is NaN or infinite";
  static_cast<msg::Float32*>(m)->data = v;
  return nullptr;
}

// ---- soundloc/DOA
struct DoaWire {
  soundloc_msg_dds__DOA_ c;
  FrameScratch frame;
};
void doa_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::DOA*>(mp);
  auto& x = *static_cast<DoaWire*>(w);
  seq_to_c(m.doas, x.c.doas);
  seq_to_c(m.confs, x.c.confs);
  x.c.size = m.size;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* doa_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const soundloc_msg_dds__DOA_*>(sp);
  auto& m = *static_cast<msg::DOA*>(mp);
  if (s.doas._length != s.confs._length) return "doas and confs differ in length";
  if (s.size != s.doas._length) return "size disagrees with the length of doas";
  if (auto e = seq_from_c(s.doas, m.doas, "more doas than the message holds (32)")) return e;
  if (auto e = seq_from_c(s.confs, m.confs, "more confs than the message holds (32)")) return e;
  m.size = s.size;
  return header_from_c(s.header, m.header);
}

// ---- soundloc/Frequencies
struct FrequenciesWire {
  soundloc_msg_dds__Frequencies_ c;
  FrameScratch frame;
};
void frequencies_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::Frequencies*>(mp);
  auto& x = *static_cast<FrequenciesWire*>(w);
  seq_to_c(m.w, x.c.w);
  x.c.size = m.size;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* frequencies_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const soundloc_msg_dds__Frequencies_*>(sp);
  auto& m = *static_cast<msg::Frequencies*>(mp);
  if (s.size != s.w._length) return "size disagrees with the length of w";
  if (auto e = seq_from_c(s.w, m.w, "more frequencies than the message holds (128)")) return e;
  m.size = s.size;
  return header_from_c(s.header, m.header);
}

// ---- jack_msgs/JackAudio
struct JackAudioWire {
  jack_msgs_msg_dds__JackAudio_ c;
  FrameScratch frame;
};
void jackaudio_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::JackAudio*>(mp);
  auto& x = *static_cast<JackAudioWire*>(w);
  seq_to_c(m.data, x.c.data);
  x.c.size = m.size;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* jackaudio_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const jack_msgs_msg_dds__JackAudio_*>(sp);
  auto& m = *static_cast<msg::JackAudio*>(mp);
  if (s.size != s.data._length) return "size disagrees with the length of data";
  if (auto e = seq_from_c(s.data, m.data, "more samples than the message holds (4096)")) return e;
  m.size = s.size;
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/Tracks
struct TracksWire {
  masa_msgs_msg_dds__Tracks_ c;
  masa_msgs_msg_dds__Track_ items[msg::kMaxDoas];
  FrameScratch frame;
};
void tracks_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::Tracks*>(mp);
  auto& x = *static_cast<TracksWire*>(w);
  for (size_t i = 0; i < m.tracks.size(); ++i) {
    x.items[i] = {m.tracks[i].id, m.tracks[i].azimuth, m.tracks[i].confidence, m.tracks[i].age};
  }
  x.c.tracks._maximum = x.c.tracks._length = static_cast<uint32_t>(m.tracks.size());
  x.c.tracks._buffer = x.items;
  x.c.tracks._release = false;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* tracks_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__Tracks_*>(sp);
  auto& m = *static_cast<msg::Tracks*>(mp);
  if (s.tracks._length > msg::kMaxDoas) return "more tracks than the message holds (32)";
  m.tracks.clear();
  for (uint32_t i = 0; i < s.tracks._length; ++i) {
    const auto& t = s.tracks._buffer[i];
    if (!std::isfinite(t.azimuth) || !std::isfinite(t.confidence) || !std::isfinite(t.age)) return "a float is NaN or infinite";
    m.tracks.push_back({t.id, t.azimuth, t.confidence, t.age});
  }
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/Levels
struct LevelsWire {
  masa_msgs_msg_dds__Levels_ c;
  FrameScratch frame;
};
void levels_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::Levels*>(mp);
  auto& x = *static_cast<LevelsWire*>(w);
  seq_to_c(m.rms_db, x.c.rms_db);
  seq_to_c(m.peak_db, x.c.peak_db);
  header_to_c(m.header, x.c.header, x.frame);
}
const char* levels_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__Levels_*>(sp);
  auto& m = *static_cast<msg::Levels*>(mp);
  if (s.rms_db._length != s.peak_db._length) return "rms_db and peak_db differ in length";
  if (auto e = seq_from_c(s.rms_db, m.rms_db, "more channels than the message holds (16)")) return e;
  if (auto e = seq_from_c(s.peak_db, m.peak_db, "more channels than the message holds (16)")) return e;
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/SoundClass
struct SoundClassWire {
  masa_msgs_msg_dds__SoundClass_ c;
  FrameScratch name;
  FrameScratch frame;
};
void soundclass_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::SoundClass*>(mp);
  auto& x = *static_cast<SoundClassWire*>(w);
  x.c.class_name = text_to_c(m.class_name, x.name);
  seq_to_c(m.decision_values, x.c.decision_values);
  header_to_c(m.header, x.c.header, x.frame);
}
const char* soundclass_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__SoundClass_*>(sp);
  auto& m = *static_cast<msg::SoundClass*>(mp);
  if (auto e = text_from_c(s.class_name, m.class_name, "class_name is longer than 32 characters")) return e;
  if (auto e = seq_from_c(s.decision_values, m.decision_values, "more decision values than the message holds (16)")) return e;
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/Quality
struct QualityWire {
  masa_msgs_msg_dds__Quality_ c;
  FrameScratch frame;
};
void quality_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::Quality*>(mp);
  auto& x = *static_cast<QualityWire*>(w);
  x.c.stoi = m.stoi;
  x.c.stoi_smoothed = m.stoi_smoothed;
  x.c.si_sdr = m.si_sdr;
  x.c.si_sdr_smoothed = m.si_sdr_smoothed;
  x.c.speech_share = m.speech_share;
  x.c.window_seconds = m.window_seconds;
  x.c.response_time = m.response_time;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* quality_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__Quality_*>(sp);
  auto& m = *static_cast<msg::Quality*>(mp);
  for (float v : {s.stoi, s.stoi_smoothed, s.si_sdr, s.si_sdr_smoothed, s.speech_share, s.window_seconds, s.response_time})
    if (!std::isfinite(v)) return "a float is NaN or infinite";
  m.stoi = s.stoi;
  m.stoi_smoothed = s.stoi_smoothed;
  m.si_sdr = s.si_sdr;
  m.si_sdr_smoothed = s.si_sdr_smoothed;
  m.speech_share = s.speech_share;
  m.window_seconds = s.window_seconds;
  m.response_time = s.response_time;
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/ProcessStats
struct ProcessStatsWire {
  masa_msgs_msg_dds__ProcessStats_ c;
  masa_msgs_msg_dds__AgentTiming_ items[msg::kMaxStatsAgents];
  FrameScratch names[msg::kMaxStatsAgents];
  FrameScratch process;
  FrameScratch frame;
};
void processstats_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::ProcessStats*>(mp);
  auto& x = *static_cast<ProcessStatsWire*>(w);
  x.c.process = text_to_c(m.process, x.process);
  x.c.periods = m.periods;
  x.c.xruns = m.xruns;
  for (size_t i = 0; i < m.agents.size(); ++i) {
    const auto& a = m.agents[i];
    x.items[i] = {text_to_c(a.name, x.names[i]), a.process_calls,    a.process_ms_mean, a.process_ms_max,
                  a.dropped_periods,             a.messages_dropped, a.output_underruns};
  }
  x.c.agents._maximum = x.c.agents._length = static_cast<uint32_t>(m.agents.size());
  x.c.agents._buffer = x.items;
  x.c.agents._release = false;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* processstats_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__ProcessStats_*>(sp);
  auto& m = *static_cast<msg::ProcessStats*>(mp);
  if (auto e = text_from_c(s.process, m.process, "process is longer than 32 characters")) return e;
  m.periods = s.periods;
  m.xruns = s.xruns;
  if (s.agents._length > msg::kMaxStatsAgents) return "more agents than the message holds (16)";
  m.agents.clear();
  for (uint32_t i = 0; i < s.agents._length; ++i) {
    const auto& a = s.agents._buffer[i];
    if (!std::isfinite(a.process_ms_mean) || !std::isfinite(a.process_ms_max)) return "a float is NaN or infinite";
    msg::AgentTiming t;
    if (auto e = text_from_c(a.name, t.name, "an agent name is longer than 32 characters")) return e;
    t.process_calls = a.process_calls;
    t.process_ms_mean = a.process_ms_mean;
    t.process_ms_max = a.process_ms_max;
    t.dropped_periods = a.dropped_periods;
    t.messages_dropped = a.messages_dropped;
    t.output_underruns = a.output_underruns;
    m.agents.push_back(t);
  }
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/BruteRequest
struct BruteRequestWire {
  masa_msgs_msg_dds__BruteRequest_ c;
  FrameScratch frame;
};
void brute_request_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::BruteRequest*>(mp);
  auto& x = *static_cast<BruteRequestWire*>(w);
  x.c.theta = m.theta;
  x.c.range = m.range;
  x.c.steps = m.steps;
  x.c.id = m.id;
  header_to_c(m.header, x.c.header, x.frame);
}
const char* brute_request_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__BruteRequest_*>(sp);
  auto& m = *static_cast<msg::BruteRequest*>(mp);
  if (!std::isfinite(s.theta) || !std::isfinite(s.range)) return "a float is NaN or infinite";
  m.theta = s.theta;
  m.range = s.range;
  m.steps = s.steps;
  m.id = s.id;
  return header_from_c(s.header, m.header);
}

// ---- masa_msgs/BruteQualities
struct BruteQualitiesWire {
  masa_msgs_msg_dds__BruteQualities_ c;
  FrameScratch frame;
};
void brute_qualities_to_c(const void* mp, void* w) {
  const auto& m = *static_cast<const msg::BruteQualities*>(mp);
  auto& x = *static_cast<BruteQualitiesWire*>(w);
  x.c.id = m.id;
  seq_to_c(m.thetas, x.c.thetas);
  seq_to_c(m.stoi, x.c.stoi);
  seq_to_c(m.si_sdr, x.c.si_sdr);
  header_to_c(m.header, x.c.header, x.frame);
}
const char* brute_qualities_from_c(const void* sp, void* mp) {
  const auto& s = *static_cast<const masa_msgs_msg_dds__BruteQualities_*>(sp);
  auto& m = *static_cast<msg::BruteQualities*>(mp);
  if (s.thetas._length != s.stoi._length || s.thetas._length != s.si_sdr._length) return "thetas, stoi and si_sdr differ in length";
  m.id = s.id;
  if (auto e = seq_from_c(s.thetas, m.thetas, "more thetas than the message holds (32)")) return e;
  if (auto e = seq_from_c(s.stoi, m.stoi, "more stoi than the message holds (32)")) return e;
  if (auto e = seq_from_c(s.si_sdr, m.si_sdr, "more si_sdr than the message holds (32)")) return e;
  return header_from_c(s.header, m.header);
}

// The C sample must sit at the start of its wire struct: the transport hands `wire` to dds_write.
static_assert(offsetof(DoaWire, c) == 0 && offsetof(JackAudioWire, c) == 0 && offsetof(TracksWire, c) == 0 &&
              offsetof(QualityWire, c) == 0 && offsetof(ProcessStatsWire, c) == 0 && offsetof(BruteRequestWire, c) == 0 &&
              offsetof(BruteQualitiesWire, c) == 0);

constexpr int kDepth = 10;       // ROS 2 default
constexpr int kAudioDepth = 100; // docs/design.md §4.1: audio keeps more

const TypeSupport kTypes[] = {
    {msg::Float32::kRosType, &std_msgs_msg_dds__Float32__desc, sizeof(msg::Float32), sizeof(std_msgs_msg_dds__Float32_), kDepth,
     float32_to_c, float32_from_c},
    {msg::DOA::kRosType, &soundloc_msg_dds__DOA__desc, sizeof(msg::DOA), sizeof(DoaWire), kDepth, doa_to_c, doa_from_c},
    {msg::Frequencies::kRosType, &soundloc_msg_dds__Frequencies__desc, sizeof(msg::Frequencies), sizeof(FrequenciesWire), kDepth,
     frequencies_to_c, frequencies_from_c},
    {msg::JackAudio::kRosType, &jack_msgs_msg_dds__JackAudio__desc, sizeof(msg::JackAudio), sizeof(JackAudioWire), kAudioDepth,
     jackaudio_to_c, jackaudio_from_c},
    {msg::Tracks::kRosType, &masa_msgs_msg_dds__Tracks__desc, sizeof(msg::Tracks), sizeof(TracksWire), kDepth, tracks_to_c,
     tracks_from_c},
    {msg::Levels::kRosType, &masa_msgs_msg_dds__Levels__desc, sizeof(msg::Levels), sizeof(LevelsWire), kDepth, levels_to_c,
     levels_from_c},
    {msg::SoundClass::kRosType, &masa_msgs_msg_dds__SoundClass__desc, sizeof(msg::SoundClass), sizeof(SoundClassWire), kDepth,
     soundclass_to_c, soundclass_from_c},
    {msg::Quality::kRosType, &masa_msgs_msg_dds__Quality__desc, sizeof(msg::Quality), sizeof(QualityWire), kDepth, quality_to_c,
     quality_from_c},
    {msg::ProcessStats::kRosType, &masa_msgs_msg_dds__ProcessStats__desc, sizeof(msg::ProcessStats), sizeof(ProcessStatsWire),
     kDepth, processstats_to_c, processstats_from_c},
    {msg::BruteRequest::kRosType, &masa_msgs_msg_dds__BruteRequest__desc, sizeof(msg::BruteRequest), sizeof(BruteRequestWire), kDepth,
     brute_request_to_c, brute_request_from_c},
    {msg::BruteQualities::kRosType, &masa_msgs_msg_dds__BruteQualities__desc, sizeof(msg::BruteQualities),
     sizeof(BruteQualitiesWire), kDepth, brute_qualities_to_c, brute_qualities_from_c},
};

}  // namespace

const std::vector<const TypeSupport*>& all_type_supports() {
  static const std::vector<const TypeSupport*> all = [] {
    std::vector<const TypeSupport*> v;
    for (const auto& t : kTypes) v.push_back(&t);
    return v;
  }();
  return all;
}

const TypeSupport* find_type_support(const std::string& ros_type) {
  for (const auto& t : kTypes)
    if (ros_type == t.ros_type) return &t;
  return nullptr;
}

dds_topic_descriptor_t without_type_information(const dds_topic_descriptor_t& d) {
  return dds_topic_descriptor_t{d.m_size,   d.m_align, d.m_flagset & ~static_cast<uint32_t>(DDS_TOPIC_XTYPES_METADATA),
                                d.m_nkeys,  d.m_typename, d.m_keys, d.m_nops, d.m_ops, d.m_meta, {nullptr, 0}, {nullptr, 0},
                                d.restrict_data_representation};
}

}  // namespace masa::dds
