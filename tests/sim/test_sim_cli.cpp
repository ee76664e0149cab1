// The scene presets and `masa sim`: every preset parses and holds what the issue asks for,
// GCC-PHAT on the `anechoic` preset's geometry matches it, bad specs give clear errors, and
// the command writes identical scene directories for the same seed.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "masa/audio_io/wav_file.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/scenes/sim_scene.hpp"
#include "masa/sim/scene.hpp"
#include "sim_test_support.hpp"

namespace masa::sim {
namespace {

namespace fs = std::filesystem;
using testing::channel;
using testing::gcc_phat_delay;

const fs::path kData = MASA_SOURCE_DIR;

SceneSpec preset(const std::string& name) { return scenes::load_scene_spec(name, kData); }

TEST(Presets, AllParseAndValidate) {
  const auto names = scenes::available_scenes(kData);
  for (const char* want : {"paper", "anechoic", "moving", "four", "noisy", "siren", "dogbark", "random"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const auto& n : names) {
    SceneSpec s;
    ASSERT_NO_THROW(s = preset(n)) << n;
    EXPECT_NO_THROW(validate_scene(s)) << n;
    EXPECT_EQ(s.sample_rate, 48000);
    EXPECT_EQ(s.array.name, "aira3");
  }
}

const SourceSpec* find(const SceneSpec& s, const std::string& id) {
  for (const auto& src : s.sources)
    if (src.id == id) return &src;
  return nullptr;
}

TEST(Presets, PaperIsThePapersRecording) {
  const SceneSpec s = preset("paper");
  EXPECT_DOUBLE_EQ(s.duration_s, 30.0);
  EXPECT_EQ(s.repeat, 4);
  ASSERT_TRUE(s.room.rt60.has_value());
  EXPECT_DOUBLE_EQ(*s.room.rt60, 0.25);
  const SourceSpec* t = find(s, "target");
  const SourceSpec* i = find(s, "interferer");
  const SourceSpec* h = find(s, "horn");
  ASSERT_TRUE(t && i && h);
  EXPECT_EQ(t->role, "target");
  EXPECT_EQ(t->azimuth[0].deg, 0.0);
  EXPECT_EQ(i->azimuth[0].deg, 90.0);
  for (const auto* src : {t, i, h}) {
    EXPECT_GE(src->distance, 1.0);
    EXPECT_LE(src->distance, 1.5);
  }
  EXPECT_EQ(t->voice, "ru");
  EXPECT_EQ(i->voice, "ru");
  EXPECT_EQ(h->cls, "car_horn");
  EXPECT_NE(h->azimuth[0].deg, 0.0);
  EXPECT_NE(h->azimuth[0].deg, 90.0);
}

TEST(Presets, OthersHoldTheirScenes) {
  const SceneSpec m = preset("moving");
  ASSERT_TRUE(is_moving(m.sources[0].azimuth));
  EXPECT_DOUBLE_EQ(m.sources[0].azimuth.back().deg - m.sources[0].azimuth.front().deg, 60.0);
  EXPECT_DOUBLE_EQ(m.sources[0].azimuth.back().t - m.sources[0].azimuth.front().t, 20.0);
  EXPECT_FALSE(is_moving(m.sources[1].azimuth));
  EXPECT_EQ(preset("four").sources.size(), 4u);
  const SceneSpec n = preset("noisy");
  EXPECT_EQ(n.diffuse.type, "pink");
  EXPECT_DOUBLE_EQ(n.diffuse.snr_db, 10.0);
  EXPECT_DOUBLE_EQ(*n.room.rt60, 0.5);
  EXPECT_TRUE(preset("anechoic").room.anechoic);
  EXPECT_TRUE(find(preset("siren"), "siren") && find(preset("siren"), "siren")->cls == "siren");
  EXPECT_TRUE(find(preset("dogbark"), "dog") && find(preset("dogbark"), "dog")->cls == "dog_bark");
  const SceneSpec h = preset("horncapture");
  ASSERT_TRUE(find(h, "horn") && find(h, "horn")->honk_s);
  EXPECT_EQ(*find(h, "horn")->honk_s, (std::pair{1.0, 4.0}));
  EXPECT_DOUBLE_EQ(find(h, "horn")->level_db, 6.0);
  // Evaluation presets use the held-out voice only.
  for (const char* p : {"paper", "anechoic", "moving", "four", "noisy", "siren", "dogbark", "horncapture"})
    for (const auto& src : preset(p).sources)
      if (src.cls == "speech") {
        EXPECT_EQ(src.voice, "ru") << p;
      }
}

TEST(Presets, RandomFollowsSeedAndVoices) {
  const SceneSpec a = scenes::load_scene_spec("random", kData, {.seed = 4, .voices = {}});
  const SceneSpec b = scenes::load_scene_spec("random", kData, {.seed = 4, .voices = {}});
  const SceneSpec c = scenes::load_scene_spec("random", kData, {.seed = 5, .voices = {}});
  EXPECT_EQ(a.room.size, b.room.size);
  EXPECT_NE(a.room.size, c.room.size);
  for (uint64_t seed = 1; seed < 40; ++seed) {
    for (const auto& src : scenes::load_scene_spec("random", kData, {.seed = seed, .voices = {"it", "es"}}).sources)
      if (src.cls == "speech") {
        EXPECT_TRUE(src.voice == "it" || src.voice == "es");
      }
    for (const auto& src : scenes::load_scene_spec("random", kData, {.seed = seed, .voices = {}}).sources)
      if (src.cls == "speech") {
        EXPECT_NE(src.voice, "ru");
      }
  }
}

TEST(Presets, AnechoicGeometryGivesExactTdoas) {
  // The anechoic preset's geometry, one source at a time, with white noise for the signal.
  const SceneSpec p = preset("anechoic");
  constexpr int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (const auto& src : p.sources) {
    SceneSpec s = p;
    s.duration_s = 1.0;
    s.sensor_snr_db.reset();
    s.sources = {src};
    s.sources[0].cls = "white_noise";
    const RenderedScene r = render_scene(s, {});
    const Vec3 pos = source_position(s, s.sources[0], 0.0);
    for (const auto& pr : pairs) {
      const double expected = (norm(pos - r.mic_positions[static_cast<size_t>(pr[1])]) -
                               norm(pos - r.mic_positions[static_cast<size_t>(pr[0])])) /
                              s.array.speed_of_sound * 48000.0;
      EXPECT_NEAR(gcc_phat_delay(channel(r, pr[0]), channel(r, pr[1]), 8), expected, 0.25)
          << src.id << " pair " << pr[0] << "-" << pr[1];
    }
  }
}

const char* kBase = R"(
seed: 3
duration_s: 2
array: aira3
array_position: [2.0, 2.0, 1.2]
room: {size: [5, 4, 3], rt60: 0.3}
sources:
)";

void expect_spec_error(const std::string& sources, const std::vector<std::string>& parts,
                       const std::string& base = kBase) {
  try {
    scenes::parse_scene_spec(base + sources, "bad.yaml", kData);
    ADD_FAILURE() << "expected an error for:\n" << sources;
  } catch (const rt::ConfigError& e) {
    for (const auto& part : parts) EXPECT_THAT_TEXT(e.what(), part);
  }
}

TEST(SpecErrors, AreClearAndNameTheField) {
  expect_spec_error("  - {id: t, class: speech, voice: ru, azimuth: 0, distance: 3.5}\n",
                    {"bad.yaml", "sources[0] 't'", "outside the room 5 x 4 x 3 m"});
  expect_spec_error("  - {id: t, class: speech, voice: de, azimuth: 0, distance: 1}\n",
                    {"unknown voice 'de'", "en, es, fr, it, ru"});
  expect_spec_error("  - {id: t, class: speech, azimuth: 0, distance: 1}\n",
                    {"bad.yaml:", "sources[0].voice", "missing"});
  expect_spec_error("  - {id: t, class: tuba, azimuth: 0, distance: 1}\n", {"unknown class 'tuba'"});
  expect_spec_error("  - {id: t, class: siren, honk_s: [1, 2], azimuth: 0, distance: 1}\n",
                    {"sources[0] 't'", "honk_s: only a car_horn has honks"});
  expect_spec_error("  - {id: t, class: car_horn, honk_s: [1, 90], azimuth: 0, distance: 1}\n",
                    {"honk_s: expected [min, max] seconds"});
  expect_spec_error("  - {id: t, class: car_horn, honk_s: [4, 1], azimuth: 0, distance: 1}\n",
                    {"sources[0].honk_s", "min <= max"});
  expect_spec_error("  - {id: t, class: speech, voice: ru, azimth: 0, distance: 1}\n", {"azimth", "unknown field"});
  expect_spec_error("  - {id: t, class: speech, voice: ru, azimuth: left, distance: 1}\n",
                    {"sources[0].azimuth", "expected a number"});
  const std::string small = R"(
duration_s: 2
array: aira3
array_position: [1.5, 1.5, 1.2]
room: {size: [3, 3, 2.5], rt60: 0.05}
sources:
)";
  expect_spec_error("  - {id: t, class: speech, voice: ru, azimuth: 0, distance: 1}\n",
                    {"room.rt60", "unreachable", "shortest"}, small);
  const std::string wall = R"(
duration_s: 2
array: aira3
array_position: [0.1, 2.0, 1.2]
room: {size: [5, 4, 3], rt60: 0.3}
sources:
)";
  expect_spec_error("  - {id: t, class: speech, voice: ru, azimuth: 0, distance: 1}\n",
                    {"array: mic 2", "outside the room"}, wall);
  expect_spec_error(
      "  - {id: t, class: speech, voice: ru, azimuth: 0, distance: 1}\n", {"array", "unknown array 'nosuch'"},
      "array: nosuch\nduration_s: 2\narray_position: [2, 2, 1]\nroom: {size: [5, 4, 3], rt60: 0.3}\nsources:\n");
  try {
    scenes::load_scene_spec("nosuch", kData);
    ADD_FAILURE();
  } catch (const rt::ConfigError& e) {
    EXPECT_THAT_TEXT(e.what(), "unknown scene 'nosuch'");
    EXPECT_THAT_TEXT(e.what(), "paper");
  }
}

