// ROS 2 name mapping, ROS_DOMAIN_ID, and the C-sample mapping of every type (no network).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "masa/dds/ros_names.hpp"
#include "masa/dds/type_support.hpp"
#include "masa/messages/messages.hpp"

#include "DOA.h"
#include "JackAudio.h"
#include "ProcessStats.h"

using namespace masa;

TEST(RosNames, TopicsGetTheRtPrefix) {
  EXPECT_EQ(dds::dds_topic_name("/theta"), "rt/theta");
  EXPECT_EQ(dds::dds_topic_name("/masa/levels"), "rt/masa/levels");
  EXPECT_EQ(dds::dds_topic_name("theta_est"), "rt/theta_est");
  EXPECT_THROW(dds::dds_topic_name(""), std::invalid_argument);
}

TEST(RosNames, TypesGetTheDdsModuleAndUnderscore) {
  EXPECT_EQ(dds::dds_type_name("std_msgs/msg/Float32"), "std_msgs::msg::dds_::Float32_");
  EXPECT_EQ(dds::dds_type_name("soundloc/msg/DOA"), "soundloc::msg::dds_::DOA_");
  try {
    dds::dds_type_name("soundloc/DOA");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ROS type 'soundloc/DOA': expected pkg/msg/Type");
  }
}

TEST(RosNames, DomainIdFromTheEnvironment) {
  EXPECT_EQ(dds::parse_domain_id(nullptr), 0);
  EXPECT_EQ(dds::parse_domain_id(""), 0);
  EXPECT_EQ(dds::parse_domain_id("42"), 42);
  for (const char* bad : {"abc", "-1", "233", "7x"}) {
    try {
      dds::parse_domain_id(bad);
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("ROS_DOMAIN_ID='") + bad + "': expected an integer from 0 to 232");
    }
  }
}

TEST(TypeSupport, EveryMessageTypeIsMappedUnderItsRosName) {
  for (const char* t : {msg::Float32::kRosType, msg::DOA::kRosType, msg::Frequencies::kRosType, msg::JackAudio::kRosType,
                        msg::Tracks::kRosType, msg::Levels::kRosType, msg::SoundClass::kRosType,
                        msg::Quality::kRosType, msg::ProcessStats::kRosType, msg::BruteRequest::kRosType,
                        msg::BruteQualities::kRosType}) {
    const auto* ts = dds::find_type_support(t);
    ASSERT_NE(ts, nullptr) << t;
    EXPECT_EQ(std::string(ts->descriptor->m_typename), dds::dds_type_name(t));
    EXPECT_NE(ts->descriptor->m_flagset & DDS_TOPIC_XTYPES_METADATA, 0u) << "our own side carries type information";
    const auto bare = dds::without_type_information(*ts->descriptor);
    EXPECT_EQ(bare.m_flagset & DDS_TOPIC_XTYPES_METADATA, 0u);
    EXPECT_EQ(bare.type_information.sz, 0u);
  }
  EXPECT_EQ(dds::find_type_support(msg::JackAudio::kRosType)->depth, 100);
  EXPECT_EQ(dds::find_type_support(msg::DOA::kRosType)->depth, 10);
  EXPECT_EQ(dds::find_type_support("foo/msg/Bar"), nullptr);
}

template <class T>
T round_trip(const T& in, const char** why) {
  const auto* ts = dds::find_type_support(T::kRosType);
  std::vector<std::max_align_t> wire(ts->wire_size / sizeof(std::max_align_t) + 1);
  ts->to_c(&in, wire.data());
  T out;
  *why = ts->from_c(wire.data(), &out);
  return out;
}

