#pragma once
// Labelled windows for the quality estimator (docs/training.md §8.4): 3-s windows of what the
// onlinesqa agent will hear — beamformer outputs steered 0–30° off the target, the enhancers'
// outputs on them, the raw reference mic, and the clean image with added noise — each labelled
// with its intrusive STOI and SI-SDR against the target's reverberant image (libs/metrics).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "example_pool.hpp"

namespace masa::training {

struct QualityDatasetOptions {
  ExampleOptions examples;  // the steering error is drawn here per variant, not by the example
  std::filesystem::path demucs_model, demucsmix_model;  // empty = skip that enhancer
  int window = 48128;          // samples (MASA's 3.008 s)
  int hop = 24000;             // between windows of one signal
  double min_speech = 0.75;    // of the window (the runtime gate)
  int steering_errors = 3;     // per scene; the first is 0°, the others |e| ~ U(0, max)
  double max_steering_error_deg = 30.0;
  double noisy_snr_min_db = -5, noisy_snr_max_db = 30;
  double si_sdr_clip_min = -20, si_sdr_clip_max = 40;
  int block = 8192;  // enhancer block, as the agents run it
};

struct QualityWindow {
  std::vector<float> samples;
  double stoi = 0, si_sdr_db = 0;  // labels (SI-SDR clipped)
  std::string kind;                // beam, demucs, demucsmix, mic, noisy, clean
  double steering_error_deg = 0;   // beam-derived kinds only
  uint64_t scene_seed = 0;
};

// The windows of one scene (all variants). Deterministic in seed.
std::vector<QualityWindow> quality_windows(const QualityDatasetOptions& o, uint64_t seed,
                                           const sim::SignalProvider& provider);

// Windows of scenes [0, scenes) of stream `stream`, on `threads` threads, in scene order.
std::vector<QualityWindow> quality_dataset(const QualityDatasetOptions& o, uint64_t seed, uint64_t stream,
                                           size_t scenes, int threads, const ProviderFactory& providers);

// Spearman rank correlation (average ranks for ties) and Pearson correlation.
double spearman(const std::vector<double>& a, const std::vector<double>& b);
double pearson(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace masa::training
