// `masa eval` on a short scene written here (docs/scene_format.md) with a trivial set made of
// the test agent test_eval_echo: mic 0 decimated to 16 kHz and delayed by a declared latency.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_capture.hpp"
#include "masa/audio_io/wav_file.hpp"
#include "masa/evaluation/scene_eval.hpp"
#include "masa/metrics/bss_eval.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"
#include "signals.hpp"

namespace fs = std::filesystem;
using masa::test::run_masa;

namespace {

constexpr int kSeconds = 3;
constexpr double kSnrDb = 10.0;

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("MASA_PESQ", "off", 1);
    dir = fs::temp_directory_path() / ("masa-eval-test-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    scene = dir / "scene";
    fs::create_directories(scene / "refs");
    // Target at 16 kHz; at 48 kHz every third sample is the 16 kHz one, so the test agent's
    // 3:1 decimation returns it exactly.
    const auto s16 = masa::metrics::test::speech_like(16000, kSeconds, 31);
    target16.assign(s16.begin(), s16.end());
    const auto noise = masa::metrics::test::white_noise(target16.size() * 3, 32);
    double es = 0, en = 0;
    for (size_t m = 0; m < target16.size(); ++m) es += s16[m] * s16[m], en += noise[3 * m] * noise[3 * m];
    const double g = std::sqrt(es / en / std::pow(10.0, kSnrDb / 10.0));
    masa::audio_io::AudioData mix;
    mix.sample_rate = 48000;
    mix.channels = 3;
    mic0.resize(target16.size() * 3);
    for (size_t n = 0; n < mic0.size(); ++n) {
      const size_t m = n / 3;
      const double a = s16[m], b = m + 1 < s16.size() ? s16[m + 1] : 0.0;
      const double t = a + (b - a) * static_cast<double>(n % 3) / 3.0;  // in-between samples: linear
      mic0[n] = static_cast<float>(t + g * noise[n]);
      for (int c = 0; c < 3; ++c) mix.samples.push_back(mic0[n]);
    }
    masa::audio_io::write_wav(scene / "mixture.wav", mix);
    masa::audio_io::write_wav_mono(scene / "refs" / "target.image.16k.wav", 16000, target16);
    nlohmann::json truth = {
        {"format", 1}, {"preset", "test"}, {"seed", 1}, {"sample_rate", 48000}, {"duration_s", kSeconds},
        {"sources",
         {{{"id", "target"}, {"role", "target"}, {"class", "speech"}, {"azimuth", {{0.0, 30.0}, {3.0, 30.0}}}, {"activity", {{0.0, 3.0}}}},
          {{"id", "noise"}, {"role", "interferer"}, {"class", "noise"}, {"azimuth", {{0.0, -90.0}}}}}}};
    std::ofstream(scene / "truth.json") << truth.dump(2);
    write_set("EchoAligned", "true");
    write_set("EchoLying", "false");
  }
  void TearDown() override {
    if (std::getenv("MASA_TEST_KEEP") == nullptr) fs::remove_all(dir);
  }

  void write_set(const std::string& name, const std::string& declare) {
    std::ofstream(dir / (name + ".yaml")) << "name: " << name << "\n"
                                          << "description: test — mic 0 at 16 kHz, delayed 480 samples at 48 kHz\n"
                                          << "agents:\n"
                                          << "  - name: echo\n"
                                          << "    type: test_eval_echo\n"
                                          << "    params: {delay: 480, theta: 40.0, theta_after: 31.0, switch_at: 1.0, declare_latency: "
                                          << declare << "}\n"
                                          << "audio:\n"
                                          << "  - {from: input, to: echo.mics}\n"
                                          << "topics:\n"
                                          << "  /jackaudio_filtered: {latency: 0.0, depth: 1000}\n"
                                          << "  /theta: {latency: 0.0, depth: 1000}\n";
  }
  std::string set(const char* name) const { return (dir / (std::string(name) + ".yaml")).string(); }

  fs::path dir, scene;
  std::vector<float> target16, mic0;
};

}  // namespace