// ---- the command ----

struct CommandResult {
  int rc = -1;
  std::string out;
};

CommandResult run(const std::string& args) {
  CommandResult r;
  const std::string cmd = std::string(MASA_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p) != nullptr) r.out += buf.data();
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

class SimCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("masa_sim_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    spec_ = dir_ / "small.yaml";
    std::ofstream(spec_) << R"(
seed: 5
duration_s: 4
repeat: 2
array: aira3
array_position: [2.3, 1.9, 1.3]
room: {size: [5, 4, 3], rt60: 0.3}
noise: {diffuse: {type: pink, snr_db: 25}, sensor_snr_db: 45}
sources:
  - {id: target, role: target, class: speech, voice: ru, azimuth: 0, distance: 1.2}
  - {id: mover, class: speech, voice: ru, azimuth: [[0, 100], [4, 140]], distance: 1.3}
  - {id: horn, class: car_horn, azimuth: -120, distance: 1.4, level_db: -12}
)";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, spec_;
};

TEST_F(SimCommand, SameSeedGivesIdenticalFiles) {
  const CommandResult a = run("sim --spec " + spec_.string() + " --out " + (dir_ / "a").string() + " -q");
  ASSERT_EQ(a.rc, 0) << a.out;
  const CommandResult b = run("sim --spec " + spec_.string() + " --out " + (dir_ / "b").string() + " -q");
  ASSERT_EQ(b.rc, 0) << b.out;
  const CommandResult c = run("sim --spec " + spec_.string() + " --out " + (dir_ / "c").string() + " -q --seed 6");
  ASSERT_EQ(c.rc, 0) << c.out;
  std::vector<std::string> files{"mixture.wav", "truth.json"};
  for (const char* id : {"target", "mover", "horn"})
    for (const char* kind : {".dry.48k.wav", ".dry.16k.wav", ".image.48k.wav", ".image.16k.wav"})
      files.push_back(std::string("refs/") + id + kind);
  for (const auto& f : files) {
    ASSERT_TRUE(fs::exists(dir_ / "a" / f)) << f;
    EXPECT_EQ(bytes(dir_ / "a" / f), bytes(dir_ / "b" / f)) << f;
  }
  EXPECT_NE(bytes(dir_ / "a" / "mixture.wav"), bytes(dir_ / "c" / "mixture.wav"));
  // Leaves nothing else behind.
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) entries += e.path().filename().string().rfind(".", 0) == 0;
  EXPECT_EQ(entries, 0u);
}