TEST(TypeSupport, RoundTripsKeepEveryField) {
  const char* why = nullptr;
  msg::DOA d;
  d.doas = {10.0f, -45.5f};
  d.confs = {3.0f, 1.0f};
  d.size = 2;
  d.header.stamp = {12, 345};
  d.header.frame_id.assign({"aira3", 5});
  EXPECT_EQ(round_trip(d, &why), d);
  EXPECT_EQ(why, nullptr);

  msg::JackAudio a;
  for (int i = 0; i < 1024; ++i) a.data.push_back(std::sin(0.01f * static_cast<float>(i)));
  a.size = 1024;
  EXPECT_EQ(round_trip(a, &why), a);
  EXPECT_EQ(why, nullptr);

  msg::Tracks t;
  t.tracks.push_back({7, 12.5f, 4.0f, 1.5f});
  t.tracks.push_back({9, -90.0f, 2.0f, 0.5f});
  EXPECT_EQ(round_trip(t, &why), t);
  EXPECT_EQ(why, nullptr);

  msg::Levels l;
  l.rms_db = {-20.0f, -30.0f, -40.0f};
  l.peak_db = {-3.0f, -6.0f, -9.0f};
  EXPECT_EQ(round_trip(l, &why), l);
  msg::Frequencies f;
  f.w = {999.0f, 1229.0f};
  f.size = 2;
  EXPECT_EQ(round_trip(f, &why), f);
  EXPECT_EQ(round_trip(msg::Float32{-12.25f}, &why).data, -12.25f);
  msg::SoundClass sc;
  sc.class_name.assign({"car_horn", 8});
  sc.decision_values = {0.5f, -1.0f};
  EXPECT_EQ(round_trip(sc, &why), sc);
  EXPECT_EQ(why, nullptr);
  msg::Quality q{0.81f, 0.79f, 12.5f, 11.0f, 0.92f, 3.0f, 0.0213f, {}};
  q.header.stamp = {7, 500};
  EXPECT_EQ(round_trip(q, &why), q);
  EXPECT_EQ(why, nullptr);
  q.si_sdr = std::nanf("");
  round_trip(q, &why);
  ASSERT_NE(why, nullptr);
  EXPECT_STREQ(why, "a float is NaN or infinite");

  msg::BruteRequest br{12.5f, 15.0f, 5, 42, {}};
  br.header.stamp = {9, 250};
  why = nullptr;
  EXPECT_EQ(round_trip(br, &why), br);
  EXPECT_EQ(why, nullptr);
  msg::BruteQualities bq;
  bq.id = 42;
  bq.thetas = {-2.5f, 12.5f, 27.5f};
  bq.stoi = {0.61f, 0.72f, 0.58f};
  bq.si_sdr = {3.5f, 6.25f, 2.0f};
  bq.header.stamp = {9, 500};
  EXPECT_EQ(round_trip(bq, &why), bq);
  EXPECT_EQ(why, nullptr);
  bq.stoi.push_back(0.5f);  // one more quality than candidates
  round_trip(bq, &why);
  ASSERT_NE(why, nullptr);
  EXPECT_STREQ(why, "thetas, stoi and si_sdr differ in length");

  msg::ProcessStats ps;
  ps.process.assign({"masa-soundloc", 13});
  ps.periods = 123456789012ull;
  ps.xruns = 3;
  for (const char* n : {"soundloc", "beamformphase"}) {
    msg::AgentTiming timing;
    timing.name.assign({n, std::strlen(n)});
    timing.process_calls = 1000;
    timing.process_ms_mean = 0.05f;
    timing.process_ms_max = 1.25f;
    timing.dropped_periods = 2;
    timing.messages_dropped = 4;
    timing.output_underruns = 5;
    ps.agents.push_back(timing);
  }
  ps.header.stamp = {3, 1000};
  why = nullptr;
  EXPECT_EQ(round_trip(ps, &why), ps);
  EXPECT_EQ(why, nullptr);
  ps.agents[1].process_ms_max = std::nanf("");
  round_trip(ps, &why);
  ASSERT_NE(why, nullptr);
  EXPECT_STREQ(why, "a float is NaN or infinite");
}

TEST(TypeSupport, MalformedSamplesAreRefusedWithTheReason) {
  const auto* ts = dds::find_type_support(msg::DOA::kRosType);
  float doas[40] = {1, 2, 3}, confs[40] = {1, 1, 1};
  soundloc_msg_dds__DOA_ s{};
  s.header.frame_id = const_cast<char*>("");
  auto check = [&](uint32_t nd, uint32_t nc, uint16_t size, const char* expected) {
    s.doas = {nd, nd, doas, false};
    s.confs = {nc, nc, confs, false};
    s.size = size;
    msg::DOA out;
    const char* why = ts->from_c(&s, &out);
    if (expected == nullptr) {
      EXPECT_EQ(why, nullptr);
    } else {
      ASSERT_NE(why, nullptr);
      EXPECT_STREQ(why, expected);
    }
  };
  check(3, 3, 3, nullptr);
  check(3, 2, 3, "doas and confs differ in length");
  check(3, 3, 4, "size disagrees with the length of doas");
  check(40, 40, 40, "more doas than the message holds (32)");
  doas[1] = NAN;
  check(3, 3, 3, "a float is NaN or infinite");
  doas[1] = INFINITY;
  check(3, 3, 3, "a float is NaN or infinite");

  const auto* ja = dds::find_type_support(msg::JackAudio::kRosType);
  std::vector<float> big(5000, 0.0f);
  jack_msgs_msg_dds__JackAudio_ a{};
  a.header.frame_id = const_cast<char*>("");
  a.data = {5000, 5000, big.data(), false};
  a.size = 5000 % 65536;
  auto out = std::make_unique<msg::JackAudio>();
  EXPECT_STREQ(ja->from_c(&a, out.get()), "more samples than the message holds (4096)");
  a.data = {1024, 1024, big.data(), false};
  a.size = 1000;
  EXPECT_STREQ(ja->from_c(&a, out.get()), "size disagrees with the length of data");
  a.size = 1024;
  std::string long_frame(40, 'x');
  a.header.frame_id = long_frame.data();
  EXPECT_STREQ(ja->from_c(&a, out.get()), "header.frame_id is longer than 32 characters");
}

TEST(TypeSupport, MalformedProcessStatsAreRefusedWithTheReason) {
  const auto* ts = dds::find_type_support(msg::ProcessStats::kRosType);
  masa_msgs_msg_dds__AgentTiming_ items[20] = {};
  std::string name = "soundloc";
  for (auto& a : items) a.name = name.data();
  masa_msgs_msg_dds__ProcessStats_ s{};
  std::string process = "masa_live";
  s.process = process.data();
  s.header.frame_id = const_cast<char*>("");
  auto out = std::make_unique<msg::ProcessStats>();
  s.agents = {2, 2, items, false};
  EXPECT_EQ(ts->from_c(&s, out.get()), nullptr);
  EXPECT_EQ(out->agents.size(), 2u);
  s.agents = {20, 20, items, false};
  EXPECT_STREQ(ts->from_c(&s, out.get()), "more agents than the message holds (16)");
  s.agents = {2, 2, items, false};
  std::string long_name(40, 'x');
  items[1].name = long_name.data();
  EXPECT_STREQ(ts->from_c(&s, out.get()), "an agent name is longer than 32 characters");
  items[1].name = name.data();
  s.process = long_name.data();
  EXPECT_STREQ(ts->from_c(&s, out.get()), "process is longer than 32 characters");
}
