// The freqselect agent through the offline executor with the shipped model: classes and masks
// it publishes, the 2 s republication, silence, and its configure errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

using namespace masa;
using namespace masa::rt;

namespace {
ConfigureContext context() {
  ConfigureContext c;
  c.data_dir = MASA_SOURCE_DIR;
  return c;
}
}  // namespace
namespace fs = std::filesystem;

namespace {
struct Rec : OfflineObserver {
  std::vector<std::pair<double, msg::Frequencies>> freqs;
  std::vector<std::pair<double, msg::SoundClass>> classes;
  void on_published(const TopicQueue& q, const void* m, const TopicQueue::Entry& e) override {
    if (q.name() == "/doafrequencies") freqs.emplace_back(e.published.seconds(), *static_cast<const msg::Frequencies*>(m));
    if (q.name() == "/masa/sound_class") classes.emplace_back(e.published.seconds(), *static_cast<const msg::SoundClass*>(m));
  }
};
std::string set_yaml(const std::string& params = "{}") {
  return "name: t\nagents:\n  - {name: freqselect, params: " + params + "}\naudio:\n  - {from: input, to: freqselect.mic}\n";
}
Graph graph(const std::string& params = "{}") {
  GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 1;
  return build_graph(parse_set(set_yaml(params), "t.yaml"), o);
}
std::string configure_error(const std::string& params) {
  Graph g = graph(params);
  OfflineExecutor exec(g);
  try {
    exec.start(context());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
uint64_t counter(AgentHost& h, const std::string& name) {
  for (auto& c : h.declaration().counters())
    if (c.name() == name) return c.value();
  return ~0ull;
}
std::string name_of(const msg::SoundClass& m) { return std::string(m.class_name.begin(), m.class_name.end()); }
std::vector<float> horn(double seconds, uint64_t seed, float gain) {
  auto s = urban::synthesize(urban::UrbanClass::car_horn, seconds, 48000, seed);
  for (auto& v : s.samples) v *= gain;
  return s.samples;
}
const fs::path kModel = fs::path(MASA_SOURCE_DIR) / "models" / "urban-svm.model";
}  // namespace

TEST(FreqSelectAgent, CarHornGivesTheHornMaskRepublishedEvery2s) {
  Graph g = graph();
  Rec rec;
  OfflineExecutor exec(g);
  exec.set_observer(&rec);
  exec.start(context());
  std::vector<std::vector<float>> x{horn(10.0, 4242, 0.2f)};
  exec.run(x);
  exec.stop();
  // Predictions every 0.5 s once 1.984 s are in: about 17 windows, nearly all car_horn.
  ASSERT_GE(rec.classes.size(), 12u);
  int horns = 0;
  for (const auto& [t, m] : rec.classes) {
    horns += name_of(m) == "car_horn";
    EXPECT_EQ(m.decision_values.size(), 6u);
    EXPECT_GE(t, 1.98);
  }
  // A dry horn (the training set is always reverberant) at a level the set covers.
  EXPECT_GE(horns, static_cast<int>(0.7 * static_cast<double>(rec.classes.size())));
  ASSERT_FALSE(rec.freqs.empty());
  // The horn entry of the shipped table: its peaks sit on the paper's list.
  const auto& last = rec.freqs.back().second;
  EXPECT_EQ(last.size, last.w.size());
  const std::vector<double> paper = {999, 1229, 1485, 1630, 2005, 2478, 2844, 2985, 3257, 3486, 3670, 3976};
  int matched = 0;
  for (double p : paper)
    for (float w : last.w)
      if (std::abs(w - p) < 0.015 * p) {
        ++matched;
        break;
      }
  EXPECT_GE(matched, 10);
  // Republished at least every 2 s (plus a block) after the first one.
  for (size_t i = 1; i < rec.freqs.size(); ++i) EXPECT_LE(rec.freqs[i].first - rec.freqs[i - 1].first, 2.0 + 0.03);
  EXPECT_GE(rec.freqs.size(), 4u);
  auto& h = *g.find_agent("freqselect");
  EXPECT_EQ(counter(h, "predictions"), rec.classes.size());
}

TEST(FreqSelectAgent, SilenceGivesNoPrediction) {
  Graph g = graph("{vad_threshold: 0.005}");
  Rec rec;
  OfflineExecutor exec(g);
  exec.set_observer(&rec);
  exec.start(context());
  std::vector<std::vector<float>> x{std::vector<float>(48000 * 5, 0.0f)};
  for (size_t i = 0; i < x[0].size(); ++i) x[0][i] = 0.001f * static_cast<float>(std::sin(0.1 * static_cast<double>(i)));  // RMS 0.0007
  exec.run(x);
  exec.stop();
  EXPECT_TRUE(rec.classes.empty());
  EXPECT_TRUE(rec.freqs.empty());  // no class yet: nothing to (re)publish
  EXPECT_GE(counter(*g.find_agent("freqselect"), "silent_windows"), 5u);
}

TEST(FreqSelectAgent, BadModelFilesAreConfigErrorsNamingTheFile) {
  auto e = configure_error("{model: /nonexistent/x.model}");
  EXPECT_NE(e.find("/nonexistent/x.model"), std::string::npos) << e;
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
  const auto dir = fs::temp_directory_path() / ("masa-fs-agent-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Corrupt model text beside a valid feature file.
  fs::copy_file(kModel.parent_path() / "urban-svm.features.json", dir / "bad.features.json");
  std::ofstream(dir / "bad.model") << "svm_type c_svc\nkernel_type rbf\ngarbage\n";
  e = configure_error("{model: " + (dir / "bad.model").string() + "}");
  EXPECT_NE(e.find((dir / "bad.model").string()), std::string::npos) << e;
  // A frequency table without an entry for one class.
  fs::copy_file(kModel, dir / "ok.model");
  fs::copy_file(kModel.parent_path() / "urban-svm.features.json", dir / "ok.features.json");
  std::ofstream(dir / "ok.frequencies.json") << R"({"classes": {"car_horn": [1000], "siren": [], "dog_bark": [], "gun_shot": [], "drilling": []}})";
  e = configure_error("{model: " + (dir / "ok.model").string() + "}");
  EXPECT_NE(e.find("ok.frequencies.json"), std::string::npos) << e;
  EXPECT_NE(e.find("'other'"), std::string::npos) << e;
  // A bad frequency value.
  std::ofstream(dir / "f2.json") << R"({"classes": {"car_horn": [-5], "siren": [], "dog_bark": [], "gun_shot": [], "drilling": [], "other": []}})";
  e = configure_error("{model: " + (dir / "ok.model").string() + ", frequencies: " + (dir / "f2.json").string() + "}");
  EXPECT_NE(e.find("f2.json"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, 24000) Hz"), std::string::npos) << e;
  // Not JSON.
  std::ofstream(dir / "f3.json") << "[1, 2";
  e = configure_error("{model: " + (dir / "ok.model").string() + ", frequencies: " + (dir / "f3.json").string() + "}");
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
  fs::remove_all(dir);
}