TEST_F(SimCommand, WritesTheSceneFormat) {
  const CommandResult a = run("sim --spec " + spec_.string() + " --out " + (dir_ / "s").string() + " -q --json");
  ASSERT_EQ(a.rc, 0) << a.out;
  const auto mix = audio_io::read_audio(dir_ / "s" / "mixture.wav");
  EXPECT_EQ(mix.sample_rate, 48000);
  EXPECT_EQ(mix.channels, 3);
  EXPECT_EQ(mix.frames(), 8 * 48000);
  const auto img = audio_io::read_audio(dir_ / "s" / "refs" / "target.image.16k.wav");
  EXPECT_EQ(img.sample_rate, 16000);
  EXPECT_EQ(img.frames(), 8 * 16000);
  std::ifstream in(dir_ / "s" / "truth.json");
  const auto t = nlohmann::json::parse(in);
  EXPECT_EQ(t["format"], 1);
  EXPECT_EQ(t["sample_rate"], 48000);
  EXPECT_DOUBLE_EQ(t["duration_s"].get<double>(), 8.0);
  EXPECT_EQ(t["array"]["name"], "aira3");
  EXPECT_EQ(t["array"]["mics"].size(), 3u);
  EXPECT_EQ(t["array_position"].size(), 3u);
  EXPECT_DOUBLE_EQ(t["room"]["rt60_target"].get<double>(), 0.3);
  EXPECT_NEAR(t["room"]["rt60_measured"].get<double>(), 0.3, 0.015);
  EXPECT_EQ(t["room"]["absorption"].size(), 6u);
  EXPECT_EQ(t["noise"]["diffuse"]["type"], "pink");
  EXPECT_EQ(t["noise"]["sensor_snr_db"], 45.0);
  ASSERT_EQ(t["sources"].size(), 3u);
  int targets = 0;
  for (const auto& s : t["sources"]) {
    targets += s["role"] == "target";
    EXPECT_FALSE(s["activity"].empty()) << s["id"];
    EXPECT_EQ(s["azimuth"].front()[0], 0.0);
    EXPECT_DOUBLE_EQ(s["azimuth"].back()[0].get<double>(), 8.0);
  }
  EXPECT_EQ(targets, 1);
  EXPECT_EQ(t["sources"][0]["voice"], "ru");
  EXPECT_EQ(t["sources"][2]["class"], "car_horn");
  // The image at mic0 is what channel 0 holds: the residual is the noise (25 and 45 dB down).
  double ps = 0.0, pr = 0.0;
  std::vector<std::vector<float>> imgs;
  for (const char* id : {"target", "mover", "horn"})
    imgs.push_back(audio_io::read_audio(dir_ / "s" / "refs" / (std::string(id) + ".image.48k.wav")).samples);
  const auto& tgt = imgs[0];
  for (int64_t i = 0; i < mix.frames(); ++i) {
    const double sum =
        imgs[0][static_cast<size_t>(i)] + imgs[1][static_cast<size_t>(i)] + imgs[2][static_cast<size_t>(i)];
    const double res = mix.at(i, 0) - sum;
    ps += static_cast<double>(tgt[static_cast<size_t>(i)]) * tgt[static_cast<size_t>(i)];
    pr += res * res;
  }
  EXPECT_GT(10.0 * std::log10(ps / pr), 20.0);
}

