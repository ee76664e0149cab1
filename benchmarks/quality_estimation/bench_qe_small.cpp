// QE-S engine time per 3-s window (48128 samples at 16 kHz, MASA's onlinesqa window), one thread,
// random weights of the real sizes. Target ≤ 15 ms (docs/quality_estimation.md). The counter
// GMAC_per_s uses the ≈31 M multiply-accumulates of one window.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "masa/quality_estimation/qe_small.hpp"

using namespace masa;

namespace {
// Multiply-accumulates of one 48128-sample window: mel (sparse), conv1, conv2, both GRU
// directions (input and recurrent products), both attention projections and heads.
double window_macs() {
  const double F = 301, F2 = 151;
  return F * 96 * 64 * 5 + F2 * 96 * 96 * 5 + 2 * F2 * 192 * (96 + 64) + 2 * F2 * 64 * 128 + 2 * (128 * 64 + 64);
}

void window_48128(benchmark::State& state) {
  nn::SafeTensors st;
  st.mutable_tensors() = quality::qe_small_random_state(5);
  st.mutable_metadata() = quality::qe_small_metadata();
  const auto w = quality::QeSmallWeights::load(st);
  quality::QeSmall qe;
  qe.configure(w, 48128);
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(48128);
  for (auto& v : x) v = g(rng);
  for (auto _ : state) benchmark::DoNotOptimize(qe.process(x));
  state.counters["GMAC_per_s"] =
      benchmark::Counter(window_macs() * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(window_48128)->Unit(benchmark::kMillisecond);
}  // namespace
