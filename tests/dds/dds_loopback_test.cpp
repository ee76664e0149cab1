// Two DDS participants in one process, loopback only: one with XTypes type information (ours),
// one registered without it (as a ROS 2 node). Values arrive in field order; malformed samples
// are dropped and counted.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "live_test_support.hpp"
#include "masa/dds/transport.hpp"
#include "masa/messages/messages.hpp"

using namespace masa;

namespace {

using masa::testing::wait_until;

class DdsLoopback : public ::testing::Test {
 protected:
  void SetUp() override { masa::testing::use_loopback_dds(); }
};

}  // namespace

TEST_F(DdsLoopback, ReaderWithoutTypeInformationReceivesThetaAndThetaEst) {
  dds::DdsTransport ours;  // with type information
  dds::DdsTransport ros({.domain = -1, .type_information = false, .security_dir = {}});
  std::mutex m;
  std::vector<float> thetas;
  std::vector<msg::DOA> doas;
  ros.add_reader("/theta", msg::Float32::kRosType, [&](const void* p) {
    std::lock_guard l(m);
    thetas.push_back(static_cast<const msg::Float32*>(p)->data);
  });
  ros.add_reader("/theta_est", msg::DOA::kRosType, [&](const void* p) {
    std::lock_guard l(m);
    doas.push_back(*static_cast<const msg::DOA*>(p));
  });
  ros.start();
  const int wt = ours.add_writer("/theta", msg::Float32::kRosType);
  const int wd = ours.add_writer("/theta_est", msg::DOA::kRosType);
  ASSERT_TRUE(wait_until([&] { return ours.matched_readers(wt) > 0 && ours.matched_readers(wd) > 0; }, 10));
  // Volatile readers can miss what is written right after the match (docs/design.md §4.4 pitfall 5): resend
  // until the first arrives, then count the rest exactly.
  constexpr float kProbe = -1.0f;  // not one of the data values below
  msg::DOA d;
  d.doas = {15.0f, -120.0f};
  d.confs = {5.0f, 2.0f};
  d.size = 2;
  d.header.stamp = msg::sample_clock_to_time(48000 * 3);
  ASSERT_TRUE(wait_until(
      [&] {
        const msg::Float32 probe{kProbe};
        ours.write(wt, &probe);
        std::lock_guard l(m);
        return !thetas.empty();
      },
      10));
  {
    std::lock_guard l(m);
    thetas.clear();
  }
  for (int k = 0; k < 5; ++k) {
    msg::Float32 t{0.5f * static_cast<float>(k)};
    ours.write(wt, &t);
    ours.write(wd, &d);
  }
  // Probes still in flight when the list was cleared may arrive late: they are not the data.
  auto data = [&] {
    std::vector<float> v;
    for (float t : thetas)
      if (t != kProbe) v.push_back(t);
    return v;
  };
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard l(m);
        return data().size() >= 5 && doas.size() >= 5;
      },
      10));
  std::lock_guard l(m);
  EXPECT_EQ(data(), (std::vector<float>{0.0f, 0.5f, 1.0f, 1.5f, 2.0f}));
  EXPECT_EQ(doas.back(), d);
  EXPECT_EQ(msg::time_to_sample_clock(doas.back().header.stamp), 48000 * 3);
}

TEST_F(DdsLoopback, MalformedSamplesAreDroppedAndCounted) {
  dds::DdsTransport sender;
  dds::DdsTransport receiver({.domain = -1, .type_information = false, .security_dir = {}});
  std::atomic<int> got{0};
  const int r = receiver.add_reader("/theta_est", msg::DOA::kRosType, [&](const void*) { ++got; });
  const int rt = receiver.add_reader("/theta", msg::Float32::kRosType, [&](const void*) { ++got; });
  receiver.start();
  const int w = sender.add_writer("/theta_est", msg::DOA::kRosType);
  const int wt = sender.add_writer("/theta", msg::Float32::kRosType);
  ASSERT_TRUE(wait_until([&] { return sender.matched_readers(w) > 0 && sender.matched_readers(wt) > 0; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // docs/design.md §4.4 pitfall 5
  msg::DOA ok;
  ok.doas = {1.0f};
  ok.confs = {1.0f};
  ok.size = 1;
  msg::DOA bad_size = ok;
  bad_size.size = 3;
  msg::DOA bad_len = ok;
  bad_len.confs.clear();
  msg::DOA bad_nan = ok;
  bad_nan.doas[0] = NAN;
  for (const auto* m : {&ok, &bad_size, &bad_len, &bad_nan, &ok}) sender.write(w, m);
  msg::Float32 nan_theta{NAN};
  sender.write(wt, &nan_theta);
  ASSERT_TRUE(wait_until([&] { return receiver.counters(r).malformed + receiver.counters(r).received >= 5 &&
                                      receiver.counters(rt).malformed >= 1; }, 10));
  EXPECT_EQ(receiver.counters(r).received, 2u);
  EXPECT_EQ(receiver.counters(r).malformed, 3u);
  EXPECT_EQ(receiver.counters(rt).malformed, 1u);
  EXPECT_EQ(got.load(), 2);
  EXPECT_EQ(receiver.last_malformed_reason(rt), "data is NaN or infinite");
  const auto st = receiver.statistics();
  EXPECT_EQ(st["readers"][0]["malformed"], 3);
}

TEST_F(DdsLoopback, UnknownTypeAndBadDomainAreReported) {
  dds::DdsTransport t;
  try {
    t.add_writer("/x", "foo/msg/Bar");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "DDS: message type foo/msg/Bar (topic /x) has no DDS mapping");
  }
  setenv("ROS_DOMAIN_ID", "999", 1);
  try {
    dds::DdsTransport bad;
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "ROS_DOMAIN_ID='999': expected an integer from 0 to 232");
  }
}