TEST_F(SimCommand, MissingPackagesSayWhichToInstall) {
  fs::create_directories(dir_ / "empty");
  const CommandResult r = run("sim --spec " + spec_.string() + " --out " + (dir_ / "x").string() +
                              " -q --sounds-root " + (dir_ / "empty").string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_THAT_TEXT(r.out, "asterisk-core-sounds-ru-g722");
  EXPECT_THAT_TEXT(r.out, "sources[0] 'target'");
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(SimCommand, UsageAndBadInput) {
  EXPECT_EQ(run("sim --out " + (dir_ / "y").string()).rc, 2);
  const CommandResult unknown = run("sim --preset nosuch --out " + (dir_ / "y").string());
  EXPECT_EQ(unknown.rc, 1);
  EXPECT_THAT_TEXT(unknown.out, "unknown scene 'nosuch'");
  const CommandResult missing = run("sim --spec " + (dir_ / "none.yaml").string() + " --out " + (dir_ / "y").string());
  EXPECT_EQ(missing.rc, 1);
  EXPECT_THAT_TEXT(missing.out, "none.yaml");
  fs::create_directories(dir_ / "exists");
  const CommandResult exists = run("sim --spec " + spec_.string() + " --out " + (dir_ / "exists").string() + " -q");
  EXPECT_EQ(exists.rc, 1);
  EXPECT_THAT_TEXT(exists.out, "--overwrite");
  const CommandResult list = run("sim --list");
  EXPECT_EQ(list.rc, 0);
  EXPECT_THAT_TEXT(list.out, "paper\n");
}

}  // namespace
}  // namespace masa::sim
