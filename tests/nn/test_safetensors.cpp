#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "masa/nn/safetensors.hpp"

using namespace masa::nn;
using ::testing::HasSubstr;

namespace {
std::filesystem::path tmp(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("masa_nn_st_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

Tensor make(std::vector<int64_t> shape, float base) {
  Tensor t;
  t.shape = std::move(shape);
  t.data.resize(static_cast<size_t>(t.numel()));
  for (size_t i = 0; i < t.data.size(); ++i) t.data[i] = base + static_cast<float>(i);
  return t;
}

// A hand-written file, independent of write_safetensors.
void write_raw(const std::filesystem::path& p, const std::string& header, const std::string& data) {
  std::ofstream f(p, std::ios::binary);
  const uint64_t n = header.size();
  f.write(reinterpret_cast<const char*>(&n), 8);
  f << header << data;
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const WeightError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SafeTensors, RoundTripKeepsValuesShapesAndMetadata) {
  const auto p = tmp("rt.safetensors");
  write_safetensors(p, {{"a.weight", make({2, 3}, 1.0f)}, {"b", make({4}, -2.5f)}}, {{"architecture", "demucs"}});
  const auto st = SafeTensors::load(p);
  EXPECT_EQ(st.get("a.weight", {2, 3}).data, make({2, 3}, 1.0f).data);
  EXPECT_EQ(st.get("b", {4}).data, make({4}, -2.5f).data);
  EXPECT_EQ(st.meta("architecture"), "demucs");
  EXPECT_EQ(st.tensors().size(), 2u);
}

TEST(SafeTensors, ReadsAHandWrittenFile) {
  const auto p = tmp("hand.safetensors");
  float v[3] = {1.5f, -2.0f, 3.25f};
  write_raw(p, R"({"x":{"dtype":"F32","shape":[3],"data_offsets":[0,12]},"__metadata__":{"k":"v"}})",
            std::string(reinterpret_cast<const char*>(v), 12));
  const auto st = SafeTensors::load(p);
  EXPECT_EQ(st.get("x", {3}).data, (std::vector<float>{1.5f, -2.0f, 3.25f}));
  EXPECT_EQ(st.meta("k"), "v");
}

TEST(SafeTensors, MissingTensorIsNamed) {
  const auto p = tmp("missing.safetensors");
  write_safetensors(p, {{"present", make({1}, 0)}}, {});
  const auto st = SafeTensors::load(p);
  EXPECT_THAT(error_of([&] { st.get("encoder.0.0.weight", {48, 1, 8}); }),
              HasSubstr("tensor 'encoder.0.0.weight' is missing"));
}

TEST(SafeTensors, WrongShapeIsNamedWithBothShapes) {
  const auto p = tmp("shape.safetensors");
  write_safetensors(p, {{"w", make({2, 3}, 0)}}, {});
  const auto st = SafeTensors::load(p);
  const auto msg = error_of([&] { st.get("w", {3, 2}); });
  EXPECT_THAT(msg, HasSubstr("tensor 'w' has shape (2, 3), expected (3, 2)"));
}

TEST(SafeTensors, WrongDtypeIsNamed) {
  const auto p = tmp("dtype.safetensors");
  write_raw(p, R"({"half":{"dtype":"F16","shape":[2],"data_offsets":[0,4]}})", std::string(4, '\0'));
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("tensor 'half': dtype F16, expected F32"));
}

TEST(SafeTensors, TruncatedFileNamesTheTensor) {
  const auto p = tmp("trunc.safetensors");
  write_safetensors(p, {{"a", make({4}, 0)}, {"b", make({100}, 0)}}, {});
  const auto full = std::filesystem::file_size(p);
  std::filesystem::resize_file(p, full - 10);
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("tensor 'b'"));
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("truncated"));
}

TEST(SafeTensors, TruncatedHeaderAndBadJson) {
  const auto p = tmp("hdr.safetensors");
  write_raw(p, "{\"a\":", "");
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("not valid JSON"));
  std::ofstream(p, std::ios::binary | std::ios::trunc) << "abc";
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("truncated"));
  EXPECT_THAT(error_of([&] { SafeTensors::load(tmp("nope.safetensors")); }), HasSubstr("cannot open"));
}

TEST(SafeTensors, SizeThatDoesNotMatchShapeIsNamed) {
  const auto p = tmp("size.safetensors");
  write_raw(p, R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,12]}})", std::string(12, '\0'));
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("tensor 'w': 12 bytes do not hold shape (2, 2)"));
}

TEST(SafeTensors, MissingMetadataKeyIsNamed) {
  const auto p = tmp("meta.safetensors");
  write_safetensors(p, {{"a", make({1}, 0)}}, {});
  const auto st = SafeTensors::load(p);
  EXPECT_THAT(error_of([&] { st.meta("architecture"); }), HasSubstr("metadata 'architecture' is missing"));
}

// A model with NaN weights gave 100 % NaN output with exit 0: the file is refused instead.
TEST(SafeTensors, NonFiniteWeightsAreRefusedNamingTheTensor) {
  const auto p = tmp("nan.safetensors");
  auto bad = make({3}, 0.0f);
  bad.data[2] = std::numeric_limits<float>::quiet_NaN();
  write_safetensors(p, {{"a", make({2}, 1.0f)}, {"w", bad}}, {});
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("tensor 'w': value 2 is NaN; the weights must be finite"));
  bad.data[2] = std::numeric_limits<float>::infinity();
  write_safetensors(p, {{"w", bad}}, {});
  EXPECT_THAT(error_of([&] { SafeTensors::load(p); }), HasSubstr("value 2 is infinite"));
}
