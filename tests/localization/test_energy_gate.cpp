#include <gtest/gtest.h>

#include <cmath>

#include "masa/localization/energy_gate.hpp"

using namespace masa::localization;

namespace {
double db(double x) { return std::pow(10.0, x / 10.0); }
constexpr double kBlock = 1024.0 / 48000.0;
}  // namespace

TEST(EnergyGate, WarmUpThenOpensAboveTheFloorByTheMargin) {
  EnergyGate g;
  g.configure({});
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(g.update(db(-60), kBlock));  // warm-up never passes
  EXPECT_FALSE(g.update(db(-58), kBlock));  // 2 dB up: below the 3 dB margin
  EXPECT_TRUE(g.update(db(-50), kBlock));   // 10 dB up
  EXPECT_NEAR(g.floor_db(), -60.0 + 2 * 0.5 * kBlock, 1e-6);
}

TEST(EnergyGate, FloorFallsAtOnceAndRisesSlowly) {
  EnergyGate g;
  g.configure({});
  for (int i = 0; i < 5; ++i) g.update(db(-40), kBlock);
  g.update(db(-70), kBlock);
  EXPECT_NEAR(g.floor_db(), -70.0, 1e-9);
  // A sound 10 dB up that never pauses: after (10 - margin) / rise = 14 s it is background.
  int open = 0;
  for (int i = 0; i < static_cast<int>(20.0 / kBlock); ++i) open += g.update(db(-60), kBlock);
  EXPECT_NEAR(open * kBlock, 14.0, 0.1);  // open while 10 dB - 0.5 dB/s * t > 3 dB
}

TEST(EnergyGate, AbsoluteMinimumKeepsSilenceOut) {
  EnergyGate g;
  EnergyGateParams p;
  p.min_level_db = -80;
  g.configure(p);
  for (int i = 0; i < 5; ++i) g.update(0.0, kBlock);
  EXPECT_FALSE(g.update(db(-85), kBlock));
  EXPECT_TRUE(g.update(db(-70), kBlock));
}