TEST_F(EvalCli, TrivialSetOnAShortScene) {
  const auto r = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned") + "," + set("EchoLying"), "--window", "last:1.5",
                           "--json", "--out", (dir / "out").string()});
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sets"].size(), 2u);
  const auto& a = j["sets"][0];
  EXPECT_EQ(a["set"], "EchoAligned");
  EXPECT_EQ(a["latency_samples_48k"].get<int>(), 480);
  EXPECT_EQ(a["latency_samples_16k"].get<int>(), 160);
  EXPECT_EQ(a["content_delay_samples_16k"].get<int>(), 160);
  // The stream ends with its last whole 1024-sample message, 32 samples short of the window's
  // end once shifted by the latency: the window is cut there (with a notice).
  const auto win = a["speech_window_s"];
  EXPECT_DOUBLE_EQ(win[0].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(win[1].get<double>(), (48128.0 - 160.0) / 16000.0);
  EXPECT_NE(r.err.find("EchoAligned: the enhanced stream ends 0.002 s before the window"), std::string::npos) << r.err;
  // Reference samples [24000, 47968) against enhanced samples shifted by the latency: the
  // enhanced stream is mic 0 decimated, i.e. target + white noise.
  std::vector<float> ref(target16.begin() + 24000, target16.begin() + 47968), deg;
  for (size_t m = 24000; m < 47968; ++m) deg.push_back(mic0[3 * m]);
  double es = 0, en = 0;
  for (size_t i = 0; i < ref.size(); ++i) es += double(ref[i]) * ref[i], en += double(deg[i] - ref[i]) * (deg[i] - ref[i]);
  const double snr = 10 * std::log10(es / en);
  EXPECT_NEAR(a["stoi"].get<double>(), masa::metrics::stoi(ref, deg, 16000), 1e-9);
  EXPECT_NEAR(a["estoi"].get<double>(), masa::metrics::estoi(ref, deg, 16000), 1e-9);
  EXPECT_NEAR(a["sdr_db"].get<double>(), masa::metrics::bss_eval_sdr(ref, deg).sdr_db, 1e-6);
  EXPECT_NEAR(a["si_sdr_db"].get<double>(), masa::metrics::si_sdr(ref, deg), 1e-6);
  EXPECT_NEAR(a["si_sdr_db"].get<double>(), snr, 0.2);
  EXPECT_NEAR(a["sdr_db"].get<double>(), snr, 0.3);
  EXPECT_FALSE(a["pesq"]["available"].get<bool>());
  // θ is 31° over the whole window (the switch at 1 s is before it): 1° from the truth.
  EXPECT_NEAR(a["doa"]["mean_abs_deg"].get<double>(), 1.0, 1e-5);
  EXPECT_NEAR(a["doa"]["median_abs_deg"].get<double>(), 1.0, 1e-5);
  EXPECT_DOUBLE_EQ(a["doa"]["within_5deg_share"].get<double>(), 1.0);
  // The same audio with no latency declared: scoring measures where the content is (within
  // one block of the declared latency), so it is scored aligned all the same.
  const auto& b = j["sets"][1];
  EXPECT_EQ(b["latency_samples_48k"].get<int>(), 0);
  EXPECT_EQ(b["content_delay_samples_16k"].get<int>(), 160);
  EXPECT_NEAR(b["si_sdr_db"].get<double>(), snr, 0.2);
  // Runs and tables are kept under --out.
  EXPECT_TRUE(fs::exists(dir / "out" / "runs" / "EchoAligned" / "topics" / "jackaudio_filtered.wav"));
  EXPECT_TRUE(fs::exists(dir / "out" / "table.md"));
  EXPECT_TRUE(fs::exists(dir / "out" / "table.json"));
}

TEST_F(EvalCli, ALongWindowIsScoredInSegmentsOfTheAlignedPair) {
  const auto r = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--window", "0:2.7", "--segment", "1",
                           "--json"});
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto a = nlohmann::json::parse(r.out)["sets"][0];
  // The content delay from the first segment alone is the same.
  EXPECT_EQ(a["content_delay_samples_16k"].get<int>(), 160);
  ASSERT_TRUE(a.contains("segments")) << a.dump();
  ASSERT_EQ(a["segments"].size(), 3u);
  double stoi = 0;
  size_t at = 0;
  const size_t n = 43200;
  for (size_t i = 0; i < 3; ++i) {
    const size_t len = n / 3;
    std::vector<float> ref(target16.begin() + at, target16.begin() + at + len), deg;
    for (size_t m = at; m < at + len; ++m) deg.push_back(mic0[3 * m]);
    EXPECT_NEAR(a["segments"][i]["stoi"].get<double>(), masa::metrics::stoi(ref, deg, 16000), 1e-9) << i;
    EXPECT_NEAR(a["segments"][i]["si_sdr_db"].get<double>(), masa::metrics::si_sdr(ref, deg), 1e-6) << i;
    stoi += a["segments"][i]["stoi"].get<double>() / 3;
    at += len;
  }
  EXPECT_NEAR(a["stoi"].get<double>(), stoi, 1e-12);
  EXPECT_NE(r.err.find("notice: EchoAligned: scored in 3 segments of 0.900 s"), std::string::npos) << r.err;
}

