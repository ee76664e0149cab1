// Simulator timings. Google Benchmark reports CPU time, which is what "on one core" means on
// a loaded machine (the simulator is single-threaded).
//   bench_sim --benchmark_filter=Paper     the budget: paper, 120 s, 3 mics, 3 sources
#include <benchmark/benchmark.h>

#include <filesystem>

#include "masa/scenes/sim_scene.hpp"
#include "masa/sim/convolution.hpp"
#include "masa/sim/image_source.hpp"
#include "masa/sim/noise.hpp"
#include "masa/sim/rt60_fit.hpp"
#include "masa/sim/scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace masa;

const fs::path kData = MASA_SOURCE_DIR;

// The whole `masa sim --preset NAME`: spec, signals (speech from the corpus cache, urban
// synthesizers), room fit, rendering, and the scene directory written.
void scene_to_disk(benchmark::State& state, const std::string& preset, bool write) {
  const fs::path out = fs::temp_directory_path() / ("masa_bench_sim_" + preset);
  double seconds = 0.0;
  for (auto _ : state) {
    fs::remove_all(out);
    if (write) {
      scenes::SimRequest req;
      req.scene = preset;
      req.out = out;
      req.data_dir = kData;
      const auto res = scenes::simulate_scene(req);
      seconds = res.truth["duration_s"].get<double>();
    } else {
      const sim::SceneSpec spec = scenes::load_scene_spec(preset, kData);
      const auto scene = sim::render_scene(spec, scenes::make_signal_provider({}));
      seconds = scene.duration_s();
      benchmark::DoNotOptimize(scene.mixture.data());
    }
  }
  fs::remove_all(out);
  state.counters["scene_s"] = seconds;
}

void BM_PaperToDisk(benchmark::State& s) { scene_to_disk(s, "paper", true); }
void BM_PaperRender(benchmark::State& s) { scene_to_disk(s, "paper", false); }
void BM_MovingToDisk(benchmark::State& s) { scene_to_disk(s, "moving", true); }
void BM_NoisyToDisk(benchmark::State& s) { scene_to_disk(s, "noisy", true); }
BENCHMARK(BM_PaperToDisk)->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK(BM_PaperRender)->Unit(benchmark::kSecond)->Iterations(3);
BENCHMARK(BM_MovingToDisk)->Unit(benchmark::kSecond)->Iterations(2);
BENCHMARK(BM_NoisyToDisk)->Unit(benchmark::kSecond)->Iterations(2);

// The paper scene simulated as 120 s straight (no repetition), speech only for the signals'
// sake: how the cost grows with length.
void BM_Paper120sStraight(benchmark::State& state) {
  sim::SceneSpec spec = scenes::load_scene_spec("paper", kData);
  spec.duration_s = 120.0;
  spec.repeat = 1;
  for (auto _ : state) {
    const auto scene = sim::render_scene(spec, scenes::make_signal_provider({}));
    benchmark::DoNotOptimize(scene.mixture.data());
  }
}
BENCHMARK(BM_Paper120sStraight)->Unit(benchmark::kSecond)->Iterations(2);

// One set of responses (3 mics) in the paper's room at RT60 = arg / 100 s.
void BM_Responses(benchmark::State& state) {
  const double rt60 = static_cast<double>(state.range(0)) / 100.0;
  const std::array<double, 3> size{5.2, 4.3, 2.8};
  const std::vector<sim::Vec3> mics{{2.45, 2.05, 1.2}, {2.45, 1.87, 1.2}, {2.294, 1.96, 1.2}};
  const std::vector<sim::Vec3> probe{{3.65, 2.05, 1.2}};
  const auto fit = sim::fit_absorption_to_rt60(size, rt60, probe, mics[0], {});
  const sim::ShoeboxRoom room{size, fit.absorption};
  sim::ImageSourceOptions o;
  o.length_s = 1.15 * fit.measured.rt60();
  size_t len = 0;
  for (auto _ : state) {
    const auto h = sim::image_source_rirs(room, probe[0], mics, o);
    len = h[0].size();
    benchmark::DoNotOptimize(h.data());
  }
  state.counters["rir_samples"] = static_cast<double>(len);
}
BENCHMARK(BM_Responses)->Arg(25)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// 30 s of one source through 3 responses of 0.29 s (the paper room).
void BM_Convolve30s(benchmark::State& state) {
  const auto x = sim::white_noise(30 * 48000, 1);
  const std::vector<std::vector<float>> h(3, sim::white_noise(13920, 2));
  for (auto _ : state) {
    const auto y = sim::convolve(x, h, x.size());
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_Convolve30s)->Unit(benchmark::kMillisecond);

// 30 s of diffuse noise at the aira3 mics.
void BM_Diffuse30s(benchmark::State& state) {
  const std::vector<sim::Vec3> mics{{0, 0, 0}, {0, -0.18, 0}, {-0.156, -0.09, 0}};
  std::vector<std::vector<float>> ind;
  for (int m = 0; m < 3; ++m) ind.push_back(sim::pink_noise(30 * 48000, 48000, static_cast<uint64_t>(m)));
  for (auto _ : state) {
    const auto y = sim::impose_diffuse_coherence(ind, mics, 343.0, 48000);
    benchmark::DoNotOptimize(y.data());
  }
}
BENCHMARK(BM_Diffuse30s)->Unit(benchmark::kMillisecond);

}  // namespace
