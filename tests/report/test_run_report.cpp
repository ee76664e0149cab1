// masa report on a run directory with tracks, θ_corr and quality topics and a scene truth:
// the HTML has every chart and the DOA table, the PNGs decode and are not blank.
#include <gtest/gtest.h>
#include <png.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

int run(const std::string& args, std::string* out = nullptr) {
  FILE* p = popen((std::string(MASA_BINARY) + " " + args + " 2>&1").c_str(), "r");
  std::string s;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) s.append(buf, n);
  const int st = pclose(p);
  if (out) *out = s;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

struct Png {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

Png decode(const fs::path& p) {
  Png img;
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, p.c_str())) return img;
  im.format = PNG_FORMAT_RGBA;
  img.rgba.resize(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, img.rgba.data(), 0, nullptr)) return {};
  img.width = static_cast<int>(im.width);
  img.height = static_cast<int>(im.height);
  return img;
}

class Report : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("masa_report_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scene");
    fs::create_directories(dir_ / "run/topics");
    json truth = {{"sources",
                   {{{"id", "target"}, {"role", "target"}, {"class", "speech"}, {"azimuth", {{0.0, 0.0}, {20.0, 0.0}}}},
                    {{"id", "interferer"}, {"role", "interferer"}, {"class", "speech"}, {"azimuth", {{0.0, 90.0}, {20.0, 90.0}}}}}}};
    std::ofstream(dir_ / "scene/truth.json") << truth.dump();
    json manifest = {{"set", {{"name", "Test"}}},
                     {"input", {{"path", (dir_ / "scene/mixture.wav").string()}, {"seconds", 20.0}, {"channels", 3}}},
                     {"wall_seconds", 0.5},
                     {"real_time_factor", 0.025},
                     {"statistics", {{"soundloc", {{"process_calls", 938}, {"process_mean_us", 40.0}}}}}};
    std::ofstream(dir_ / "run/manifest.json") << manifest.dump();
    std::ofstream tracks(dir_ / "run/topics/masa_tracks.jsonl");
    std::ofstream theta(dir_ / "run/topics/theta.jsonl");
    std::ofstream stoi(dir_ / "run/topics/STOI.jsonl");
    for (int k = 0; k < 100; ++k) {
      const double t = 0.2 * k;
      tracks << json{{"t", t}, {"msg", {{"tracks", {{{"id", 1}, {"azimuth", 1.0}, {"confidence", 10}}, {{"id", 2}, {"azimuth", 89.0}, {"confidence", 6}}}}}}}.dump() << "\n";
      if (k % 7 == 0) {
        // θ_corr converging from 15° to 2°.
        theta << json{{"t", t}, {"msg", {{"data", 2.0 + 13.0 * std::exp(-t / 3)}}}}.dump() << "\n";
        stoi << json{{"t", t}, {"msg", {{"data", 0.8 + 0.01 * k / 7}}}}.dump() << "\n";
      }
    }
  }
  void TearDown() override { if (!getenv("KEEP")) fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(Report, HtmlChartsTableAndPngs) {
  std::string out;
  ASSERT_EQ(run("report " + (dir_ / "run").string(), &out), 0) << out;
  std::ifstream in(dir_ / "run/report/index.html");
  std::stringstream html;
  html << in.rdbuf();
  const std::string h = html.str();
  EXPECT_NE(h.find("Sources over time"), std::string::npos);
  EXPECT_NE(h.find("Steering direction"), std::string::npos);
  EXPECT_NE(h.find("Estimated speech quality"), std::string::npos);
  EXPECT_NE(h.find("track 2"), std::string::npos);
  EXPECT_NE(h.find("DOA error of θ_corr against the target, last 20 s"), std::string::npos);
  EXPECT_EQ(std::count(h.begin(), h.end(), '\n') > 10, true);
  for (const char* name : {"sources", "theta", "quality"}) {
    const Png img = decode(dir_ / "run/report" / (std::string(name) + ".png"));
    ASSERT_GT(img.width, 100) << name;
    ASSERT_GT(img.height, 100) << name;
    // Not blank: a good share of pixels differ from the white background.
    size_t ink = 0;
    for (size_t i = 0; i + 3 < img.rgba.size(); i += 4)
      if (img.rgba[i] < 200 || img.rgba[i + 1] < 200 || img.rgba[i + 2] < 200) ++ink;
    EXPECT_GT(ink, img.rgba.size() / 4 / 100) << name;
  }
}

TEST_F(Report, NotARunDirectory) {
  std::string out;
  EXPECT_EQ(run("report " + (dir_ / "scene").string(), &out), 1);
  EXPECT_NE(out.find("not a run directory (no manifest.json"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "scene/report"));
}

namespace {
std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_F(Report, ThetaChartKeepsAJumpToTheInterfererOnTheChart) {
  // θ_corr on the target, then captured by the interferer at 90° (a Linear run's failure).
  std::ofstream theta(dir_ / "run/topics/theta.jsonl", std::ios::trunc);
  for (int k = 0; k < 40; ++k) theta << json{{"t", 0.5 * k}, {"msg", {{"data", k < 20 ? 1.0 : 90.0}}}}.dump() << "\n";
  theta.close();
  std::string out;
  ASSERT_EQ(run("report " + (dir_ / "run").string(), &out), 0) << out;
  const std::string svg = read_text(dir_ / "run/report/theta.svg");
  EXPECT_EQ(svg.find("outside the y range"), std::string::npos) << "θ_corr points were cut off";
  EXPECT_NE(svg.find(">100<"), std::string::npos) << "the y axis does not reach the interferer";
}

TEST_F(Report, ATruthOfAnotherLayoutIsANoticeNotAFailure) {
  // Another tool's truth.json: sources with other fields, azimuths as objects.
  std::ofstream(dir_ / "scene/truth.json", std::ios::trunc)
      << json{{"sources", {{{"id", "talker"}, {"role", "target"}, {"azimuth", {{{"t", 0}, {"deg", 10}}}}}}}}.dump();
  std::string out;
  ASSERT_EQ(run("report " + (dir_ / "run").string(), &out), 0) << out;
  EXPECT_NE(out.find("notice: truth not used"), std::string::npos) << out;
  const std::string h = read_text(dir_ / "run/report/index.html");
  EXPECT_NE(h.find("Notice:"), std::string::npos);
  EXPECT_NE(h.find("Steering direction"), std::string::npos);  // the charts are still there
  EXPECT_EQ(h.find("DOA error of θ_corr"), std::string::npos);  // nothing to score against
  // A target without azimuth knots: the same.
  std::ofstream(dir_ / "scene/truth.json", std::ios::trunc)
      << json{{"sources", {{{"id", "talker"}, {"role", "target"}, {"azimuth", json::array()}}}}}.dump();
  ASSERT_EQ(run("report " + (dir_ / "run").string(), &out), 0) << out;
  EXPECT_NE(out.find("no azimuth knots"), std::string::npos) << out;
}

// Topic logs of the wrong shape: an error naming the file and line, no report written (the
// report once read past the end of confs and crashed).
TEST_F(Report, MalformedTopicLinesNameTheFileAndLine) {
  fs::remove(dir_ / "run/topics/masa_tracks.jsonl");  // the sources chart then reads theta_est
  std::ofstream(dir_ / "run/topics/theta_est.jsonl")
      << json{{"t", 0.1}, {"msg", {{"doas", {1.0}}, {"confs", {5.0}}}}}.dump() << "\n"
      << json{{"t", 0.5}, {"msg", {{"doas", {1.0, 2.0, 3.0}}, {"confs", {4.0}}}}}.dump() << "\n";
  std::string out;
  EXPECT_EQ(run("report " + (dir_ / "run").string(), &out), 1);
  EXPECT_NE(out.find("theta_est.jsonl:2: 3 doas but 1 confs"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "run/report"));
  std::ofstream(dir_ / "run/topics/theta_est.jsonl", std::ios::trunc) << json{{"t", 0.1}, {"msg", {{"doas", {1.0}}}}}.dump() << "\n";
  EXPECT_EQ(run("report " + (dir_ / "run").string(), &out), 1);
  EXPECT_NE(out.find("theta_est.jsonl:1: not the message masa run writes"), std::string::npos) << out;
  std::ofstream(dir_ / "run/topics/theta.jsonl", std::ios::trunc) << json{{"t", "soon"}, {"msg", {{"data", 1.0}}}}.dump() << "\n";
  fs::remove(dir_ / "run/topics/theta_est.jsonl");
  EXPECT_EQ(run("report " + (dir_ / "run").string(), &out), 1);
  EXPECT_NE(out.find("theta.jsonl:1:"), std::string::npos) << out;
}
