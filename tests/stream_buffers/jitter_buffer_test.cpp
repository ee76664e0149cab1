#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "masa/stream_buffers/jitter_buffer.hpp"

using masa::buffers::JitterBuffer;

TEST(JitterBuffer, WaitsForTheFillTargetThenPlaysInOrder) {
  JitterBuffer jb;
  jb.configure({100, 30});
  std::vector<float> in(20);
  std::iota(in.begin(), in.end(), 1.0f);
  std::vector<float> out(10);
  jb.push(in);
  jb.pull(out);
  EXPECT_FALSE(jb.playing());
  EXPECT_EQ(out, std::vector<float>(10, 0.0f));
  jb.push(std::vector<float>(10, 21.0f));  // 30 buffered: target reached
  jb.pull(out);
  EXPECT_TRUE(jb.playing());
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[9], 10.0f);
  EXPECT_EQ(jb.fill(), 20u);
  EXPECT_EQ(jb.underruns(), 0u);
  EXPECT_EQ(jb.silence_samples(), 10u);
}

TEST(JitterBuffer, UnderrunInsertsSilenceAndRefills) {
  JitterBuffer jb;
  jb.configure({100, 10});
  jb.push(std::vector<float>(15, 1.0f));
  std::vector<float> out(10);
  jb.pull(out);
  jb.pull(out);  // only 5 left
  EXPECT_EQ(out[4], 1.0f);
  EXPECT_EQ(out[5], 0.0f);
  EXPECT_EQ(jb.underruns(), 1u);
  EXPECT_FALSE(jb.playing());
  jb.push(std::vector<float>(5, 2.0f));  // below the target again: still silent
  jb.pull(out);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_EQ(jb.underruns(), 1u) << "refilling is not another underrun";
}

TEST(JitterBuffer, OverrunDropsTheOldest) {
  JitterBuffer jb;
  jb.configure({10, 5});
  std::vector<float> in(14);
  std::iota(in.begin(), in.end(), 0.0f);
  jb.push(in);
  EXPECT_EQ(jb.overruns(), 1u);
  EXPECT_EQ(jb.dropped_samples(), 4u);
  std::vector<float> out(10);
  jb.pull(out);
  EXPECT_EQ(out.front(), 4.0f);
  EXPECT_EQ(out.back(), 13.0f);
}

TEST(JitterBuffer, BadParameters) {
  JitterBuffer jb;
  EXPECT_THROW(jb.configure({0, 0}), std::invalid_argument);
  try {
    jb.configure({10, 20});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "jitter buffer target must not exceed its capacity");
  }
}
