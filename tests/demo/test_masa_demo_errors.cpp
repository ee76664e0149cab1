// `masa demo`'s bad inputs: each is refused with a message naming what is wrong, before anything
// is simulated, and the output folder is left exactly as it was.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_capture.hpp"
#include "demo_test_support.hpp"

namespace fs = std::filesystem;
using masa::test::run_masa;

namespace {

class DemoErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("masa-demo-errors-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    models = masa::test::write_random_demo_models(dir / "models");
    out = dir / "out";
  }
  void TearDown() override { fs::remove_all(dir); }

  // demo with `extra` options, out = dir/out, and the random models unless only Linear runs (an
  // override no set can take is an error of its own).
  masa::test::CliResult demo(std::vector<std::string> extra, bool with_models = true) {
    std::vector<std::string> args{"demo", "--out", out.string()};
    if (with_models)
      for (const auto& a : masa::test::model_overrides(models)) args.push_back(a);
    for (auto& a : extra) args.push_back(std::move(a));
    return run_masa(args);
  }
  fs::path dir, out;
  masa::test::DemoModels models;
};

TEST_F(DemoErrors, MissingModelNamesTheFileAndHowToMakeItAndWritesNothing) {
  const std::string absent = (dir / "absent" / "qe-small.safetensors").string();
  const auto r = demo({"--set", "onlinesqa.model=" + absent});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("masa demo cannot run; nothing was written"), std::string::npos) << r.err;
  // Both sets that load the file are named, with the agent, the remedy and the override.
  EXPECT_NE(r.err.find("set DOACorrection: " + absent + " does not exist (agent onlinesqa, parameter model); train it with "
                       "`masa-train qe --out DIR --export " + absent + "` (docs/training.md), or use another file with "
                       "--set onlinesqa.model=PATH"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("set DOACorrectionMix: " + absent), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("set Linear:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, MissingModelLeavesAnEarlierDemoUntouched) {
  fs::create_directories(out / "runs" / "Linear");
  std::ofstream(out / "table.md") << "earlier table\n";
  const std::string absent = (dir / "absent" / "lstmmaskmix-small.safetensors").string();
  const auto r = demo({"--set", "lstmmaskmix.model=" + absent});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("set DOACorrectionMix: " + absent + " does not exist (agent lstmmaskmix, parameter model); train it "
                       "with `masa-train lstmmaskmix --out DIR --export " + absent + "`"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(masa::test::read_text(out / "table.md"), "earlier table\n");
  EXPECT_TRUE(fs::is_directory(out / "runs" / "Linear"));
  EXPECT_FALSE(fs::exists(out / "scene"));
}

TEST_F(DemoErrors, SetWithAnUnknownAgentIsNamed) {
  const fs::path set = dir / "Broken.yaml";
  std::ofstream(set) << "name: Broken\nagents:\n  - name: x\n    type: nosuchagent\n";
  const auto r = demo({"--sets", "Linear," + set.string()}, false);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("set " + set.string() + ": " + set.string() + ": unknown agent type 'nosuchagent'; known agents:"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, UnknownSetIsNamed) {
  const auto r = demo({"--sets", "Linear,NoSuchSet"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("NoSuchSet"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, OverrideForAnAgentNoSetHasIsNamed) {
  const auto r = demo({"--sets", "Linear", "--set", "onlinesqa.hop=2"}, false);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--set onlinesqa.hop=2: none of the sets (Linear) has an agent named 'onlinesqa'"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, BadOverrideValueIsNamed) {
  const auto r = demo({"--sets", "Linear", "--set", "soundloc.max_sources=many"}, false);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("max_sources"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("many"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, BadWindowIsNamed) {
  const auto r = demo({"--window", "sideways"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("--window sideways: expected all, last:SECONDS, first:SECONDS or FROM:TO"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, UnknownPresetIsNamedWithTheKnownOnes) {
  const auto r = demo({"--preset", "nosuchscene"});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("unknown scene 'nosuchscene'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("paper"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, MissingSceneDirectoryIsNamed) {
  const fs::path absent = dir / "no-scene";
  const auto r = demo({"--scene", absent.string()});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(absent.string() + ": not a scene directory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(DemoErrors, SceneAndPresetTogetherIsAUsageError) {
  const auto r = demo({"--scene", dir.string(), "--preset", "paper"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE((r.out + r.err).find("excludes"), std::string::npos) << r.out << r.err;
}

}  // namespace
