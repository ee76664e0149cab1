// LstmMask streaming compute per second of 16 kHz audio (counter s_per_s), one thread, in
// 1024-sample messages as the agent gets them, random weights of the shipped sizes.
#include <benchmark/benchmark.h>

#include <random>

#include "masa/enhancement/lstm_mask.hpp"

using namespace masa;

namespace {
constexpr int kChunk = 1024;

void lstm_mask(benchmark::State& state, int inputs, int hidden, int layers, int gains = 1) {
  enhancement::LstmMaskConfig c;
  c.inputs = inputs;
  c.gains = gains;
  c.hidden = hidden;
  c.layers = layers;
  nn::SafeTensors st;
  st.mutable_tensors() = enhancement::lstm_mask_random_state(c, 5);
  st.mutable_metadata() = c.to_metadata();
  const auto w = enhancement::LstmMaskWeights::load(st);
  enhancement::LstmMask m;
  m.configure(w, kChunk);
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(kChunk), q(kChunk), y(kChunk);
  for (auto& v : x) v = g(rng);
  for (auto& v : q) v = g(rng);
  for (auto _ : state) {
    m.process(x, inputs == 2 ? std::span<const float>(q) : std::span<const float>(), y);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["s_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kChunk / 16000.0,
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(nn::kernel_name());
}
}  // namespace

static void BM_LstmMask_H192_L2(benchmark::State& s) { lstm_mask(s, 1, 192, 2); }
static void BM_LstmMaskMix_H192_L2(benchmark::State& s) { lstm_mask(s, 2, 192, 2); }
static void BM_LstmMaskMix2Gains_H192_L2(benchmark::State& s) { lstm_mask(s, 2, 192, 2, 2); }
static void BM_LstmMask_H256_L2(benchmark::State& s) { lstm_mask(s, 1, 256, 2); }
BENCHMARK(BM_LstmMask_H192_L2)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_LstmMaskMix_H192_L2)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_LstmMaskMix2Gains_H192_L2)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_LstmMask_H256_L2)->Unit(benchmark::kMillisecond)->MinTime(1.0);
