#include <gtest/gtest.h>

#include "masa/messages/messages.hpp"
#include "masa/runtime/message_json.hpp"
#include "masa/runtime/topic_type.hpp"

using namespace masa;

TEST(Messages, SampleClockToRosTimeIsExactBothWays) {
  for (int64_t s : {int64_t{0}, int64_t{1}, int64_t{47999}, int64_t{48000}, int64_t{48001}, int64_t{5760000}, int64_t{123456789}}) {
    const msg::Time t = msg::sample_clock_to_time(s);
    EXPECT_LT(t.nanosec, 1000000000u);
    EXPECT_EQ(msg::time_to_sample_clock(t), s) << s;
  }
  const msg::Time t = msg::sample_clock_to_time(48000 + 24000);
  EXPECT_EQ(t.sec, 1);
  EXPECT_EQ(t.nanosec, 500000000u);
}

TEST(Messages, FixedVectorRefusesBeyondCapacity) {
  msg::FixedVector<float, 2> v;
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_FALSE(v.push_back(3));
  EXPECT_EQ(v.size(), 2u);
}

TEST(Messages, JsonRoundTripFollowsMsgFieldNames) {
  msg::DOA m;
  m.doas = {10.0f, -90.0f};
  m.confs = {5.0f, 3.0f};
  m.size = 2;
  m.header.stamp = msg::sample_clock_to_time(96000);
  const auto& type = rt::topic_type_of<msg::DOA>();
  EXPECT_STREQ(type.ros_type, "soundloc/msg/DOA");
  const nlohmann::json j = type.to_json(&m);
  EXPECT_EQ(j["doas"][1], -90.0);
  EXPECT_EQ(j["size"], 2);
  EXPECT_EQ(j["header"]["stamp"]["sec"], 2);
  msg::DOA back;
  type.from_json(j, &back);
  EXPECT_EQ(back, m);
}

TEST(Messages, JsonErrorsNameTheField) {
  const auto& type = rt::topic_type_of<msg::Float32>();
  msg::Float32 m;
  try {
    type.from_json(nlohmann::json{{"data", "x"}}, &m);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "std_msgs/msg/Float32.data: expected a number");
  }
}
