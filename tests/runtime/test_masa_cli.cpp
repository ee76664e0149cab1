// `masa run` end to end through the real binary: outputs, manifest, and every bad input of the
// spine issue — each with its message, a non-zero exit, and nothing half-written.
#include <gtest/gtest.h>
#include <chrono>
#include <thread>
#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "masa/audio_io/wav_file.hpp"

namespace fs = std::filesystem;
using masa::audio_io::AudioData;

extern char** environ;

namespace {

struct Result {
  int code;
  std::string output;  // stdout and stderr together
};

Result masa_cmd(const std::string& args) {
  const std::string cmd = std::string(MASA_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

class MasaRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("masa_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path wav(const std::string& name, int rate, int channels, double seconds, float value = 0.1f) {
    AudioData a;
    a.sample_rate = rate;
    a.channels = channels;
    a.samples.resize(static_cast<size_t>(rate * seconds) * static_cast<size_t>(channels));
    for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = value * std::sin(0.01f * static_cast<float>(i));
    masa::audio_io::write_wav(dir_ / name, a);
    return dir_ / name;
  }

  // After a failure: no result directory and no temporary leftovers beside it.
  void expect_nothing_written() {
    EXPECT_FALSE(fs::exists(dir_ / "out"));
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_EQ(e.path().filename().string().find(".out.partial"), std::string::npos) << e.path();
    }
  }

  std::string run_args(const fs::path& input, const std::string& extra = "", const std::string& set = "Levels") {
    return "run " + set + " --input " + input.string() + " --out " + (dir_ / "out").string() + " " + extra;
  }

  fs::path dir_;
};

}  // namespace

TEST_F(MasaRun, WritesAudioTopicsAndManifest) {
  const auto in = wav("mix.wav", 48000, 3, 2.0);
  const Result r = masa_cmd(run_args(in, "--set level_meter.interval=0.25"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "out/audio") );
  std::ifstream lines(dir_ / "out/topics/masa_levels.jsonl");
  int n = 0;
  std::string line;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["msg"]["rms_db"].size(), 3u);
    ++n;
  }
  EXPECT_EQ(n, 7);  // 0.25, 0.5 … 1.75 s fall inside 2 s (the block that starts at 2.0 s never runs)
  const auto m = nlohmann::json::parse(std::ifstream(dir_ / "out/manifest.json"));
  EXPECT_EQ(m["set"]["name"], "Levels");
  EXPECT_EQ(m["set"]["agents"][0]["params"]["interval"], "0.25");
  EXPECT_EQ(m["input"]["channels"], 3);
  EXPECT_EQ(m["input"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(m["statistics"]["level_meter"]["process_calls"], 94);  // ⌈96000 / 1024⌉
  EXPECT_GT(m["real_time_factor"].get<double>(), 0.0);
  EXPECT_FALSE(m["git_hash"].get<std::string>().empty());
}

// A set that publishes no /theta for a whole scene is a defect: four talkers, none in front
// of the array, so soundloc's DOAs never pass the optimizer's intake; DOACorrection still
// steers from the first block, at the set's waiting steering, and says how long it waited.
TEST_F(MasaRun, DoaCorrectionSteersFromTheStartWhenNoTalkerIsInFront) {
  std::ofstream(dir_ / "four.yaml") << R"({"description": "four talkers, none in front", "seed": 4, "duration_s": 8,
 "array": "aira3", "array_position": [2.5, 2.2, 1.2], "room": {"size": [5.2, 4.3, 2.8], "rt60": 0.3},
 "noise": {"sensor_snr_db": 40},
 "sources": [{"id": "target", "role": "target", "class": "speech", "voice": "ru", "azimuth": 100, "distance": 1.2},
             {"id": "t2", "role": "interferer", "class": "speech", "voice": "ru", "azimuth": 160, "distance": 1.3},
             {"id": "t3", "role": "interferer", "class": "speech", "voice": "ru", "azimuth": -100, "distance": 1.1},
             {"id": "t4", "role": "interferer", "class": "speech", "voice": "ru", "azimuth": -150, "distance": 1.4}]})";
  const Result sim = masa_cmd("sim --spec " + (dir_ / "four.yaml").string() + " --out " + (dir_ / "scene").string() + " -q");
  ASSERT_EQ(sim.code, 0) << sim.output;
  const Result r = masa_cmd(run_args(dir_ / "scene/mixture.wav", "--set soundloc.max_sources=4", "DOACorrection"));
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream lines(dir_ / "out/topics/theta.jsonl");
  std::vector<std::pair<double, double>> theta;
  std::string line;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    theta.emplace_back(j["t"].get<double>(), j["msg"]["data"].get<double>());
  }
  ASSERT_GE(theta.size(), 5u) << "no /theta for an 8-s scene";
  EXPECT_LT(theta.front().first, 0.05);  // the first block
  for (const auto& [t, v] : theta) EXPECT_DOUBLE_EQ(v, 15.0) << "at " << t;  // nothing in front: it waits
  const auto m = nlohmann::json::parse(std::ifstream(dir_ / "out/manifest.json"));
  EXPECT_GE(m["statistics"]["doaoptimizer"]["counters"]["waiting_periods"].get<int>(), 4) << m["statistics"]["doaoptimizer"].dump();
}

