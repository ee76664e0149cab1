// onlinesqa's costs: QE-S on one 3 s window (one thread), the response path from a window's
// handoff to its result being ready for publication (worker wake + estimate), and the VAD per
// 10 ms frame. Random QE-S weights: the cost does not depend on their values.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "masa/quality_estimation/qe_small.hpp"
#include "masa/voice_activity/voice_activity_detector.hpp"
#include "masa/runtime/deferred_work.hpp"
#include "onlinesqa/quality_estimator.hpp"

using namespace masa;

namespace {
constexpr int kWindow = 48000;  // 3 s at 16 kHz

std::vector<float> test_window() {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 0.05f);
  std::vector<float> x(kWindow);
  for (int i = 0; i < kWindow; ++i) x[static_cast<size_t>(i)] = 0.2f * std::sin(0.03f * static_cast<float>(i)) + g(rng);
  return x;
}

quality::QeSmallWeights random_weights() {
  nn::SafeTensors st;
  st.mutable_tensors() = quality::qe_small_random_state(1);
  st.mutable_metadata() = quality::qe_small_metadata();
  return quality::QeSmallWeights::load(st);
}

// The agent's own qe-small estimator, loaded the way the agent loads it.
std::unique_ptr<agents::sqa::QualityEstimator> agent_estimator() {
  const auto p = std::filesystem::temp_directory_path() / "bench_onlinesqa_qe.safetensors";
  nn::write_safetensors(p, quality::qe_small_random_state(1), quality::qe_small_metadata());
  auto e = agents::sqa::load_quality_estimator(p);
  std::filesystem::remove(p);
  return e;
}
}  // namespace

static void BM_QeSmallWindow(benchmark::State& state) {
  const auto w = random_weights();
  quality::QeSmall m;
  m.configure(w, kWindow);
  const auto x = test_window();
  for (auto _ : state) benchmark::DoNotOptimize(m.process(x));
}
BENCHMARK(BM_QeSmallWindow)->Unit(benchmark::kMillisecond)->UseRealTime();

// Window handed to the live host's deferred work → result ready on the agent's side (what
// onlinesqa adds to a window's response time before the host's block boundary).
static void BM_OnlineSqaHandoffToResult(benchmark::State& state) {
  auto est = agent_estimator();
  est->prepare(kWindow);
  std::vector<std::vector<float>> slots(4, std::vector<float>(kWindow));
  std::vector<agents::sqa::WindowQuality> results(4);
  auto work = rt::make_threaded_work();
  work->start([&](int s) { results[static_cast<size_t>(s)] = est->estimate(slots[static_cast<size_t>(s)]); }, 4);
  const auto x = test_window();
  for (auto _ : state) {
    const int s = work->free_slot();
    std::copy(x.begin(), x.end(), slots[static_cast<size_t>(s)].begin());
    work->submit(0);
    rt::DeferredWork::Poll p;
    while ((p = work->poll(0, 0)).slot < 0) {
    }
    benchmark::DoNotOptimize(results[static_cast<size_t>(p.slot)]);
    work->release();
  }
  work->stop();
}
BENCHMARK(BM_OnlineSqaHandoffToResult)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_VadFrame(benchmark::State& state) {
  vad::VoiceActivityDetector v;
  v.configure({});
  const auto x = test_window();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(v.process({x.data() + i, 160}));
    i = (i + 160) % (x.size() - 160);
  }
}
BENCHMARK(BM_VadFrame)->Unit(benchmark::kMicrosecond);
