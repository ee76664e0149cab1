// The dashboard in headless Chromium (Debian's chromium): the page loads without script
// errors, receives the run's events and draws them, and a screenshot is not blank.
#include <gtest/gtest.h>
#include <png.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

extern char** environ;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string run_capture(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  pclose(p);
  return out;
}

class Dashboard : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(std::system("command -v chromium >/dev/null"), 0) << "chromium is missing: run scripts/setup.sh";
    dir_ = fs::temp_directory_path() / ("masa_dash_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "run/topics");
    json manifest = {{"set", {{"name", "DOACorrection"}}},
                     {"input", {{"path", "/nonexistent/mixture.wav"}, {"seconds", 10.0}, {"channels", 3}}},
                     {"statistics", {{"soundloc", {{"process_calls", 469}, {"process_mean_us", 41.5}, {"process_max_us", 90.0}}}}}};
    std::ofstream(dir_ / "run/manifest.json") << manifest.dump();
    std::ofstream tracks(dir_ / "run/topics/masa_tracks.jsonl"), theta(dir_ / "run/topics/theta.jsonl"),
        stoi(dir_ / "run/topics/STOI.jsonl"), sdr(dir_ / "run/topics/SDR.jsonl"),
        cls(dir_ / "run/topics/masa_sound_class.jsonl"),
        freqs(dir_ / "run/topics/doafrequencies.jsonl");
    for (int k = 0; k < 50; ++k) {
      const double t = 0.2 * k;
      tracks << json{{"t", t}, {"msg", {{"tracks", {{{"id", 3}, {"azimuth", 2.0}, {"confidence", 12}}, {{"id", 4}, {"azimuth", 91.0}, {"confidence", 7}}}}}}}.dump() << "\n";
      theta << json{{"t", t}, {"msg", {{"data", 15.0 * std::exp(-t / 2)}}}}.dump() << "\n";
      if (k % 5 == 0) stoi << json{{"t", t}, {"msg", {{"data", 0.7 + 0.02 * k / 5}}}}.dump() << "\n";
      // As onlinesqa publishes them: one /SDR after each /STOI (the panel once drew neither).
      if (k % 5 == 0) sdr << json{{"t", t + 0.001}, {"msg", {{"data", 3.0 + 0.5 * k / 5}}}}.dump() << "\n";
    }
    cls << json{{"t", 1.0}, {"msg", {{"name", "car_horn"}}}}.dump() << "\n";
    // Malformed lines (the replay once read past the end of confs): skipped and counted.
    std::ofstream(dir_ / "run/topics/theta_est.jsonl") << json{{"t", 0.5}, {"msg", {{"doas", {1.0, 2.0, 3.0}}, {"confs", {4.0}}}}}.dump()
                                                     << "\n"
                                                     << json{{"t", 0.7}, {"msg", {{"confs", {4.0}}}}}.dump() << "\n";
    freqs << json{{"t", 1.0}, {"msg", {{"w", {999.0, 1229.0}}, {"size", 2}}}}.dump() << "\n";
  }

  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
    fs::remove_all(dir_);
  }

  // Starts `masa dashboard` on a free port and returns its URL.
  std::string start_server() {
    const std::string log = (dir_ / "server.log").string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const std::string run = (dir_ / "run").string();
    std::vector<std::string> args = {MASA_BINARY, "dashboard", "--run", run, "--port", "0", "--at-once", "--exit-after", "90"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    EXPECT_EQ(posix_spawn(&pid_, MASA_BINARY, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    const std::regex url_re("dashboard: (http://127\\.0\\.0\\.1:[0-9]+/)");
    for (int i = 0; i < 100; ++i) {
      std::smatch m;
      const std::string text = slurp(log);
      if (std::regex_search(text, m, url_re)) return m[1];
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "server did not start: " << slurp(log);
    return {};
  }

  std::string chromium(const std::string& what, const std::string& url) {
    const fs::path profile = dir_ / ("profile-" + std::to_string(++profiles_));
    return "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking "
           "--disable-component-update --disable-sync --user-data-dir=" +
           profile.string() + " --virtual-time-budget=3000 --window-size=1280,1000 " + what + " " + url + " 2>/dev/null";
  }

  fs::path dir_;
  pid_t pid_ = -1;
  int profiles_ = 0;
};

}  // namespace

TEST_F(Dashboard, PageLoadsReceivesEventsAndDraws) {
  const std::string url = start_server();
  ASSERT_FALSE(url.empty());
  const std::string dom = run_capture(chromium("--dump-dom", url));
  ASSERT_FALSE(dom.empty()) << "chromium printed no DOM";
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex("data-events=\"([0-9]+)\""))) << dom.substr(0, 500);
  // meta + 50 tracks + 50 θ + 10 STOI + 10 SDR + class + frequencies + stats + end
  EXPECT_EQ(std::stoi(m[1]), 1 + 50 + 50 + 10 + 10 + 1 + 1 + 1 + 1);
  // Every panel with data drew it: pixels of each series' colour on its canvas.
  for (const char* panel : {"theta", "stoi", "sdr"}) {
    std::smatch d;
    ASSERT_TRUE(std::regex_search(dom, d, std::regex(std::string("data-drawn-") + panel + "=\"([0-9]+)\"")))
        << panel << " reported nothing drawn";
    // A line through the points: hundreds of pixels (isolated points alone gave about 120).
    EXPECT_GT(std::stoi(d[1]), 400) << panel << ": its data is not drawn as a line";
  }
  EXPECT_NE(dom.find("data-errors=\"0\""), std::string::npos) << "script errors on the page";
  EXPECT_NE(dom.find(">car_horn<"), std::string::npos);
  EXPECT_NE(dom.find("masked: 999, 1229 Hz"), std::string::npos);
  EXPECT_NE(dom.find("<td>soundloc</td>"), std::string::npos);
  EXPECT_NE(dom.find(">finished<"), std::string::npos);
  EXPECT_NE(dom.find("uplot"), std::string::npos) << "uPlot charts were not created";
  EXPECT_NE(slurp(dir_ / "server.log").find("skipped 2 malformed lines"), std::string::npos) << slurp(dir_ / "server.log");
}

TEST_F(Dashboard, ScreenshotIsNotBlank) {
  const std::string url = start_server();
  ASSERT_FALSE(url.empty());
  const fs::path shot = dir_ / "shot.png";
  run_capture("cd " + dir_.string() + " && " + chromium("--screenshot=" + shot.string(), url));
  ASSERT_TRUE(fs::exists(shot));
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&im, shot.c_str()));
  im.format = PNG_FORMAT_RGBA;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(im));
  ASSERT_TRUE(png_image_finish_read(&im, nullptr, px.data(), 0, nullptr));
  EXPECT_EQ(im.width, 1280u);
  size_t coloured = 0;  // pixels of the plot colours (not grey, not white)
  for (size_t i = 0; i + 3 < px.size(); i += 4) {
    const int r = px[i], g = px[i + 1], b = px[i + 2];
    if (std::max({r, g, b}) - std::min({r, g, b}) > 60) ++coloured;
  }
  EXPECT_GT(coloured, 500u) << "the screenshot shows no plotted data";
}

TEST(DashboardCli, NotARunDirectory) {
  const std::string out = run_capture(std::string(MASA_BINARY) + " dashboard --run /nonexistent --exit-after 1 2>&1; echo rc=$?");
  EXPECT_NE(out.find("/nonexistent: not a run directory"), std::string::npos) << out;
  EXPECT_NE(out.find("rc=1"), std::string::npos) << out;
}