TEST_F(MasaRun, MissingInput) {
  const Result r = masa_cmd(run_args(dir_ / "nope.wav"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nope.wav: no such file"), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, UnreadableInput) {
  std::ofstream(dir_ / "text.wav") << "this is not audio";
  const Result r = masa_cmd(run_args(dir_ / "text.wav"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("text.wav: cannot read as audio"), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, EmptyInput) {
  masa::audio_io::WavWriter(dir_ / "empty.wav", 48000, 3).close();
  const Result r = masa_cmd(run_args(dir_ / "empty.wav"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("empty.wav: contains no audio frames"), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, WrongChannelCountForTheArray) {
  std::ofstream(dir_ / "three.yaml") << "name: ThreeMics\narray: aira3\nagents: [level_meter]\naudio: [{from: input, to: level_meter.in}]\n";
  const Result r = masa_cmd(run_args(wav("stereo.wav", 48000, 2, 1.0), "", (dir_ / "three.yaml").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("the input has 2 channels but array 'aira3' has 3 mics"), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, OtherSampleRateIsResampledWithANotice) {
  const Result r = masa_cmd(run_args(wav("cd.wav", 44100, 3, 1.0)));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("cd.wav: sample rate 44100 Hz, resampling to 48000 Hz"), std::string::npos) << r.output;
  const auto m = nlohmann::json::parse(std::ifstream(dir_ / "out/manifest.json"));
  EXPECT_EQ(m["input"]["frames"], 48000);
}

TEST_F(MasaRun, NonFiniteSampleIsReportedWithItsPosition) {
  AudioData a;
  a.sample_rate = 48000;
  a.channels = 3;
  a.samples.assign(48000 * 3, 0.0f);
  a.samples[24000 * 3 + 2] = std::numeric_limits<float>::quiet_NaN();
  masa::audio_io::write_wav(dir_ / "nan.wav", a);
  const Result r = masa_cmd(run_args(dir_ / "nan.wav"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("nan.wav: sample 24000 (t = 0.500000 s) of channel 2 is NaN"), std::string::npos) << r.output;
  expect_nothing_written();
}

// Finite but absurd samples (1e19) turned every output into NaN with exit 0.
TEST_F(MasaRun, AbsurdSampleValuesAreRefused) {
  AudioData a;
  a.sample_rate = 48000;
  a.channels = 3;
  a.samples.assign(48000 * 3, 0.01f);
  a.samples[1000 * 3 + 1] = 1e19f;
  masa::audio_io::write_wav(dir_ / "huge.wav", a);
  const Result r = masa_cmd(run_args(dir_ / "huge.wav"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("huge.wav: sample 1000 of channel 1 is "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("must lie within ±1000"), std::string::npos) << r.output;
  expect_nothing_written();
}

// A FIFO as --input blocked forever.
TEST_F(MasaRun, AFifoInputIsRefusedNotWaitedOn) {
  const fs::path fifo = dir_ / "pipe.wav";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Result r = masa_cmd(run_args(fifo));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("pipe.wav: not a regular file"), std::string::npos) << r.output;
  expect_nothing_written();
}

// SIGTERM or SIGINT during a run left its 15-19 MB temporary directory behind.
TEST_F(MasaRun, AnInterruptedRunLeavesNoTemporaryDirectory) {
  const fs::path input = wav("long.wav", 48000, 3, 240.0);
  for (int sig : {SIGTERM, SIGINT}) {
    const std::string out = (dir_ / "out").string();
    std::vector<std::string> args = {MASA_BINARY, "run", "SoundLoc", "--input", input.string(), "--out", out};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, MASA_BINARY, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    // Wait (with a deadline) until the run has made its temporary directory, then stop it.
    auto partial = [&] {
      for (const auto& e : fs::directory_iterator(dir_))
        if (e.path().filename().string().rfind(".out.partial-", 0) == 0) return true;
      return false;
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!partial() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(partial()) << "the run never made its temporary directory";
    ASSERT_EQ(::kill(pid, sig), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
    EXPECT_FALSE(partial()) << "signal " << sig << " left the temporary directory";
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
}

TEST_F(MasaRun, UnknownSet) {
  const Result r = masa_cmd(run_args(wav("mix.wav", 48000, 3, 1.0), "", "NoSuchSet"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("unknown set 'NoSuchSet'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("known sets: "), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, UnknownAgent) {
  std::ofstream(dir_ / "bad.yaml") << "agents: [{name: x, type: nosuchagent}]\n";
  const Result r = masa_cmd(run_args(wav("mix.wav", 48000, 3, 1.0), "", (dir_ / "bad.yaml").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("unknown agent type 'nosuchagent'; known agents: "), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, UnknownParameter) {
  const Result r = masa_cmd(run_args(wav("mix.wav", 48000, 3, 1.0), "--set level_meter.speed=3"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("agent 'level_meter' (level_meter) has no parameter 'speed'; its parameters: interval"), std::string::npos)
      << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, OutOfRangeParameter) {
  const Result r = masa_cmd(run_args(wav("mix.wav", 48000, 3, 1.0), "--set level_meter.interval=0"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("level_meter.interval: expected a number in [0.01, 60] (s), got '0'"), std::string::npos) << r.output;
  expect_nothing_written();
}

TEST_F(MasaRun, ExistingResultIsKeptUnlessOverwrite) {
  const auto in = wav("mix.wav", 48000, 3, 1.0);
  fs::create_directories(dir_ / "out");
  std::ofstream(dir_ / "out/keep.txt") << "earlier result";
  Result r = masa_cmd(run_args(in));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("already exists; choose another --out or pass --overwrite"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "out/keep.txt"));
  r = masa_cmd(run_args(in, "--overwrite"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out/keep.txt"));
  EXPECT_TRUE(fs::exists(dir_ / "out/manifest.json"));
}

TEST_F(MasaRun, UsageErrorsExitWithTwo) {
  EXPECT_EQ(masa_cmd("run Levels").code, 2);
  EXPECT_EQ(masa_cmd("nosuchcommand").code, 2);
  EXPECT_EQ(masa_cmd("run --help").code, 0);
}

TEST(MasaAgents, DocsAreGeneratedFromTheDeclarations) {
  const Result r = masa_cmd("agents --markdown");
  ASSERT_EQ(r.code, 0);
  std::ifstream in(fs::path(MASA_SOURCE_DIR) / "docs/agents.md");
  std::stringstream doc;
  doc << in.rdbuf();
  EXPECT_EQ(doc.str(), r.output) << "docs/agents.md is stale: run `build/apps/masa/masa agents --markdown > docs/agents.md`";
}

// Many recordings: a folder, two at a time, one result directory each, a failure reported in the
// summary (exit 1) without stopping the others; a list with relative entries and comments; a
// rerun that skips what is complete; and refusals before anything runs.
TEST_F(MasaRun, ManyRecordingsFromAFolderRunSideBySideWithASummary) {
  fs::create_directories(dir_ / "in");
  for (const char* n : {"one.wav", "two.wav"}) fs::rename(wav(n, 48000, 3, 1.0), dir_ / "in" / n);
  std::ofstream(dir_ / "in/broken.wav") << "not audio";
  std::ofstream(dir_ / "in/notes.txt") << "not a recording";
  const Result r = masa_cmd("run Levels --input-dir " + (dir_ / "in").string() + " --out " + (dir_ / "out").string() + " -j 2");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("2 ok, 1 failed, 0 skipped"), std::string::npos) << r.output;
  const auto s = nlohmann::json::parse(std::ifstream(dir_ / "out/summary.json"));
  ASSERT_EQ(s["recordings"].size(), 3u);  // notes.txt is not a recording
  std::map<std::string, std::string> status;
  for (const auto& row : s["recordings"]) status[fs::path(row["input"].get<std::string>()).filename().string()] = row["status"];
  EXPECT_EQ(status["one.wav"], "ok");
  EXPECT_EQ(status["two.wav"], "ok");
  EXPECT_EQ(status["broken.wav"], "failed");
  EXPECT_TRUE(fs::exists(dir_ / "out/one/manifest.json"));
  EXPECT_TRUE(fs::exists(dir_ / "out/two/manifest.json"));
  EXPECT_FALSE(fs::exists(dir_ / "out/broken"));
  std::ifstream md(dir_ / "out/summary.md");
  const std::string table((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(table.find("| broken.wav | failed |"), std::string::npos) << table;
  EXPECT_NE(table.find("cannot read as audio"), std::string::npos) << table;
}

TEST_F(MasaRun, AnInputListIsReadFromItsFolderAndARerunSkipsWhatIsDone) {
  fs::create_directories(dir_ / "lists/audio");
  fs::rename(wav("a.wav", 48000, 3, 1.0), dir_ / "lists/audio/a.wav");
  std::ofstream(dir_ / "lists/set.txt") << "# field recordings\n\naudio/a.wav\n";
  const std::string cmd = "run Levels --input-list " + (dir_ / "lists/set.txt").string() + " --out " + (dir_ / "out").string();
  Result r = masa_cmd(cmd);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "out/a/manifest.json"));
  r = masa_cmd(cmd + " --skip-existing");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("0 ok, 0 failed, 1 skipped"), std::string::npos) << r.output;
  r = masa_cmd(cmd);  // neither skipped nor overwritten: that recording fails, the result stays
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("already exists"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "out/a/manifest.json"));
}

TEST_F(MasaRun, ManyRecordingsAreRefusedBeforeAnythingRuns) {
  fs::create_directories(dir_ / "in");
  fs::rename(wav("x.wav", 48000, 3, 0.5), dir_ / "in/x.wav");
  fs::rename(wav("x2.wav", 48000, 3, 0.5), dir_ / "in/x.flac");  // same stem, other extension
  Result r = masa_cmd("run Levels --input-dir " + (dir_ / "in").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("would share the result directory"), std::string::npos) << r.output;
  expect_nothing_written();
  std::ofstream(dir_ / "list.txt") << "missing.wav\n";
  r = masa_cmd("run Levels --input-list " + (dir_ / "list.txt").string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("list.txt:1: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("missing.wav: no such file"), std::string::npos) << r.output;
  expect_nothing_written();
  // One input source, not two, and not none.
  EXPECT_EQ(masa_cmd("run Levels --input x.wav --input-dir " + (dir_ / "in").string() + " --out o").code, 2);
  EXPECT_EQ(masa_cmd("run Levels --out o").code, 2);
}
