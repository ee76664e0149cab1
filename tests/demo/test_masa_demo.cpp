// The whole `masa demo` on a 10-s version of the paper scene (5 s × 2) with random-weight models:
// four sets, the table beside the paper's, enhanced WAVs, a report with figures per set, step
// timings, and the cached scene reused by a second run. The numbers mean nothing here (random
// weights); what is checked is that every piece is produced and consistent.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_capture.hpp"
#include "demo_test_support.hpp"
#include "masa/audio_io/wav_file.hpp"

namespace fs = std::filesystem;
using masa::test::run_masa;

namespace {

const char* const kSets[] = {"Linear", "FrequencySelection", "DOACorrection", "DOACorrectionMix"};

TEST(Demo, ShortPaperSceneGivesTableWavsReportsAndReusesTheScene) {
  ::setenv("MASA_PESQ", "off", 1);
  const fs::path dir = fs::temp_directory_path() / ("masa-demo-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto models = masa::test::write_random_demo_models(dir / "models");
  // The paper scene, shortened to 5 s repeated twice.
  std::string spec = masa::test::read_text(fs::path(MASA_SOURCE_DIR) / "configs" / "scenes" / "paper.yaml");
  const auto at = spec.find("duration_s: 30");
  ASSERT_NE(at, std::string::npos);
  spec.replace(at, 14, "duration_s: 5");
  const auto rep = spec.find("repeat: 4");
  ASSERT_NE(rep, std::string::npos);
  spec.replace(rep, 9, "repeat: 2");
  const fs::path spec_file = dir / "paper-short.yaml";
  std::ofstream(spec_file) << spec;
  const bool figures = std::system("command -v rsvg-convert > /dev/null 2>&1") == 0;
  const fs::path out = dir / "out";

  std::vector<std::string> args{"demo", "--preset", spec_file.string(), "--out", out.string(), "--window", "last:5"};
  for (const auto& a : masa::test::model_overrides(models)) args.push_back(a);
  if (!figures) args.push_back("--no-figures");
  const auto r = run_masa(args);
  ASSERT_EQ(r.rc, 0) << r.out << r.err;

  // Progress: one numbered line per step, the sets' timings.
  EXPECT_NE(r.err.find("masa demo [1/6] simulating scene " + spec_file.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("masa demo [2/6] set Linear on 10.0 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("masa demo [6/6] table"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("DOACorrectionMix: run "), std::string::npos) << r.err;

  // The table, as printed and as written.
  const std::string md = masa::test::read_text(out / "table.md");
  EXPECT_EQ(r.out.rfind(md, 0), 0u) << r.out;
  EXPECT_NE(md.find("| set | avg DOA error (°) | paper | STOI | paper | PESQ | paper | SDR (dB) | paper | ESTOI | SI-SDR (dB) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| Linear | "), std::string::npos) << md;
  EXPECT_NE(md.find(" | 90.16 | "), std::string::npos) << md;  // the paper's Linear DOA error beside ours
  EXPECT_NE(md.find("| DOACorrection | "), std::string::npos) << md;
  EXPECT_NE(md.find(" | 16.79 |"), std::string::npos) << md;  // the paper's DOACorrection SDR
  EXPECT_NE(md.find("Paper's ordering: **"), std::string::npos) << md;
  EXPECT_NE(md.find("| **total** |"), std::string::npos) << md;
  const auto js = nlohmann::json::parse(masa::test::read_text(out / "table.json"));
  ASSERT_EQ(js["sets"].size(), 4u);
  EXPECT_EQ(js["window"], "last:5");
  EXPECT_DOUBLE_EQ(js["sets"][0]["paper"]["doa_error_deg"].get<double>(), 90.1557);
  EXPECT_DOUBLE_EQ(js["sets"][2]["paper"]["stoi"].get<double>(), 0.8774);
  EXPECT_FALSE(js["sets"][3].contains("paper"));  // DOACorrectionMix is not in the paper
  // Beside each set with a mono beam, that run's beam before the enhancer, scored the same way
  // (DOACorrectionMix's beam is the stereo /jackaudiostereo).
  ASSERT_EQ(js["beam_only"].size(), 3u);
  EXPECT_EQ(js["beam_only"][2]["set"], "DOACorrection (beam only)");
  EXPECT_GT(js["beam_only"][2]["stoi"].get<double>(), 0.0);
  EXPECT_NE(md.find("| DOACorrection (beam only) | "), std::string::npos) << md;
  EXPECT_TRUE(js["ordering"]["evaluated"].get<bool>());
  EXPECT_EQ(js["steps"].size(), 5u);
  EXPECT_GT(js["total_wall_s"].get<double>(), 0.0);

  for (size_t i = 0; i < 4; ++i) {
    const std::string set = kSets[i];
    EXPECT_EQ(js["sets"][i]["set"], set);
    EXPECT_FALSE(js["sets"][i]["doa"].is_null()) << set;  // every set steers through /theta
    // The enhanced speech: the run's /jackaudio_filtered stream, copied.
    const auto wav = masa::audio_io::read_audio(out / "enhanced" / (set + ".wav"));
    EXPECT_EQ(wav.channels, 1) << set;
    EXPECT_EQ(wav.sample_rate, 16000) << set;
    EXPECT_GT(wav.frames(), static_cast<size_t>(9 * 16000)) << set;
    EXPECT_EQ(masa::test::read_text(out / "enhanced" / (set + ".wav")), masa::test::read_text(out / "runs" / set / "topics" / "jackaudio_filtered.wav")) << set;
    EXPECT_TRUE(fs::exists(out / "runs" / set / "report" / "index.html")) << set;
    if (figures) {
      EXPECT_TRUE(fs::exists(out / "runs" / set / "report" / "theta.png")) << set;
      EXPECT_TRUE(fs::exists(out / "runs" / set / "report" / "sources.png")) << set;
    }
  }
  EXPECT_TRUE(fs::exists(out / "runs" / "DOACorrection" / "topics" / "STOI.jsonl"));

  // A second demo reuses the scene (same spec file and seed) and replaces the earlier results.
  const auto mixture_time = fs::last_write_time(out / "scene" / "mixture.wav");
  std::vector<std::string> again{"demo", "--preset", spec_file.string(), "--out", out.string(), "--window", "last:5",
                                 "--sets", "Linear", "--markdown", "--no-figures"};
  // The same test enhancer (Linear's only model): the result must not depend on what models/ holds.
  again.push_back("--set");
  again.push_back("lstmmask.model=" + models.lstmmask.string());
  const auto r2 = run_masa(again);
  ASSERT_EQ(r2.rc, 0) << r2.out << r2.err;
  EXPECT_NE(r2.err.find("masa demo [1/3] scene " + spec_file.string() + ": reusing"), std::string::npos) << r2.err;
  EXPECT_EQ(fs::last_write_time(out / "scene" / "mixture.wav"), mixture_time);
  EXPECT_EQ(r2.out, masa::test::read_text(out / "table.md"));
  EXPECT_EQ(r2.out.rfind("### Scene ", 0), 0u) << r2.out;
  EXPECT_FALSE(fs::exists(out / "runs" / "DOACorrection"));
  EXPECT_FALSE(fs::exists(out / "enhanced" / "DOACorrection.wav"));

  // A changed spec file is simulated again.
  std::ofstream(spec_file, std::ios::app) << "# changed\n";
  const auto r3 = run_masa(again);
  ASSERT_EQ(r3.rc, 0) << r3.err;
  EXPECT_NE(r3.err.find("masa demo [1/3] simulating scene"), std::string::npos) << r3.err;

  // A scene cached by a simulator that rendered specs differently (render_version 1: sources
  // placed from mic0, before they were placed from the array centre) is simulated again.
  {
    auto key = nlohmann::json::parse(masa::test::read_text(out / "scene" / "demo-scene.json"));
    key["render_version"] = 1;
    std::ofstream(out / "scene" / "demo-scene.json") << key.dump();
  }
  const auto r4 = run_masa(again);
  ASSERT_EQ(r4.rc, 0) << r4.err;
  EXPECT_NE(r4.err.find("masa demo [1/3] simulating scene"), std::string::npos) << r4.err;
  EXPECT_EQ(nlohmann::json::parse(masa::test::read_text(out / "scene" / "truth.json"))["directions_from"], "array_centre");

  if (std::getenv("MASA_TEST_KEEP") == nullptr) fs::remove_all(dir);
}

}  // namespace
