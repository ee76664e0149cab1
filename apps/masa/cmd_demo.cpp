// masa demo: the main job. Until the paper's agents are built (their own issues), it runs the
// offline executor on a generated test signal with the Levels set, and says so.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "masa/array_geometry/array_geometry.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/registry.hpp"
#include "offline_run.hpp"
#include "run_report.hpp"

namespace {

namespace fs = std::filesystem;

// White-noise bursts arriving from `azimuth` at the aira3 array (far field, delays rounded to
// whole samples), over low sensor noise: enough to see the executor move real audio.
masa::audio_io::AudioData test_signal(const masa::ArrayGeometry& array, double seconds, double azimuth) {
  masa::audio_io::AudioData a;
  a.sample_rate = 48000;
  a.channels = array.mic_count();
  const auto frames = static_cast<size_t>(seconds * a.sample_rate);
  a.samples.assign(frames * static_cast<size_t>(a.channels), 0.0f);
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> src(frames);
  for (size_t i = 0; i < frames; ++i) {
    const bool on = std::fmod(static_cast<double>(i) / a.sample_rate, 1.0) < 0.5;
    src[i] = on ? 0.1f * n(rng) : 0.0f;
  }
  for (int m = 0; m < a.channels; ++m) {
    const auto delay = static_cast<long>(std::lround((array.arrival_time(m, azimuth) - array.arrival_time(0, azimuth)) * a.sample_rate));
    for (size_t i = 0; i < frames; ++i) {
      const long j = static_cast<long>(i) - delay;
      const float s = (j >= 0 && j < static_cast<long>(frames)) ? src[static_cast<size_t>(j)] : 0.0f;
      a.samples[i * static_cast<size_t>(a.channels) + static_cast<size_t>(m)] = s + 0.001f * n(rng);
    }
  }
  return a;
}

std::function<int()> add_demo(CLI::App& app) {
  auto out = std::make_shared<fs::path>("runs/demo");
  app.add_option("-o,--out", *out, "where the demo writes its results (replaced if present)")->capture_default_str();
  return [=] {
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path data = masa::rt::default_data_dir();
    const auto& reg = masa::rt::AgentRegistry::instance();
    std::vector<std::string> missing;
    for (const char* a : {"soundloc", "beamformphase", "demucs", "doaoptimizer_dummy"})
      if (!reg.contains(a)) missing.push_back(a);
    // The paper's pipeline needs all its agents and the trained enhancement model.
    std::string why;
    if (!missing.empty()) {
      for (const auto& m : missing) why += (why.empty() ? "" : ", ") + m;
      why = "the paper's agents are not all built yet (missing: " + why + ")";
    } else if (!fs::exists(data / "models" / "demucs-small.safetensors")) {
      why = "the enhancement model is not trained yet (no " + (data / "models" / "demucs-small.safetensors").string() + ")";
    }
    std::printf("masa demo: %s.\nRunning the offline executor on a generated test signal with the Levels set instead.\n\n",
                why.empty() ? "the end-to-end paper job is not wired yet" : why.c_str());
    const masa::ArrayGeometry array = masa::rt::load_array("aira3", data);
    fs::create_directories(*out);
    const fs::path input = *out / "test_signal.wav";
    masa::audio_io::write_wav(input, test_signal(array, 10.0, 30.0));
    masa::cli::OfflineRunRequest req;
    req.set = "Levels";
    req.input = input;
    req.out = *out / "Levels";
    req.overwrite = true;
    req.data_dir = data;
    const auto manifest = masa::cli::run_offline(req);
    const auto report = masa::cli::write_report({req.out, std::nullopt, true});
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& st = manifest["statistics"]["level_meter"];
    std::printf("test signal: 10 s, 3 mics (aira3), noise bursts from 30°  → %s\n", input.string().c_str());
    std::printf("set Levels: %lld blocks, level_meter %.1f µs per block, %lld level messages, real-time factor %.5f\n",
                static_cast<long long>(manifest["blocks"].get<int64_t>()), st["process_mean_us"].get<double>(),
                static_cast<long long>(st["messages_published"].get<int64_t>()), manifest["real_time_factor"].get<double>());
    std::printf("results: %s (audio/, topics/, manifest.json), report %s; total %.2f s\n", req.out.string().c_str(),
                report.html.string().c_str(), total);
    return masa::cli::kExitOk;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("demo", "the main job: simulate the paper scene, run the sets, print the table", add_demo)
