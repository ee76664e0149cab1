#pragma once
// Every message type of docs/design.md §4.3, defined once. Field order and names follow the ROS 2 .msg
// files (interfaces/); the DDS transport maps them from here. Arrays have a fixed capacity so
// that a message is a plain value: publishing copies it and never allocates.
//
// visit_fields(msg, visitor) lists the fields in .msg order: visitor(name, field&). The JSON
// recorder and the DDS mapping are written against it, not against each type.
#include <cstdint>

#include "masa/messages/fixed_vector.hpp"

namespace masa::msg {

inline constexpr int kSampleClockRate = 48000;  // the sample clock counts input samples at 48 kHz

// builtin_interfaces/Time
struct Time {
  int32_t sec = 0;
  uint32_t nanosec = 0;
  friend bool operator==(const Time&, const Time&) = default;
};

// The sample clock as a ROS time: sample n is n/48000 s. Exact both ways (one sample is
// 20833.3 ns, far above the rounding).
Time sample_clock_to_time(int64_t sample);
int64_t time_to_sample_clock(const Time& t);

// std_msgs/Header: stamp = the input sample clock (docs/design.md §2.5, docs/decisions.md D6).
struct Header {
  Time stamp;
  FixedVector<char, 32> frame_id;
  friend bool operator==(const Header&, const Header&) = default;
};
template <class V> void visit_fields(Header& m, V&& v) {
  v("stamp", m.stamp);
  v("frame_id", m.frame_id);
}

// std_msgs/Float32 (θ_corr on /theta; quality on /STOI, /SDR).
struct Float32 {
  static constexpr const char* kRosType = "std_msgs/msg/Float32";
  float data = 0.0f;
  friend bool operator==(const Float32&, const Float32&) = default;
};
template <class V> void visit_fields(Float32& m, V&& v) { v("data", m.data); }

inline constexpr size_t kMaxDoas = 32;

// soundloc/DOA: directions (degrees) and confidences of the current sources.
struct DOA {
  static constexpr const char* kRosType = "soundloc/msg/DOA";
  FixedVector<float, kMaxDoas> doas;
  FixedVector<float, kMaxDoas> confs;
  uint16_t size = 0;
  Header header;
  friend bool operator==(const DOA&, const DOA&) = default;
};
template <class V> void visit_fields(DOA& m, V&& v) {
  v("doas", m.doas);
  v("confs", m.confs);
  v("size", m.size);
  v("header", m.header);
}

inline constexpr size_t kMaxFrequencies = 128;

// soundloc/Frequencies: frequencies (Hz) soundloc must ignore.
struct Frequencies {
  static constexpr const char* kRosType = "soundloc/msg/Frequencies";
  FixedVector<float, kMaxFrequencies> w;
  uint16_t size = 0;
  Header header;
  friend bool operator==(const Frequencies&, const Frequencies&) = default;
};
template <class V> void visit_fields(Frequencies& m, V&& v) {
  v("w", m.w);
  v("size", m.size);
  v("header", m.header);
}

inline constexpr size_t kMaxAudioSamples = 4096;  // 1024 stereo frames with room to spare

// jack_msgs/JackAudio: 16 kHz audio, mono or interleaved [target, interference].
struct JackAudio {
  static constexpr const char* kRosType = "jack_msgs/msg/JackAudio";
  FixedVector<float, kMaxAudioSamples> data;
  uint16_t size = 0;
  Header header;
  friend bool operator==(const JackAudio&, const JackAudio&) = default;
};
template <class V> void visit_fields(JackAudio& m, V&& v) {
  v("data", m.data);
  v("size", m.size);
  v("header", m.header);
}

// masa_msgs/Track and masa_msgs/Tracks (/masa/tracks): soundloc's tracks with persistent ids.
struct Track {
  uint32_t id = 0;
  float azimuth = 0.0f;     // degrees
  float confidence = 0.0f;  // cluster size
  float age = 0.0f;         // seconds since the track was born
  friend bool operator==(const Track&, const Track&) = default;
};
template <class V> void visit_fields(Track& m, V&& v) {
  v("id", m.id);
  v("azimuth", m.azimuth);
  v("confidence", m.confidence);
  v("age", m.age);
}

struct Tracks {
  static constexpr const char* kRosType = "masa_msgs/msg/Tracks";
  FixedVector<Track, kMaxDoas> tracks;
  Header header;
  friend bool operator==(const Tracks&, const Tracks&) = default;
};
template <class V> void visit_fields(Tracks& m, V&& v) {
  v("tracks", m.tracks);
  v("header", m.header);
}

inline constexpr size_t kMaxLevelChannels = 16;

// masa_msgs/Levels (/masa/levels): RMS and peak per channel over the last interval, dBFS.
struct Levels {
  static constexpr const char* kRosType = "masa_msgs/msg/Levels";
  FixedVector<float, kMaxLevelChannels> rms_db;
  FixedVector<float, kMaxLevelChannels> peak_db;
  Header header;
  friend bool operator==(const Levels&, const Levels&) = default;
};
template <class V> void visit_fields(Levels& m, V&& v) {
  v("rms_db", m.rms_db);
  v("peak_db", m.peak_db);
  v("header", m.header);
}

inline constexpr size_t kMaxSoundClasses = 16;

// masa_msgs/SoundClass (/masa/sound_class): freqselect's predicted urban-sound class of the last
// window, with each class' decision value (> 0 favours it; order = the model's class list).
struct SoundClass {
  static constexpr const char* kRosType = "masa_msgs/msg/SoundClass";
  FixedVector<char, 32> class_name;
  FixedVector<float, kMaxSoundClasses> decision_values;
  Header header;
  friend bool operator==(const SoundClass&, const SoundClass&) = default;
};
template <class V> void visit_fields(SoundClass& m, V&& v) {
  v("class_name", m.class_name);
  v("decision_values", m.decision_values);
  v("header", m.header);
}

// masa_msgs/Quality (/masa/quality): onlinesqa's non-intrusive estimate of one capture window of
// the enhanced speech, raw and exponentially smoothed (the values /STOI and /SDR carry), the
// window's voice-activity share and the agent's response time. Stamp = the sample clock of the
// window's last sample.
struct Quality {
  static constexpr const char* kRosType = "masa_msgs/msg/Quality";
  float stoi = 0.0f;               // this window's estimate, [0, 1]
  float stoi_smoothed = 0.0f;      // as published on /STOI
  float si_sdr = 0.0f;             // this window's estimate, dB
  float si_sdr_smoothed = 0.0f;    // as published on /SDR
  float speech_share = 0.0f;       // share of the window's VAD frames that were speech, [0, 1]
  float window_seconds = 0.0f;     // length of the window assessed
  float response_time = 0.0f;      // s from the window's completion at the agent to publication
  Header header;
  friend bool operator==(const Quality&, const Quality&) = default;
};
template <class V> void visit_fields(Quality& m, V&& v) {
  v("stoi", m.stoi);
  v("stoi_smoothed", m.stoi_smoothed);
  v("si_sdr", m.si_sdr);
  v("si_sdr_smoothed", m.si_sdr_smoothed);
  v("speech_share", m.speech_share);
  v("window_seconds", m.window_seconds);
  v("response_time", m.response_time);
  v("header", m.header);
}

inline constexpr size_t kMaxBruteCandidates = 32;

// masa_msgs/BruteRequest (/masa/brute_request): doaoptimizer_brute asks for the estimated quality
// of `steps` steerings evenly spaced over theta ± range (the reference's BruteTheta request).
struct BruteRequest {
  static constexpr const char* kRosType = "masa_msgs/msg/BruteRequest";
  float theta = 0.0f;  // degrees
  float range = 0.0f;  // degrees either side
  int32_t steps = 1;   // candidates (1: theta alone)
  uint32_t id = 0;     // carried by the answer
  Header header;
  friend bool operator==(const BruteRequest&, const BruteRequest&) = default;
};
template <class V> void visit_fields(BruteRequest& m, V&& v) {
  v("theta", m.theta);
  v("range", m.range);
  v("steps", m.steps);
  v("id", m.id);
  v("header", m.header);
}

// masa_msgs/BruteQualities (/masa/brute_qualities): onlinesqa_brute's answer — each candidate with
// the estimated STOI and SI-SDR of the beam steered there over the last window. Stamp = window end.
struct BruteQualities {
  static constexpr const char* kRosType = "masa_msgs/msg/BruteQualities";
  uint32_t id = 0;
  FixedVector<float, kMaxBruteCandidates> thetas;
  FixedVector<float, kMaxBruteCandidates> stoi;
  FixedVector<float, kMaxBruteCandidates> si_sdr;
  Header header;
  friend bool operator==(const BruteQualities&, const BruteQualities&) = default;
};
template <class V> void visit_fields(BruteQualities& m, V&& v) {
  v("id", m.id);
  v("thetas", m.thetas);
  v("stoi", m.stoi);
  v("si_sdr", m.si_sdr);
  v("header", m.header);
}

inline constexpr size_t kMaxStatsAgents = 16;

// masa_msgs/AgentTiming: one agent's share of a live process's statistics.
struct AgentTiming {
  FixedVector<char, 32> name;
  uint64_t process_calls = 0;      // blocks processed
  float process_ms_mean = 0.0f;    // mean wall time of process(), ms
  float process_ms_max = 0.0f;     // longest process(), ms
  uint64_t dropped_periods = 0;    // input periods lost because the agent fell behind
  uint64_t messages_dropped = 0;   // inbox overflows
  uint64_t output_underruns = 0;   // JACK output periods with no audio ready
  friend bool operator==(const AgentTiming&, const AgentTiming&) = default;
};
template <class V> void visit_fields(AgentTiming& m, V&& v) {
  v("name", m.name);
  v("process_calls", m.process_calls);
  v("process_ms_mean", m.process_ms_mean);
  v("process_ms_max", m.process_ms_max);
  v("dropped_periods", m.dropped_periods);
  v("messages_dropped", m.messages_dropped);
  v("output_underruns", m.output_underruns);
}

// masa_msgs/ProcessStats (/masa/stats): what a live process (`masa live`, `masa agent`)
// reports about itself once a second: JACK periods and xruns, and per agent its timing and losses.
// Stamp = the process's sample clock; counts are totals since the start.
struct ProcessStats {
  static constexpr const char* kRosType = "masa_msgs/msg/ProcessStats";
  FixedVector<char, 32> process;   // the JACK client name (unique per process)
  uint64_t periods = 0;            // JACK periods seen
  uint64_t xruns = 0;              // JACK xruns reported to this client
  FixedVector<AgentTiming, kMaxStatsAgents> agents;
  Header header;
  friend bool operator==(const ProcessStats&, const ProcessStats&) = default;
};
template <class V> void visit_fields(ProcessStats& m, V&& v) {
  v("process", m.process);
  v("periods", m.periods);
  v("xruns", m.xruns);
  v("agents", m.agents);
  v("header", m.header);
}

}  // namespace masa::msg
