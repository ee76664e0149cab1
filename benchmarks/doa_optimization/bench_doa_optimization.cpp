// Cost of the doaoptimizer's message handlers (what runs in its callbacks): one /theta_est
// message and one optimization window with the merge on.
#include <benchmark/benchmark.h>

#include "masa/doa_optimization/doa_corrector.hpp"

namespace {

masa::doaopt::DoaCorrector started_corrector() {
  masa::doaopt::DoaCorrector c;
  c.configure({});
  c.reset(0.0);
  const float d[1] = {10.0f}, cf[1] = {8.0f};
  for (int k = 0; k < 10; ++k) c.on_estimates(d, cf, 0.2 * k);
  return c;
}

void BM_ThetaEstMessage(benchmark::State& state) {
  auto c = started_corrector();
  const float d[3] = {10.0f, -60.0f, 120.0f}, cf[3] = {8.0f, 5.0f, 4.0f};
  double t = 10.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.on_estimates(d, cf, t));
    t += 0.2;
  }
}
BENCHMARK(BM_ThetaEstMessage);

void BM_OptimizationWindow(benchmark::State& state) {
  auto c = started_corrector();
  const float d[1] = {10.0f}, cf[1] = {8.0f};
  double t = 10.0, q = 0.8;
  for (auto _ : state) {
    c.on_estimates(d, cf, t);  // keeps θ_est_hist full so the merge runs
    benchmark::DoNotOptimize(c.on_quality(q, t));
    q = q > 0.85 ? 0.8 : q + 0.01;
    t += 1.5;
  }
}
BENCHMARK(BM_OptimizationWindow);

}  // namespace
