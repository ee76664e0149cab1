#pragma once
// Training of the QE-S quality estimator (docs/training.md §8.4) on labelled windows
// (quality_dataset.hpp): L1 on STOI plus L1 on the scaled SI-SDR, Adam, batches of 32,
// validation on held-out scenes (MAE, Pearson, Spearman), best-model export.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "quality_dataset.hpp"
#include "training_run.hpp"

namespace masa::training {

struct QualityTrainingOptions {
  QualityDatasetOptions data;
  size_t train_scenes = 600, validation_scenes = 60;
  RunBudget budget;  // steps = batches
  std::filesystem::path out;
  bool resume = false;
  uint64_t seed = 2036;
  int threads = 2;
  int render_threads = 2;
  int batch = 32;
  double learning_rate = 1e-3;
  int log_every = 20;
  int validate_every = 200;
};

struct QualityTrainingResult {
  int64_t steps = 0;
  double wall_s = 0;
  size_t train_windows = 0, validation_windows = 0;
  double best_validation_loss = 0;
  int64_t best_step = 0;
  nlohmann::json best_validation;
};

QualityTrainingResult train_quality(const QualityTrainingOptions& o, const ProviderFactory& providers);

// Scores predictions against labels: MAE, Pearson and Spearman for both metrics.
nlohmann::json quality_scores(const std::vector<double>& stoi_pred, const std::vector<double>& stoi_true,
                              const std::vector<double>& sdr_pred, const std::vector<double>& sdr_true);

}  // namespace masa::training
