// How long the scene simulator waits for its dry signals: 10 s of each urban class and 30 s
// of speech at 48 kHz (speech from a warm cache; the one-off decode is timed separately).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

namespace {

void BM_Synthesize10s48k(benchmark::State& state) {
  const auto c = masa::urban::all_classes()[static_cast<size_t>(state.range(0))];
  state.SetLabel(masa::urban::to_string(c));
  uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(masa::urban::synthesize(c, 10.0, 48000, seed++));
}
BENCHMARK(BM_Synthesize10s48k)->DenseRange(0, 5)->Unit(benchmark::kMillisecond);

void BM_SpeechStream30s48k(benchmark::State& state) {
  const masa::speech::SpeechCorpus corpus;
  corpus.prepare("en");
  uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(corpus.make_stream("en", 30.0, 48000, seed++));
}
BENCHMARK(BM_SpeechStream30s48k)->Unit(benchmark::kMillisecond);

void BM_SpeechCacheLoad(benchmark::State& state) {
  for (auto _ : state) {
    const masa::speech::SpeechCorpus corpus;
    corpus.prepare("en");
  }
}
BENCHMARK(BM_SpeechCacheLoad)->Unit(benchmark::kMillisecond)->Iterations(3);

// Cold: decode all of one voice's prompts with ffmpeg and write its cache.
void BM_SpeechDecodeVoice(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / ("masa-bench-cache-" + std::to_string(getpid()));
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    masa::speech::CorpusOptions o;
    o.cache_dir = dir;
    const masa::speech::SpeechCorpus corpus(o);
    corpus.prepare("en");
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SpeechDecodeVoice)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
