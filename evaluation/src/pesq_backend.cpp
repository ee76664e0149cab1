#include "masa/evaluation/pesq_backend.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "masa/dsp/resampler.hpp"
#include "masa/subprocess/subprocess.hpp"

namespace masa::evaluation {

namespace fs = std::filesystem;

namespace {

std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// An executable named `name` on PATH, or "".
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::istringstream in(path);
  std::string dir;
  while (std::getline(in, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / name;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    for (int i = 0; i < 100 && path.empty(); ++i) {
      fs::path p = fs::temp_directory_path() / ("masa-pesq-" + std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000));
      std::error_code ec;
      if (fs::create_directory(p, ec)) path = p;
    }
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

void write_raw_f32(const fs::path& p, const std::vector<float>& x) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(x.data()), static_cast<std::streamsize>(x.size() * sizeof(float)));
}

// 16-bit PCM WAV with the canonical 44-byte header (what the ITU program reads).
void write_pcm16_wav(const fs::path& p, const std::vector<float>& x, int rate) {
  std::ofstream out(p, std::ios::binary);
  auto u32 = [&](uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
  auto u16 = [&](uint16_t v) { out.write(reinterpret_cast<const char*>(&v), 2); };
  const uint32_t bytes = static_cast<uint32_t>(x.size() * 2);
  out.write("RIFF", 4);
  u32(36 + bytes);
  out.write("WAVEfmt ", 8);
  u32(16);
  u16(1);
  u16(1);
  u32(static_cast<uint32_t>(rate));
  u32(static_cast<uint32_t>(rate) * 2);
  u16(2);
  u16(16);
  out.write("data", 4);
  u32(bytes);
  for (float v : x) {
    const double s = std::round(std::max(-1.0, std::min(1.0, static_cast<double>(v))) * 32767.0);
    u16(static_cast<uint16_t>(static_cast<int16_t>(s)));
  }
}

bool parse_number(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end != text.c_str() && std::isfinite(value);
}

PesqOutcome via_python(const std::string& python, const std::vector<float>& ref, const std::vector<float>& deg, int rate,
                       const std::string& mode) {
  PesqOutcome o;
  o.mode = mode;
  o.backend = "python:pesq";
  TempDir tmp;
  if (tmp.path.empty()) {
    o.reason = "cannot create a temporary directory for the PESQ backend";
    return o;
  }
  write_raw_f32(tmp.path / "ref.f32", ref);
  write_raw_f32(tmp.path / "deg.f32", deg);
  const std::string script =
      "import sys, numpy as np; from pesq import pesq; "
      "r = np.fromfile(sys.argv[1], dtype=np.float32).astype(np.float64); "
      "d = np.fromfile(sys.argv[2], dtype=np.float32).astype(np.float64); "
      "print(repr(float(pesq(int(sys.argv[3]), r, d, sys.argv[4]))))";
  const auto c = subprocess::run({python, "-c", script, (tmp.path / "ref.f32").string(), (tmp.path / "deg.f32").string(),
                                  std::to_string(rate), mode},
                                 {.working_dir = {}, .merge_stderr = true, .capture = true});
  double v = 0;
  if (c.ok() && parse_number(last_line(c.out), v)) {
    o.available = true;
    o.mos_lqo = v;
  } else {
    o.reason = "Python pesq module failed (" + c.describe() + "): " + last_line(c.out);
  }
  return o;
}

PesqOutcome via_command(const std::string& command, const std::vector<float>& ref, const std::vector<float>& deg, int rate,
                        const std::string& mode) {
  PesqOutcome o;
  o.mode = mode;
  o.backend = command;
  TempDir tmp;
  if (tmp.path.empty()) {
    o.reason = "cannot create a temporary directory for the PESQ backend";
    return o;
  }
  write_pcm16_wav(tmp.path / "ref.wav", ref, rate);
  write_pcm16_wav(tmp.path / "deg.wav", deg, rate);
  // The ITU program writes its result file into the working directory: run it in the temp dir.
  std::vector<std::string> argv = {command, "+" + std::to_string(rate)};
  if (mode == "wb") argv.push_back("+wb");
  argv.insert(argv.end(), {"ref.wav", "deg.wav"});
  const auto c = subprocess::run(argv, {.working_dir = tmp.path, .merge_stderr = true, .capture = true});
  // "P.862 Prediction (Raw MOS, MOS-LQO):  = 2.345   2.123" (nb) or
  // "P.862.2 Prediction (MOS-LQO):  = 2.123" (wb): the last number is MOS-LQO.
  std::istringstream in(c.out);
  std::string line;
  bool found = false;
  double v = 0;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (line.find("Prediction") == std::string::npos || eq == std::string::npos) continue;
    std::istringstream nums(line.substr(eq + 1));
    std::string tok;
    while (nums >> tok) found = parse_number(tok, v) || found;
  }
  if (c.ok() && found) {
    o.available = true;
    o.mos_lqo = v;
  } else {
    o.reason = command + " gave no PESQ prediction (" + c.describe() + "): " + last_line(c.out);
  }
  return o;
}

}  // namespace

int to_pesq_rate(std::vector<float>& ref, std::vector<float>& deg, int rate) {
  if (rate == 8000 || rate == 16000) return rate;
  ref = dsp::resample(ref, rate, 16000);
  deg = dsp::resample(deg, rate, 16000);
  return 16000;
}

PesqOutcome pesq_external(const std::vector<float>& ref_in, const std::vector<float>& deg_in, int rate,
                          const std::string& sel) {
  PesqOutcome none;
  std::vector<float> ref = ref_in, deg = deg_in;
  const int r = to_pesq_rate(ref, deg, rate);
  const std::string mode = r == 16000 ? "wb" : "nb";
  if (static_cast<double>(ref.size()) < 0.25 * r) {
    none.reason = "signals shorter than 0.25 s (PESQ needs more)";
    return none;
  }
  const char* py_env = std::getenv("MASA_PESQ_PYTHON");
  const std::string python = py_env ? py_env : "python3";
  if (sel == "auto" || sel == "python") {
    if (subprocess::run({python, "-c", "import pesq, numpy"}).ok()) return via_python(python, ref, deg, r, mode);
    if (sel == "python") {
      none.reason = "Python's pesq module is not installed (" + python + " -c 'import pesq' failed)";
      return none;
    }
  }
  if (sel == "auto" || sel == "command") {
    const std::string cmd = find_on_path("pesq");
    if (!cmd.empty()) return via_command(cmd, ref, deg, r, mode);
  }
  none.reason = sel == "command" ? "no `pesq` command on PATH"
                                 : (sel == "auto" ? "no backend: neither Python's pesq module nor a `pesq` command was found"
                                                  : "unknown MASA_PESQ_CROSS_CHECK value '" + sel + "' (auto, python, command or off)");
  return none;
}

}  // namespace masa::evaluation
