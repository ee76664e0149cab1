// soundloc's per-block cost: SoundLocalizer::process() on 1024-sample blocks of 3 channels.
//   ./bench_localization --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "far_field.hpp"
#include "masa/localization/sound_localizer.hpp"

using namespace masa;
using namespace masa::localization;

namespace {

// Two talkers from different directions, always active, so every block runs the whole
// pipeline (gate open, GCC of every pair, coherence fit, k-means on a full history, Kalman).
std::vector<std::vector<float>> scene() {
  const auto arr = test::aira3();
  std::vector<std::vector<float>> x;
  test::add_far_field(x, arr, test::white_noise(4.0, 0.05, 1), [](double) { return 30.0; });
  test::add_far_field(x, arr, test::bursty_noise(4.0, 0.2, 0.2, 0.08, 2), [](double) { return -120.0; });
  test::add_sensor_noise(x, 0.001, 3);
  return x;
}

void run(benchmark::State& state, const SoundLocParams& params) {
  static const auto x = scene();
  SoundLocalizer loc;
  loc.configure(params, test::aira3());
  const size_t blocks = x[0].size() / 1024;
  std::vector<const float*> ptrs(3);
  size_t b = 0;
  int64_t coherent = 0, analysed = 0;
  for (auto _ : state) {
    for (size_t c = 0; c < 3; ++c) ptrs[c] = x[c].data() + b * 1024;
    const auto r = loc.process(ptrs, 1024, static_cast<double>(b + 1) * 1024 / 48000.0);
    coherent += r.coherent;
    analysed += r.gate_open;
    benchmark::DoNotOptimize(r);
    b = (b + 1) % blocks;
  }
  state.counters["analysed_fraction"] = static_cast<double>(analysed) / static_cast<double>(state.iterations());
  state.counters["coherent_fraction"] = static_cast<double>(coherent) / static_cast<double>(state.iterations());
}

void BM_SoundLocalizerProcess(benchmark::State& state) {
  SoundLocParams p;
  p.gate.margin_db = 0.0;  // analyse every block: the worst case
  p.tracker.max_sources = static_cast<int>(state.range(0));
  run(state, p);
}
BENCHMARK(BM_SoundLocalizerProcess)->Arg(3)->Arg(4)->Unit(benchmark::kMicrosecond);

void BM_SoundLocalizerProcessDefaults(benchmark::State& state) { run(state, SoundLocParams{}); }
BENCHMARK(BM_SoundLocalizerProcessDefaults)->Unit(benchmark::kMicrosecond);

}  // namespace
