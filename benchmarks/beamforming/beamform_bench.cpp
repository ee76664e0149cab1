// process() per 1024-sample block of the beamformers: the library call alone and the agent
// (library + 16 kHz resampling + message chunking), aira3 and larger arrays.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "far_field_scene.hpp"
#include "masa/beamforming/beamformer.hpp"
#include "masa/runtime/array_config.hpp"

namespace {

masa::ArrayGeometry array_of(int mics) {
  if (mics == 3) return masa::rt::load_array("aira3", MASA_SOURCE_DIR);
  masa::ArrayGeometry a;
  a.name = "circle";
  a.mics.push_back({0, 0, 0});
  for (int m = 1; m < mics; ++m) {
    const double p = 2 * M_PI * (m - 1) / (mics - 1);
    a.mics.push_back({0.1 * std::cos(p), 0.1 * std::sin(p), 0});
  }
  return a;
}

masa::test::Channels signal(const masa::ArrayGeometry& a) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.0f, 0.05f);
  std::vector<float> s(1024 * 64), n(1024 * 64);
  for (float& v : s) v = g(rng);
  for (float& v : n) v = g(rng);
  const masa::test::Channels parts[2] = {masa::test::far_field(a, s, 0.0), masa::test::far_field(a, n, 90.0)};
  return masa::test::mix(parts);
}

void BM_Library(benchmark::State& state) {
  const auto method = state.range(0) == 0 ? masa::beamforming::Method::PhaseMask : masa::beamforming::Method::Mvdr;
  const bool mix = state.range(1) != 0;
  const auto a = array_of(static_cast<int>(state.range(2)));
  const auto x = signal(a);
  masa::beamforming::Beamformer b;
  masa::beamforming::BeamformerParams p;
  p.method = method;
  p.interference = mix;
  b.configure(a, p);
  std::vector<float> t(1024), i(1024);
  std::vector<const float*> ptr(x.size());
  size_t blk = 0;
  for (auto _ : state) {
    for (size_t c = 0; c < x.size(); ++c) ptr[c] = x[c].data() + (blk % 60) * 1024;
    b.process(ptr, t, mix ? std::span<float>(i) : std::span<float>{});
    benchmark::DoNotOptimize(t.data());
    ++blk;
  }
}

void BM_Agent(benchmark::State& state) {
  static const char* types[] = {"beamformphase", "beamformphasemix", "beamformmvdr", "beamformmvdrmix"};
  const auto a = array_of(3);
  const auto x = signal(a);
  masa::test::AgentDriver d(types[state.range(0)], 3, &a);
  d.stream.resize(2);
  for (auto& c : d.stream) c.reserve(1 << 24);
  std::vector<const float*> ptr(x.size());
  size_t blk = 0;
  for (auto _ : state) {
    for (size_t c = 0; c < x.size(); ++c) ptr[c] = x[c].data() + (blk % 60) * 1024;
    d.step(ptr);
    ++blk;
    if (d.stream[0].size() > (1 << 23)) {
      state.PauseTiming();
      for (auto& c : d.stream) c.clear();
      state.ResumeTiming();
    }
  }
  state.SetLabel(types[state.range(0)]);
}

// Re-steering at a block boundary (what a /theta costs the next process()).
void BM_Steer(benchmark::State& state) {
  const auto a = array_of(static_cast<int>(state.range(0)));
  masa::beamforming::Beamformer b;
  b.configure(a, {});
  double theta = 0.0;
  for (auto _ : state) {
    theta = theta > 170.0 ? -170.0 : theta + 1.0;
    b.steer(theta);
    benchmark::DoNotOptimize(b.steering().weights(0).data());
  }
}

}  // namespace

BENCHMARK(BM_Steer)->ArgName("mics")->Arg(3)->Arg(16)->Unit(benchmark::kMicrosecond);

// Args: method (0 phase, 1 mvdr), mix, mics.
BENCHMARK(BM_Library)
    ->ArgNames({"mvdr", "mix", "mics"})
    ->Args({0, 0, 3})
    ->Args({0, 1, 3})
    ->Args({1, 0, 3})
    ->Args({1, 1, 3})
    ->Args({0, 0, 8})
    ->Args({1, 0, 8})
    ->Args({0, 0, 16})
    ->Args({1, 0, 16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Agent)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
