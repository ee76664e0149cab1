// Latency and losses of the JACK→DDS→JACK bridge against the jitter-buffer length.
//
//   bridge_characterize [SECONDS] [BUFFER_S ...]
//
// Starts a private `jackd -d dummy -r 48000 -p 1024`, then for each buffer length runs
// `masa agent jack_read` and `masa agent jack_write --set buffer=B` (through masa_test_host, the same command sources) (tests/live/sets/Bridge.yaml)
// as two processes talking DDS on loopback. A tone-burst train (one 5 ms 1 kHz burst every 0.25 s)
// is played into jack_read; one recorder takes the played signal and jack_write's output on the
// same JACK clock, so each burst's delay is onset(out) − onset(in). Prints a Markdown table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "live_test_support.hpp"
#include "masa/live/jack_session.hpp"

using masa::testing::Child;

namespace {

constexpr int kRate = 48000;
constexpr double kEvery = 0.25;

masa::audio_io::AudioData burst_train(double seconds) {
  masa::audio_io::AudioData a;
  a.sample_rate = kRate;
  a.channels = 1;
  a.samples.assign(static_cast<size_t>(seconds * kRate), 0.0f);
  const int len = kRate * 5 / 1000;
  for (double t = 0.5; t + 0.01 < seconds; t += kEvery) {
    const auto s = static_cast<size_t>(t * kRate);
    for (int i = 0; i < len; ++i) {
      const double w = 0.5 - 0.5 * std::cos(2 * M_PI * i / (len - 1));
      a.samples[s + static_cast<size_t>(i)] = static_cast<float>(0.8 * w * std::sin(2 * M_PI * 1000.0 * i / kRate));
    }
  }
  return a;
}

// Sample indices where |x| first exceeds `th` after at least `gap` quiet samples.
std::vector<int64_t> onsets(const masa::audio_io::AudioData& a, int ch, float th, int64_t gap) {
  std::vector<int64_t> out;
  int64_t last = -gap - 1;
  for (int64_t f = 0; f < a.frames(); ++f) {
    if (std::abs(a.at(f, ch)) > th) {
      if (f - last > gap) out.push_back(f);
      last = f;
    }
  }
  return out;
}

// CPU seconds (user + system) a process has used so far.
double cpu_seconds(pid_t pid) {
  FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (f == nullptr) return NAN;
  char buf[1024] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  const char* p = std::strrchr(buf, ')');
  if (n == 0 || p == nullptr) return NAN;
  // Fields after the name: state(3) ... utime(14) stime(15).
  unsigned long long ut = 0, st = 0;
  int field = 2;
  for (const char* q = p + 1; *q && field < 15; ++q) {
    if (*q == ' ') {
      ++field;
      if (field == 14) ut = std::strtoull(q + 1, nullptr, 10);
      if (field == 15) st = std::strtoull(q + 1, nullptr, 10);
    }
  }
  return static_cast<double>(ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

nlohmann::json stats_of(const std::string& out) {
  const auto a = out.find("\n{\n");
  const auto b = out.find("\n}\n", a == std::string::npos ? 0 : a);
  if (a == std::string::npos || b == std::string::npos) return {};
  return nlohmann::json::parse(out.substr(a + 1, b - a + 1));
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  std::vector<double> buffers;
  for (int i = 2; i < argc; ++i) buffers.push_back(std::atof(argv[i]));
  if (buffers.empty()) buffers = {0.064, 0.128, 0.25, 0.5, 1.0, 2.0};
  masa::testing::use_loopback_dds();
  masa::testing::JackDummyServer jack;
  if (!jack.ready()) {
    std::fprintf(stderr, "jackd did not start\n");
    return 1;
  }
  const std::string set = std::string(MASA_SOURCE_DIR) + "/tests/live/sets/Bridge.yaml";
  std::printf("| buffer (s) | fill target (s) | bursts in | bursts out | latency median (ms) | min | max | underruns | overruns | silence inserted (s) | CPU jack_read (%%) | CPU jack_write (%%) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const double b : buffers) {
    Child reader({MASA_BIN, "agent", "jack_read", "--in-set", set, "--json"});
    Child writer({MASA_BIN, "agent", "jack_write", "--in-set", set, "--set", "buffer=" + std::to_string(b), "--json"});
    std::string rest;
    if (!reader.wait_for("MASA_READY ", rest, 30) || !writer.wait_for("MASA_READY ", rest, 30)) {
      std::fprintf(stderr, "agents did not start:\n%s\n%s\n", reader.read_rest(1).c_str(), writer.read_rest(1).c_str());
      return 1;
    }
    const auto train = burst_train(seconds);
    const auto t_start = std::chrono::steady_clock::now();
    const double cpu_r0 = cpu_seconds(reader.pid()), cpu_w0 = cpu_seconds(writer.pid());
    masa::live::FilePlayer player("bridge_play", train);
    masa::live::PortRecorder rec("bridge_rec", {"bridge_play:out_1", "jack_write:output"}, "/tmp/bridge_characterize.wav");
    // The train starts 0.5 s in: time enough to activate both and connect before the first burst.
    player.start();
    player.connect("bridge_play:out_1", "jack_read:input_1");
    rec.start();
    while (!player.finished()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::duration<double>(b + 0.5));
    rec.stop();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double cpu_r = cpu_seconds(reader.pid()) - cpu_r0, cpu_w = cpu_seconds(writer.pid()) - cpu_w0;
    writer.signal(SIGTERM);
    reader.signal(SIGTERM);
    writer.wait(10);
    reader.wait(10);
    const auto ws = stats_of(writer.read_rest(1));
    uint64_t under = 0, over = 0, silence = 0;
    for (const auto& a : ws["agents"]) {
      under = a["counters"]["underruns"];
      over = a["counters"]["overruns"];
      silence = a["counters"]["silence_samples"];
    }
    const auto rec_audio = masa::audio_io::read_audio("/tmp/bridge_characterize.wav");
    const auto in = onsets(rec_audio, 0, 0.2f, kRate / 10);
    const auto out = onsets(rec_audio, 1, 0.2f, kRate / 10);
    std::vector<double> delays;
    // Bursts are matched in order: each output onset closest to the input onset plus the
    // previous burst's delay (within half the spacing); the first pair sets the start.
    if (!in.empty() && !out.empty()) {
      int64_t d = out.front() - in.front();
      for (int64_t t : in) {
        int64_t best = -1;
        for (int64_t o : out)
          if (std::llabs(o - (t + d)) < static_cast<int64_t>(kEvery * kRate / 2) && (best < 0 || std::llabs(o - t - d) < std::llabs(best - t - d))) best = o;
        if (best < 0) continue;
        d = best - t;
        delays.push_back(static_cast<double>(d) * 1000.0 / kRate);
      }
    }
    std::sort(delays.begin(), delays.end());
    const double med = delays.empty() ? NAN : delays[delays.size() / 2];
    std::printf("| %.3f | %.3f | %zu | %zu | %.1f | %.1f | %.1f | %llu | %llu | %.2f | %.1f | %.1f |\n", b, b / 2, in.size(), delays.size(), med,
                delays.empty() ? NAN : delays.front(), delays.empty() ? NAN : delays.back(), static_cast<unsigned long long>(under),
                static_cast<unsigned long long>(over), static_cast<double>(silence) / kRate, 100 * cpu_r / wall, 100 * cpu_w / wall);
    std::fflush(stdout);
  }
  return 0;
}
