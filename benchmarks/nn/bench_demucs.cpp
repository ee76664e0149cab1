// Engine compute per second of 16 kHz audio (counter s_per_s), one thread, random weights of the
// real sizes: MASA-style offline blocks of 0.512 s (8192 samples), and the streams (DemucsStream,
// as the agents run by default) in chunks of the benchmark's argument.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/demucs_stream.hpp"

using namespace masa;
using enhancement::DemucsConfig;

namespace {
constexpr int kBlock = 8192;

DemucsConfig cfg(int H, int L, int R) {
  DemucsConfig c;
  c.hidden = H;
  c.depth = L;
  c.resample = R;
  return c;
}

nn::SafeTensors file_of(const DemucsConfig& c, const char* arch) {
  nn::SafeTensors st;
  st.mutable_tensors() = enhancement::demucs_random_state(c, arch, 5);
  st.mutable_metadata() = c.to_metadata();
  st.mutable_metadata()["architecture"] = arch;
  return st;
}

std::vector<float> signal(int n) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(static_cast<size_t>(n));
  for (auto& v : x) v = g(rng);
  return x;
}

void seconds_per_second(benchmark::State& state, int samples = kBlock) {
  state.counters["s_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * samples / 16000.0,
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void demucs(benchmark::State& state, const DemucsConfig& c) {
  const auto st = file_of(c, enhancement::kArchDemucs);
  const auto w = enhancement::DemucsWeights::load(st);
  enhancement::Demucs d;
  d.configure(w, kBlock);
  const auto x = signal(kBlock);
  std::vector<float> y(kBlock);
  for (auto _ : state) {
    d.process(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  seconds_per_second(state);
  state.SetLabel(nn::kernel_name());
}

void demucsmix(benchmark::State& state, const DemucsConfig& c) {
  const auto st = file_of(c, enhancement::kArchDemucsMix);
  const auto w = enhancement::DemucsMixWeights::load(st);
  enhancement::DemucsMix d;
  d.configure(w, kBlock);
  const auto x = signal(kBlock), q = signal(kBlock);
  std::vector<float> y(kBlock);
  for (auto _ : state) {
    d.process(x, q, y, {});  // speech only, as the agent runs it
    benchmark::DoNotOptimize(y.data());
  }
  seconds_per_second(state);
  state.SetLabel(nn::kernel_name());
}

// The state runs on across iterations: every iteration is the next chunk of one long stream.
void demucs_stream(benchmark::State& state, const DemucsConfig& c) {
  const int chunk = static_cast<int>(state.range(0));
  const auto st = file_of(c, enhancement::kArchDemucs);
  const auto w = enhancement::DemucsWeights::load(st);
  enhancement::DemucsStream d;
  d.configure(w, chunk);
  const auto x = signal(chunk);
  std::vector<float> y(static_cast<size_t>(chunk));
  for (auto _ : state) {
    d.process(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  seconds_per_second(state, chunk);
  state.SetLabel(nn::kernel_name());
}

void demucsmix_stream(benchmark::State& state, const DemucsConfig& c) {
  const int chunk = static_cast<int>(state.range(0));
  const auto st = file_of(c, enhancement::kArchDemucsMix);
  const auto w = enhancement::DemucsMixWeights::load(st);
  enhancement::DemucsMixStream d;
  d.configure(w, chunk);
  const auto x = signal(chunk), q = signal(chunk);
  std::vector<float> y(static_cast<size_t>(chunk));
  for (auto _ : state) {
    d.process(x, q, y);
    benchmark::DoNotOptimize(y.data());
  }
  seconds_per_second(state, chunk);
  state.SetLabel(nn::kernel_name());
}
}  // namespace

static void BM_Demucs_dns48(benchmark::State& s) { demucs(s, cfg(48, 5, 4)); }
static void BM_Demucs_dns64(benchmark::State& s) { demucs(s, cfg(64, 5, 4)); }
static void BM_Demucs_H16_L4_R1(benchmark::State& s) { demucs(s, cfg(16, 4, 1)); }
static void BM_Demucs_H24_L4_R1(benchmark::State& s) { demucs(s, cfg(24, 4, 1)); }
static void BM_Demucs_H16_L5_R4(benchmark::State& s) { demucs(s, cfg(16, 5, 4)); }
static void BM_DemucsMix_H16_L4_R1(benchmark::State& s) { demucsmix(s, cfg(16, 4, 1)); }
static void BM_DemucsMix_H24_L4_R1(benchmark::State& s) { demucsmix(s, cfg(24, 4, 1)); }
BENCHMARK(BM_Demucs_dns48)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Demucs_dns64)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Demucs_H16_L4_R1)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_Demucs_H24_L4_R1)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_Demucs_H16_L5_R4)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_DemucsMix_H16_L4_R1)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_DemucsMix_H24_L4_R1)->Unit(benchmark::kMillisecond)->MinTime(1.0);

static void BM_DemucsStream_H16_L4_R1(benchmark::State& s) { demucs_stream(s, cfg(16, 4, 1)); }
static void BM_DemucsStream_dns48(benchmark::State& s) { demucs_stream(s, cfg(48, 5, 4)); }
static void BM_DemucsMixStream_H16_L4_R1(benchmark::State& s) { demucsmix_stream(s, cfg(16, 4, 1)); }
BENCHMARK(BM_DemucsStream_H16_L4_R1)->Arg(1024)->Arg(8192)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_DemucsStream_dns48)->Arg(8192)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DemucsMixStream_H16_L4_R1)->Arg(1024)->Arg(8192)->Unit(benchmark::kMillisecond)->MinTime(1.0);
