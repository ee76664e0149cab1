#pragma once
// Labelled windows for the quality estimator (docs/training.md §8.4): 3-s windows of what the
// onlinesqa agent will hear — beamformer outputs steered 0–30° off the target, the enhancers'
// outputs on them, the raw reference mic, and the clean image with added noise — each labelled
// with its intrusive STOI and SI-SDR against the target's reverberant image (libs/metrics).
// Windows of the same speech, kind and start that differ only in the steering form a group: the
// ranking loss compares the members of a group (what the DOA optimizer needs the estimate for).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "example_pool.hpp"

namespace masa::training {

struct QualityDatasetOptions {
  ExampleOptions examples;  // the steering error is drawn here per variant, not by the example
  // Enhancers whose outputs are labelled too (any enhancer architecture; a window's kind is the
  // model's architecture name). Two-input models get the interference beam.
  std::vector<std::filesystem::path> enhancers;
  int window = 48128;          // samples (MASA's 3.008 s)
  int hop = 24000;             // between windows of one signal
  double min_speech = 0.75;    // of the window (the runtime gate)
  int steering_errors = 3;     // per scene; the first is 0°, the others |e| ~ U(0, max)
  double max_steering_error_deg = 30.0;
  // When not empty: these signed offsets (degrees) instead of the random errors above, each but 0°
  // moved by up to ±steering_jitter_deg per scene so the estimator does not see a fixed grid.
  std::vector<double> steering_offsets_deg;
  double steering_jitter_deg = 1.0;
  double noisy_snr_min_db = -5, noisy_snr_max_db = 30;
  double si_sdr_clip_min = -20, si_sdr_clip_max = 40;
  int block = 8192;  // enhancer block, as the agents run it
};

struct QualityWindow {
  std::vector<float> samples;
  double stoi = 0, si_sdr_db = 0;  // labels (SI-SDR clipped)
  std::string kind;                // beam, an enhancer's architecture, mic, noisy, clean
  double steering_error_deg = 0;   // beam-derived kinds only
  uint64_t scene_seed = 0;
  size_t start = 0;                // first sample in its signal
  bool steered() const { return kind != "mic" && kind != "noisy" && kind != "clean"; }
};

// The grid of training offsets: 0, then ±2.5, ±5, ±7.5, ±10, ±15, ±20, ±30 (denser near 0°,
// where the optimizer has to tell small errors apart).
std::vector<double> default_training_offsets();

// Groups of windows that differ only in the steering (same scene, kind and start), each with two
// members or more, members in input order.
std::vector<std::vector<size_t>> steering_groups(const std::vector<QualityWindow>& windows);

// The windows of one scene (all variants). Deterministic in seed.
std::vector<QualityWindow> quality_windows(const QualityDatasetOptions& o, uint64_t seed,
                                           const sim::SignalProvider& provider);

// Windows of scenes [0, scenes) of stream `stream`, on `threads` threads, in scene order.
std::vector<QualityWindow> quality_dataset(const QualityDatasetOptions& o, uint64_t seed, uint64_t stream,
                                           size_t scenes, int threads, const ProviderFactory& providers);

// Spearman rank correlation (average ranks for ties) and Pearson correlation.
double spearman(const std::vector<double>& a, const std::vector<double>& b);
double pearson(const std::vector<double>& a, const std::vector<double>& b);

// Mean Spearman within the groups of three windows or more (pred and truth indexed by window).
double mean_group_spearman(const std::vector<std::vector<size_t>>& groups, const std::vector<double>& pred,
                           const std::vector<double>& truth);

}  // namespace masa::training
