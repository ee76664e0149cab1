// One freqselect prediction on one core: MFCC features of a 1.984 s window (49 frames of
// 1024, 128 mels, 12 coefficients) and the RBF SVM with the shipped model.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "masa/classification/urban_classifier.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

namespace cl = masa::classification;

namespace {
struct Fixture {
  cl::UrbanClassifier model = cl::UrbanClassifier::load(std::filesystem::path(MASA_SOURCE_DIR) / "models" / "urban-svm.model");
  cl::WindowToFeatures features;
  std::vector<float> window, feat, scores;
  Fixture() {
    features.configure(model.feature_params());
    window = masa::urban::synthesize(masa::urban::UrbanClass::car_horn, 93 * 1024 / 48000.0, 48000, 1).samples;
    window.resize(static_cast<size_t>(model.feature_params().window_samples));
    feat.resize(features.feature_count());
    scores.resize(model.classes().size());
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}
}  // namespace

static void BM_Prediction(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    f.features.compute(f.window, f.feat);
    benchmark::DoNotOptimize(f.model.predict(f.feat, f.scores));
  }
  state.counters["support_vectors"] = static_cast<double>(f.model.support_vectors());
}
BENCHMARK(BM_Prediction)->Unit(benchmark::kMicrosecond);

static void BM_Features(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    f.features.compute(f.window, f.feat);
    benchmark::DoNotOptimize(f.feat.data());
  }
}
BENCHMARK(BM_Features)->Unit(benchmark::kMicrosecond);

static void BM_Svm(benchmark::State& state) {
  auto& f = fixture();
  f.features.compute(f.window, f.feat);
  for (auto _ : state) benchmark::DoNotOptimize(f.model.predict(f.feat, f.scores));
}
BENCHMARK(BM_Svm)->Unit(benchmark::kMicrosecond);

static void BM_SvmThroughLibsvm(benchmark::State& state) {
  auto& f = fixture();
  f.features.compute(f.window, f.feat);
  for (auto _ : state) benchmark::DoNotOptimize(f.model.predict_with_libsvm(f.feat));
}
BENCHMARK(BM_SvmThroughLibsvm)->Unit(benchmark::kMicrosecond);