TEST_F(EvalCli, MarkdownTableAndWholeScanWindow) {
  const auto r = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--window", "all"});
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("| set | avg DOA error (°) | STOI | PESQ | SDR (dB) | ESTOI | SI-SDR (dB) |"), std::string::npos) << r.out;
  // θ = 40° (10° off) from the first message at 1024/48000 s until the one published at
  // 49152/48000 s, then 31° (1° off): the time-weighted mean over the covered span.
  const double t_first = 1024.0 / 48000, t_switch = 49152.0 / 48000;
  const double mean = (10.0 * (t_switch - t_first) + 1.0 * (kSeconds - t_switch)) / (kSeconds - t_first);
  char want[64];
  std::snprintf(want, sizeof want, "| EchoAligned | %.2f |", mean);
  EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  EXPECT_NE(r.out.find("PESQ n/a: disabled (MASA_PESQ=off)"), std::string::npos) << r.out;
}

TEST_F(EvalCli, BadInputsAreNamed) {
  auto joined = [](const masa::test::CliResult& x) { return x.out + x.err; };
  // No scene at all: usage.
  EXPECT_EQ(run_masa({"eval", "--sets", set("EchoAligned")}).rc, 2);
  // A bad window.
  auto w = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--window", "lately"});
  EXPECT_EQ(w.rc, 1);
  EXPECT_NE(joined(w).find("--window lately: expected all, last:SECONDS, first:SECONDS or FROM:TO"), std::string::npos) << joined(w);
  // A scene without truth.json.
  fs::remove(scene / "truth.json");
  auto t = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned")});
  EXPECT_EQ(t.rc, 1);
  EXPECT_NE(joined(t).find((scene / "truth.json").string() + ": cannot read"), std::string::npos) << joined(t);
  // A truth without a target.
  std::ofstream(scene / "truth.json") << R"({"format": 1, "sources": [{"id": "x", "role": "interferer", "azimuth": [[0, 0]]}]})";
  auto n = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned")});
  EXPECT_EQ(n.rc, 1);
  EXPECT_NE(joined(n).find("no source has \"role\": \"target\""), std::string::npos) << joined(n);
  // A directory that is not there.
  auto d = run_masa({"eval", "--scene", (dir / "missing").string(), "--sets", set("EchoAligned")});
  EXPECT_EQ(d.rc, 1);
  EXPECT_NE(joined(d).find((dir / "missing").string() + ": not a scene directory"), std::string::npos) << joined(d);
}

TEST_F(EvalCli, SetOverridesReachEverySetWithThatAgent) {
  // θ after 1 s: 35° instead of 31° (truth 30°), in both sets.
  const auto r = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned") + "," + set("EchoLying"), "--window",
                           "last:1.5", "--json", "--set", "echo.theta_after=35"});
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& s : j["sets"]) EXPECT_NEAR(s["doa"]["mean_abs_deg"].get<double>(), 5.0, 1e-5) << s["set"];
  // An override no set can take is named with the sets.
  const auto bad = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--set", "demucs.model=x.safetensors"});
  EXPECT_EQ(bad.rc, 1);
  EXPECT_NE(bad.err.find("--set demucs.model=x.safetensors: none of the sets (EchoAligned) has an agent named 'demucs'"),
            std::string::npos)
      << bad.err;
  const auto unparsed = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--set", "echo"});
  EXPECT_EQ(unparsed.rc, 1);
  EXPECT_NE(unparsed.err.find("echo"), std::string::npos) << unparsed.err;
}

TEST_F(EvalCli, PresetWithoutTheSimulatorSaysSo) {
  const auto& cmds = masa::cli::commands();
  if (std::any_of(cmds.begin(), cmds.end(), [](const auto& c) { return c.name == "sim"; }))
    GTEST_SKIP() << "this build has `masa sim`; --preset would simulate a whole scene";
  const auto r = run_masa({"eval", "--preset", "paper", "--sets", set("EchoAligned")});
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE((r.out + r.err).find("--preset paper: this build has no `masa sim` (libs/sim)"), std::string::npos) << r.out << r.err;
  // --scene and --preset exclude each other (usage).
  EXPECT_EQ(run_masa({"eval", "--preset", "paper", "--scene", scene.string()}).rc, 2);
}

