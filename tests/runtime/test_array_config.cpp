#include <gtest/gtest.h>

#include <cmath>

#include "masa/runtime/agent.hpp"
#include "masa/runtime/array_config.hpp"

using namespace masa;
using namespace masa::rt;

namespace {

std::string error_of(const std::string& yaml) {
  try {
    parse_array(yaml, "arrays/x.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(ArrayConfig, Aira3MatchesDesign) {
  const ArrayGeometry a = load_array("aira3", MASA_SOURCE_DIR);
  ASSERT_EQ(a.mic_count(), 3);
  EXPECT_DOUBLE_EQ(a.mics[1].y, -0.18);
  EXPECT_DOUBLE_EQ(a.mics[2].x, -0.156);
  EXPECT_DOUBLE_EQ(a.speed_of_sound, 343.0);
  // Equilateral to the millimetre.
  EXPECT_NEAR(a.distance(0, 1), 0.18, 1e-3);
  EXPECT_NEAR(a.distance(1, 2), 0.18, 1e-3);
  EXPECT_NEAR(a.distance(2, 0), 0.18, 1e-3);
  // Front (+x) faces away from mic2: a source at 0° reaches mic0 and mic1 before mic2.
  EXPECT_LT(a.arrival_time(0, 0.0), a.arrival_time(2, 0.0));
  EXPECT_DOUBLE_EQ(a.arrival_time(0, 0.0), a.arrival_time(1, 0.0));
  // +90° is to the left (+y): mic0 (y = 0) hears it before mic1 (y = −0.18).
  EXPECT_LT(a.arrival_time(0, 90.0), a.arrival_time(1, 90.0));
}

TEST(ArrayConfig, EveryShippedArrayLoads) {
  for (const auto& n : available_arrays(MASA_SOURCE_DIR)) {
    const ArrayGeometry a = load_array(n, MASA_SOURCE_DIR);
    EXPECT_GE(a.mic_count(), 2) << n;
  }
}

TEST(ArrayConfig, ClearErrors) {
  EXPECT_EQ(error_of("name: x\n"), "arrays/x.yaml:1: mics: missing (a list of [x, y] or [x, y, z] in metres)");
  EXPECT_EQ(error_of("mics:\n  - [0, 0]\n  - [0, 0]\n"), "arrays/x.yaml:2: mics: mics 0 and 1 coincide (closer than 1 mm)");
  EXPECT_EQ(error_of("mics:\n  - [0, 0]\n  - [0.1, abc]\n"), "arrays/x.yaml:3: mics[1][1]: expected a number, got 'abc'");
  EXPECT_EQ(error_of("mics:\n  - [0]\n"), "arrays/x.yaml:2: mics[0]: expected [x, y] or [x, y, z]");
  EXPECT_EQ(error_of("mics:\n  - {x: 0}\n"), "arrays/x.yaml:2: mics[0]: expected x and y (and optionally z)");
  EXPECT_EQ(error_of("speed_of_sound: -3\nmics: [[0, 0]]\n"), "arrays/x.yaml:1: speed_of_sound: must be positive (m/s)");
  EXPECT_EQ(error_of("mics:\n  - [0, .nan]\n"), "arrays/x.yaml:2: mics[0][1]: expected a finite number, got '.nan'");
  // Unknown keys were ignored silently (a typo'd field looked accepted).
  EXPECT_EQ(error_of("name: x\nspeed_of_snd: 340\nmics: [[0, 0], [0.1, 0]]\n"),
            "arrays/x.yaml:2: speed_of_snd: unknown field (expected name, speed_of_sound, mics)");
  EXPECT_EQ(error_of("mics:\n  - {x: 0, y: 0, w: 1}\n  - [0.1, 0]\n"), "arrays/x.yaml:2: mics[0].w: unknown field (expected x, y, z)");
  // Absurd geometry overflowed float-to-int lag conversions downstream.
  EXPECT_EQ(error_of("mics:\n  - [0, 0]\n  - [1e30, 0]\n"),
            "arrays/x.yaml:2: mics: mic 1 lies more than 10 m from the origin on an axis (coordinates are metres)");
  EXPECT_EQ(error_of("speed_of_sound: 1e-9\nmics: [[0, 0], [0.1, 0]]\n"),
            "arrays/x.yaml:2: mics: speed_of_sound must be within [100, 2000] m/s");
  // Found by fuzz/fuzz_array_yaml: a list as a key (or as the name) escaped as yaml-cpp's bare
  // "bad conversion", naming no file.
  EXPECT_EQ(error_of("mics: [[0, 0], [0.1, 0]]\n? [1, 2]\n: 3\n"),
            "arrays/x.yaml:2: (a key): expected a plain value, not a list or a mapping");
  EXPECT_EQ(error_of("name: [a]\nmics: [[0, 0], [0.1, 0]]\n"),
            "arrays/x.yaml:1: name: expected a plain value, not a list or a mapping");
  EXPECT_EQ(error_of("mics:\n  - {x: 0, y: 0, [z]: 1}\n"),
            "arrays/x.yaml:2: mics[0] (a key): expected a plain value, not a list or a mapping");
}

TEST(ArrayConfig, MissingFileNamesIt) {
  try {
    load_array("nosuch", MASA_SOURCE_DIR);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown array 'nosuch'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("aira3"), std::string::npos);
  }
}
