// libtorch on the same models as benchmarks/nn (one thread, 0.512-s blocks at 16 kHz):
// seconds of compute per second of audio in the counter "s_per_s".
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "demucs_torch.hpp"

using masa::enhancement::DemucsConfig;

namespace {
DemucsConfig cfg(int H, int L, int R) {
  DemucsConfig c;
  c.hidden = H;
  c.depth = L;
  c.resample = R;
  return c;
}

void run(benchmark::State& state, const DemucsConfig& c, const char* arch) {
  torch::set_num_threads(1);
  torch::NoGradGuard ng;
  torch::manual_seed(1);
  masa::training::DemucsTorch m(c, arch);
  m->eval();
  const int n = 8192;
  auto x = torch::randn({1, 1, n}) * 0.1;
  auto q = torch::randn({1, 1, n}) * 0.1;
  for (auto _ : state) {
    if (std::string(arch) == "demucsmix") {
      auto y = m->forward_mix(x, q);
      benchmark::DoNotOptimize(y.first.data_ptr());
    } else {
      auto y = m->forward(x);
      benchmark::DoNotOptimize(y.data_ptr());
    }
  }
  state.counters["s_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * n / 16000.0,
                                                 benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
}  // namespace

static void BM_Torch_Demucs_dns48(benchmark::State& s) { run(s, cfg(48, 5, 4), "demucs"); }
static void BM_Torch_Demucs_H16_L4_R1(benchmark::State& s) { run(s, cfg(16, 4, 1), "demucs"); }
static void BM_Torch_DemucsMix_H16_L4_R1(benchmark::State& s) { run(s, cfg(16, 4, 1), "demucsmix"); }
BENCHMARK(BM_Torch_Demucs_dns48)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Torch_Demucs_H16_L4_R1)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_Torch_DemucsMix_H16_L4_R1)->Unit(benchmark::kMillisecond)->MinTime(1.0);
