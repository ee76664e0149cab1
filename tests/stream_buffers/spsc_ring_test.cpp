#include <gtest/gtest.h>

#include <cstring>
#include <thread>

#include "masa/stream_buffers/spsc_ring.hpp"

using masa::buffers::SpscSlots;

TEST(SpscSlots, FifoFullAndEmpty) {
  SpscSlots r(sizeof(int), 3);
  EXPECT_EQ(r.read_slot(), nullptr);
  for (int i = 0; i < 3; ++i) {
    void* s = r.write_slot();
    ASSERT_NE(s, nullptr);
    std::memcpy(s, &i, sizeof i);
    r.commit();
  }
  EXPECT_EQ(r.write_slot(), nullptr) << "3 slots hold 3";
  EXPECT_EQ(r.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const void* s = r.read_slot();
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(*static_cast<const int*>(s), i);
    r.release();
  }
  EXPECT_EQ(r.read_slot(), nullptr);
  EXPECT_EQ(r.slot_bytes() % alignof(std::max_align_t), 0u);
}

TEST(SpscSlots, TwoThreadsSeeEveryItemInOrder) {
  SpscSlots r(64, 8);
  constexpr uint64_t kN = 200000;
  std::thread producer([&] {
    for (uint64_t i = 0; i < kN;) {
      if (void* s = r.write_slot()) {
        std::memcpy(s, &i, sizeof i);
        r.commit();
        ++i;
      }
    }
  });
  uint64_t expect = 0;
  bool in_order = true;
  while (expect < kN) {
    if (const void* s = r.read_slot()) {
      uint64_t v;
      std::memcpy(&v, s, sizeof v);
      in_order = in_order && v == expect;
      ++expect;
      r.release();
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
}