TEST(EvalLatency, SumsTheAudioPathOnlyAsInLinear) {
  // Linear's shape: soundloc → /theta_est → optimizer → /theta → beamformphase → /jackaudio →
  // demucs → /jackaudio_filtered. Only beamformphase and demucs carry the audio.
  const nlohmann::json manifest = {
      {"set",
       {{"name", "Linear"},
        {"agents",
         {{{"name", "soundloc"}, {"latency_samples", 1024}},
          {{"name", "doaoptimizer_dummy"}, {"latency_samples", 0}},
          {{"name", "beamformphase"}, {"latency_samples", 2048}},
          {{"name", "demucs"}, {"latency_samples", 8192}}}},
        {"topics",
         {{{"name", "/theta_est"}, {"type", "soundloc/msg/DOA"}, {"publishers", {"soundloc"}}, {"subscribers", {"doaoptimizer_dummy"}}},
          {{"name", "/theta"}, {"type", "std_msgs/msg/Float32"}, {"publishers", {"doaoptimizer_dummy"}}, {"subscribers", {"beamformphase"}}},
          {{"name", "/jackaudio"}, {"type", "jack_msgs/msg/JackAudio"}, {"publishers", {"beamformphase"}}, {"subscribers", {"demucs"}}},
          {{"name", "/jackaudio_filtered"}, {"type", "jack_msgs/msg/JackAudio"}, {"publishers", {"demucs"}}, {"subscribers", {"onlinesqa"}}}}}}}};
  EXPECT_EQ(masa::evaluation::audio_path_latency(manifest, {}), 2048 + 8192);
}

TEST(EvalLatency, FollowsAudioEdgesOfTheSetFile) {
  const fs::path dir = fs::temp_directory_path() / ("masa-eval-latency-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "chain.yaml") << "name: chain\nagents:\n  - name: a\n    type: test_passthrough\n  - name: b\n    type: test_eval_echo\n"
                                       "audio:\n  - {from: input, to: a.in}\n  - {from: a.out, to: b.mics}\n";
  const nlohmann::json manifest = {
      {"set",
       {{"name", "chain"},
        {"agents", {{{"name", "a"}, {"latency_samples", 300}}, {{"name", "b"}, {"latency_samples", 600}}, {{"name", "c"}, {"latency_samples", 5000}}}},
        {"topics", {{{"name", "/jackaudio_filtered"}, {"type", "jack_msgs/msg/JackAudio"}, {"publishers", {"b"}}, {"subscribers", nlohmann::json::array()}}}}}}};
  EXPECT_EQ(masa::evaluation::audio_path_latency(manifest, dir / "chain.yaml"), 900);  // c is not on the path
  EXPECT_EQ(masa::evaluation::audio_path_latency(manifest, {}), 600);                  // without the set file: b alone
  fs::remove_all(dir);
}

// Data loss: --out is written beside and renamed at the end, so a failed eval leaves an existing
// --out as it was; an --out holding the scene (or a run's input) is refused before anything is
// deleted.
TEST_F(EvalCli, AFailedEvalOrAnOutHoldingTheInputDeletesNothing) {
  auto joined = [](const masa::test::CliResult& x) { return x.out + x.err; };
  const fs::path out = dir / "out";
  ASSERT_EQ(run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--out", out.string()}).rc, 0);
  ASSERT_TRUE(fs::exists(out / "table.md"));
  // A failing eval (a set that does not exist) with --overwrite: the old results stay.
  const auto f = run_masa({"eval", "--scene", scene.string(), "--sets", (dir / "NoSuchSet.yaml").string(), "--out", out.string(),
                           "--overwrite"});
  EXPECT_EQ(f.rc, 1) << joined(f);
  EXPECT_TRUE(fs::exists(out / "table.md"));
  EXPECT_TRUE(fs::exists(out / "runs" / "EchoAligned" / "manifest.json"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".out.partial-"), std::string::npos) << "left behind: " << e.path();
  // --out equal to the scene, or above it: refused, the scene intact.
  for (const fs::path& o : {scene, dir}) {
    const auto r = run_masa({"eval", "--scene", scene.string(), "--sets", set("EchoAligned"), "--out", o.string(), "--overwrite"});
    EXPECT_EQ(r.rc, 1) << joined(r);
    EXPECT_NE(joined(r).find("contains the scene"), std::string::npos) << joined(r);
    EXPECT_TRUE(fs::exists(scene / "mixture.wav"));
    EXPECT_TRUE(fs::exists(scene / "truth.json"));
    EXPECT_TRUE(fs::exists(scene / "refs" / "target.image.16k.wav"));
  }
  // masa run with its input inside --out: refused, the input kept.
  const auto r = run_masa({"run", set("EchoAligned"), "--input", (scene / "mixture.wav").string(), "--out", scene.string(),
                           "--overwrite"});
  EXPECT_EQ(r.rc, 1) << joined(r);
  EXPECT_NE(joined(r).find("contains the input"), std::string::npos) << joined(r);
  EXPECT_TRUE(fs::exists(scene / "mixture.wav"));
}
