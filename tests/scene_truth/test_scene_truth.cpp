// read_truth: the fields every reader of a scene uses, and each malformed part named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "masa/scene_truth/scene_truth.hpp"

namespace fs = std::filesystem;
using masa::scene::read_truth;
using masa::scene::TruthError;

namespace {

fs::path write(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / ("masa-truth-" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / name) << text;
  return d / name;
}

std::string error_of(const std::string& text) {
  try {
    read_truth(write("bad.json", text));
  } catch (const TruthError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SceneTruth, ReadsSourcesTracksActivityAndTheArray) {
  const auto t = read_truth(write("truth.json", R"({"duration_s": 12.5,
    "array": {"name": "aira3", "mics": [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]]},
    "sources": [{"id": "horn", "role": "interferer", "class": "car_horn", "azimuth": [[0, 90]]},
                {"id": "talker", "role": "target", "class": "speech", "azimuth": [[0, 10], [5, 20.5]],
                 "activity": [[0.5, 4.0], [6, 12]]}]})"));
  EXPECT_DOUBLE_EQ(t.duration_s, 12.5);
  ASSERT_EQ(t.sources.size(), 2u);
  ASSERT_NE(t.target(), nullptr);
  EXPECT_EQ(t.target()->id, "talker");
  ASSERT_EQ(t.target()->azimuth.size(), 2u);
  EXPECT_DOUBLE_EQ(t.target()->azimuth[1].t, 5.0);
  EXPECT_DOUBLE_EQ(t.target()->azimuth[1].deg, 20.5);
  ASSERT_EQ(t.target()->activity.size(), 2u);
  EXPECT_DOUBLE_EQ(t.target()->activity[1].second, 12.0);
  ASSERT_TRUE(t.array.has_value());
  EXPECT_EQ(t.array->name, "aira3");
  EXPECT_EQ(t.array->mic_count(), 3);
  EXPECT_EQ(t.sources[0].cls, "car_horn");
  EXPECT_EQ(t.document["sources"].size(), 2u);  // the whole file stays at hand
  // No target, no array: both optional here (the readers that need them say so).
  const auto u = read_truth(write("plain.json", R"({"sources": [{"id": "a"}]})"));
  EXPECT_EQ(u.target(), nullptr);
  EXPECT_FALSE(u.array.has_value());
  EXPECT_TRUE(u.sources[0].azimuth.empty());
}

TEST(SceneTruth, EachMalformedPartIsNamed) {
  EXPECT_NE(error_of("{").find("bad.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("[]").find("bad.json: expected a JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"sources": 3})").find("bad.json: field sources must be a list"), std::string::npos);
  EXPECT_NE(error_of(R"({"sources": [7]})").find("bad.json: sources[0] must be an object"), std::string::npos);
  EXPECT_NE(error_of(R"({"sources": [{"id": 4}]})").find("bad.json: sources[0].id must be a string"), std::string::npos);
  EXPECT_NE(error_of(R"({"sources": [{"id": "t", "azimuth": [[0, "x"]]}]})").find("bad.json: sources[t].azimuth entries must be [t, degrees]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"sources": [{"id": "t", "activity": [[1]]}]})").find("sources[t].activity entries must be [t0, t1]"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"sources": [], "array": {"mics": [[0, 0]]}})").find("array.mics entries must be [x, y, z]"),
            std::string::npos);
  try {
    read_truth("/nonexistent/truth.json");
    ADD_FAILURE();
  } catch (const TruthError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/truth.json: cannot read");
  }
}
