// `masa doa-protocol`: the scoring rule, the grid and its refusals, and a short protocol on a
// 24-s version of the paper scene with random-weight models (the numbers mean nothing; what is
// checked is that every run is made and scored, the error reaches the agent it is aimed at, and
// forked workers give exactly the sequential results).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_capture.hpp"
#include "demo_test_support.hpp"
#include "masa/evaluation/doa_protocol.hpp"
#include "masa/runtime/agent.hpp"

namespace fs = std::filesystem;
using masa::evaluation::ProtocolOptions;
using masa::metrics::TimedAngle;
using masa::test::run_masa;

namespace {

}  // namespace

TEST(DoaProtocol, ScoredRmsSkipsTheFirstQuarterAndWrapsAngles) {
  const std::vector<TimedAngle> truth = {{0.0, 178.0}, {100.0, 178.0}};
  // 8 values: the first 2 are not scored; the rest are 4° off across the ±180° seam.
  std::vector<TimedAngle> theta;
  for (int i = 0; i < 8; ++i) theta.push_back({1.0 + i, i < 2 ? 90.0 : -178.0});
  EXPECT_NEAR(masa::evaluation::scored_rms(theta, truth, 0.0, 0.25), 4.0, 1e-9);
  // Every value scored: the two at 90° count too.
  EXPECT_GT(masa::evaluation::scored_rms(theta, truth, 0.0, 0.0), 40.0);
  EXPECT_TRUE(std::isnan(masa::evaluation::scored_rms({}, truth, 0.0, 0.25)));
  // The time shift moves along a moving truth: the run started 10 s into the scene.
  const std::vector<TimedAngle> moving = {{0.0, 0.0}, {20.0, 20.0}};
  EXPECT_NEAR(masa::evaluation::scored_rms({{5.0, 15.0}}, moving, 10.0, 0.0), 0.0, 1e-9);
}

TEST(DoaProtocol, CasesAlternateTheSideAndSpreadTheStarts) {
  ProtocolOptions o;
  o.errors = {10};
  o.runs = 4;
  o.offset_step_s = 2.0;
  const auto c = masa::evaluation::protocol_cases(o, 60.0);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].signed_error, 10.0);
  EXPECT_EQ(c[1].signed_error, -10.0);
  EXPECT_EQ(c[3].offset_s, 6.0);
  EXPECT_NE(c[0].noise_seed, c[1].noise_seed);
}

TEST(DoaProtocol, BadGridsAreRefusedWithTheOption) {
  auto error = [](ProtocolOptions o, double duration) {
    try {
      masa::evaluation::protocol_cases(o, duration);
    } catch (const masa::rt::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ProtocolOptions o;
  o.qualities = {"pesq"};
  EXPECT_NE(error(o, 120).find("--quality 'pesq'"), std::string::npos);
  o = {};
  o.etas = {0.0};
  EXPECT_NE(error(o, 120).find("--eta"), std::string::npos);
  o = {};
  o.errors = {};
  EXPECT_NE(error(o, 120).find("--errors"), std::string::npos);
  o = {};
  // 10 runs 3 s apart leave 3 s of a 30-s scene.
  EXPECT_NE(error(o, 30).find("lower --offset-step"), std::string::npos) << error(o, 30);
}

TEST(DoaProtocol, CliRefusalsNameTheProblemAndWriteNothing) {
  const fs::path dir = fs::temp_directory_path() / ("masa-doa-protocol-err-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto r = run_masa({"doa-protocol", "--scene", (dir / "nope").string(), "-q"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("not a scene directory"), std::string::npos) << r.err;
  r = run_masa({"doa-protocol", "--scene", dir.string(), "--inject", "sideways"});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(DoaProtocol, ShortProtocolScoresEveryRunAndWorkersMatchTheSequentialRun) {
  const fs::path dir = fs::temp_directory_path() / ("masa-doa-protocol-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto models = masa::test::write_random_demo_models(dir / "models");
  std::string spec = masa::test::read_text(fs::path(MASA_SOURCE_DIR) / "configs" / "scenes" / "paper.yaml");
  spec.replace(spec.find("duration_s: 30"), 14, "duration_s: 12");
  spec.replace(spec.find("repeat: 4"), 9, "repeat: 2");
  std::ofstream(dir / "paper-short.yaml") << spec;
  const fs::path scene = dir / "scene";
  auto r = run_masa({"sim", "--spec", (dir / "paper-short.yaml").string(), "--out", scene.string(), "-q"});
  ASSERT_EQ(r.rc, 0) << r.err;

  auto protocol = [&](const std::string& jobs, const std::string& inject, const fs::path& json) {
    std::vector<std::string> args{"doa-protocol", "--scene", scene.string(), "--errors", "5,20", "--runs", "2",
                                  "--quality", "stoi,sdr", "-j", jobs, "--inject", inject, "--json", json.string(), "-q",
                                  "--set-param", "lstmmask.model=" + models.lstmmask.string(),
                                  "--set-param", "onlinesqa.model=" + models.qe.string()};
    auto res = run_masa(args);
    EXPECT_EQ(res.rc, 0) << res.err;
    return res;
  };
  const auto seq = protocol("1", "start", dir / "seq.json");
  protocol("2", "start", dir / "par.json");
  const auto a = nlohmann::json::parse(masa::test::read_text(dir / "seq.json"));
  const auto b = nlohmann::json::parse(masa::test::read_text(dir / "par.json"));
  EXPECT_EQ(a["combinations"], b["combinations"]);
  EXPECT_FALSE(fs::exists(dir / "seq.json.partial"));
  ASSERT_EQ(a["combinations"].size(), 2u);
  EXPECT_DOUBLE_EQ(a["run_length_s"].get<double>(), 21.0);
  for (const auto& c : a["combinations"]) {
    ASSERT_EQ(c["per_error"].size(), 2u);
    for (const auto& pe : c["per_error"]) {
      ASSERT_EQ(pe["rms"].size(), 2u);
      for (const auto& v : pe["rms"]) EXPECT_TRUE(v.is_number()) << c.dump();  // every run published θ_corr
    }
  }
  EXPECT_NE(seq.out.find("Quality stoi"), std::string::npos) << seq.out;
  EXPECT_NE(seq.out.find("| 1.5 | 0.30 |"), std::string::npos) << seq.out;

  // The error reaches the agent it is aimed at: a 20° start (soundloc's θ_est is taken only
  // within 15° of θ_corr) and a 20°-biased soundloc both leave θ_corr far from the truth when the
  // quality carries no information (random weights), and the two injections differ.
  const auto far = [&](const nlohmann::json& report) {
    for (const auto& pe : report["combinations"][0]["per_error"])
      if (pe["error"] == 20.0) return pe["mean_rms"].get<double>();
    return -1.0;
  };
  EXPECT_GT(far(a), 8.0) << a.dump();
  protocol("2", "soundloc", dir / "biased.json");
  const auto biased = nlohmann::json::parse(masa::test::read_text(dir / "biased.json"));
  EXPECT_EQ(biased["injection"], "soundloc");
  EXPECT_GT(far(biased), 8.0) << biased.dump();
  EXPECT_NE(biased["combinations"], a["combinations"]);
  fs::remove_all(dir);
}
