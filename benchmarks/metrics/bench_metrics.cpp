// Metric costs on 30 s at 16 kHz (targets: STOI <= 50 ms, SDR with 512 taps <= 2 s, one core), and
// PESQ on 10 s at 16 kHz (target <= 50 ms, one core).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "masa/metrics/bss_eval.hpp"
#include "masa/metrics/octave_resample.hpp"
#include "masa/metrics/pesq.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"

namespace {

constexpr int kRate = 16000;
constexpr size_t kSamples = 30 * kRate;

// A modulated harmonic signal (speech-like level changes) and a noisy copy of it.
struct Pair {
  std::vector<float> clean, noisy;
  Pair() : clean(kSamples), noisy(kSamples) {
    std::mt19937 rng(1);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (size_t i = 0; i < kSamples; ++i) {
      const double t = static_cast<double>(i) / kRate;
      const double env = std::pow(std::sin(M_PI * 3.0 * t), 2);
      double v = 0;
      for (int h = 1; h < 20; ++h) v += std::sin(2 * M_PI * 130.0 * h * t) / h;
      clean[i] = static_cast<float>(0.2 * env * v);
      noisy[i] = clean[i] + 0.05f * g(rng);
    }
  }
};

const Pair& pair() {
  static const Pair p;
  return p;
}

void BM_Stoi30s16k(benchmark::State& state) {
  const auto& p = pair();
  for (auto _ : state) benchmark::DoNotOptimize(masa::metrics::stoi(p.clean, p.noisy, kRate));
}
BENCHMARK(BM_Stoi30s16k)->Unit(benchmark::kMillisecond);

void BM_Estoi30s16k(benchmark::State& state) {
  const auto& p = pair();
  for (auto _ : state) benchmark::DoNotOptimize(masa::metrics::estoi(p.clean, p.noisy, kRate));
}
BENCHMARK(BM_Estoi30s16k)->Unit(benchmark::kMillisecond);

void BM_OctaveResample30s16kTo10k(benchmark::State& state) {
  const auto& p = pair();
  const std::vector<double> x(p.clean.begin(), p.clean.end());
  for (auto _ : state) benchmark::DoNotOptimize(masa::metrics::octave_resample(x, 5, 8));
}
BENCHMARK(BM_OctaveResample30s16kTo10k)->Unit(benchmark::kMillisecond);

void BM_Sdr512Taps30s16k(benchmark::State& state) {
  const auto& p = pair();
  for (auto _ : state) benchmark::DoNotOptimize(masa::metrics::bss_eval_sdr(p.clean, p.noisy, 512));
}
BENCHMARK(BM_Sdr512Taps30s16k)->Unit(benchmark::kMillisecond);

void BM_SiSdr30s16k(benchmark::State& state) {
  const auto& p = pair();
  for (auto _ : state) benchmark::DoNotOptimize(masa::metrics::si_sdr(p.clean, p.noisy));
}
BENCHMARK(BM_SiSdr30s16k)->Unit(benchmark::kMillisecond);

// 10 s of syllables (harmonics under a 2.5 Hz envelope, a pause every fourth beat) and a copy
// 5 ms later with noise at about 20 dB SNR: speech-like for PESQ's utterance search.
struct PesqPair {
  static constexpr size_t kLength = 10 * kRate;
  std::vector<float> ref, deg;
  PesqPair() : ref(kLength), deg(kLength) {
    std::mt19937 rng(2);
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (size_t i = 0; i < kLength; ++i) {
      const double t = static_cast<double>(i) / kRate;
      const bool pause = static_cast<int>(t * 2.5) % 4 == 3;
      const double env = pause ? 0.0 : std::pow(std::sin(M_PI * 2.5 * t), 2);
      double v = 0;
      for (int h = 1; h < 30; ++h) v += std::sin(2 * M_PI * (110.0 + 20.0 * std::sin(t)) * h * t) / h;
      ref[i] = static_cast<float>(0.1 * env * v);
    }
    for (size_t i = 0; i < kLength; ++i) deg[i] = (i >= 80 ? ref[i - 80] : 0.0f) + 0.005f * g(rng);
  }
};

const PesqPair& pesq_pair() {
  static const PesqPair p;
  return p;
}

void BM_PesqWideband10s16k(benchmark::State& state) {
  const auto& p = pesq_pair();
  for (auto _ : state)
    benchmark::DoNotOptimize(masa::metrics::pesq(p.ref, p.deg, kRate, masa::metrics::PesqMode::wideband));
}
BENCHMARK(BM_PesqWideband10s16k)->Unit(benchmark::kMillisecond);

void BM_PesqNarrowband10s16k(benchmark::State& state) {
  const auto& p = pesq_pair();
  for (auto _ : state)
    benchmark::DoNotOptimize(masa::metrics::pesq(p.ref, p.deg, kRate, masa::metrics::PesqMode::narrowband));
}
BENCHMARK(BM_PesqNarrowband10s16k)->Unit(benchmark::kMillisecond);

}  // namespace
