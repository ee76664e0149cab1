#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "masa/enhancement/demucs.hpp"
#include "masa/nn/safetensors.hpp"

using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {
struct Result {
  int rc;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(MASA_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

fs::path data(const std::string& n) { return fs::path(MASA_SOURCE_DIR) / "tests/enhancement/data" / n; }
fs::path tmp(const std::string& n) {
  auto d = fs::temp_directory_path() / ("masa_conv_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / n;
}
}  // namespace

TEST(ConvertDemucsCli, ConvertsAndTheResultLoads) {
  const auto out = tmp("models/dns.safetensors");
  const auto r = run("convert-demucs " + data("tiny_dns_legacy.th").string() + " " + out.string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("legacy state_dict"));
  EXPECT_THAT(r.out, HasSubstr("demucs H=4 depth=2"));
  const auto st = masa::nn::SafeTensors::load(out);
  EXPECT_EQ(st.meta("source"), "tiny_dns_legacy.th");
  EXPECT_NO_THROW(masa::enhancement::DemucsWeights::load(st));
  const auto j = run("convert-demucs --json --resample 2 " + data("tiny_dns_legacy.th").string() + " " + out.string());
  ASSERT_EQ(j.rc, 0) << j.out;
  EXPECT_THAT(j.out, HasSubstr("\"resample\": \"2\""));
}

TEST(ConvertDemucsCli, BadInputExitsOneAndNamesTheFile) {
  std::ofstream(tmp("junk.th")) << "not a checkpoint";
  const auto r = run("convert-demucs " + tmp("junk.th").string() + " " + tmp("x.safetensors").string());
  EXPECT_EQ(r.rc, 1);
  EXPECT_THAT(r.out, HasSubstr(tmp("junk.th").string()));
  const auto bad = run("convert-demucs --resample 3 " + data("tiny_dns_legacy.th").string() + " " +
                       tmp("y.safetensors").string());
  EXPECT_EQ(bad.rc, 1);
  EXPECT_THAT(bad.out, HasSubstr("resample"));
  EXPECT_EQ(run("convert-demucs").rc, 2);  // usage
  EXPECT_EQ(run("convert-demucs --help").rc, 0);
}
