#pragma once
// Training of the QE-S quality estimator (docs/training.md §8.4) on labelled windows
// (quality_dataset.hpp): L1 on STOI plus L1 on the scaled SI-SDR, plus a pairwise ranking loss
// between windows that differ only in the steering; Adam; validation on held-out scenes (MAE,
// Pearson, Spearman, and the same within steering groups); best-model export.
#include <filesystem>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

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
  // Ranking: per step, rank_groups steering groups of up to rank_members windows each are added to
  // the batch; loss += rank_weight · mean logistic loss over their ordered pairs (both metrics).
  double rank_weight = 0.0;
  int rank_groups = 4, rank_members = 6;
  // The best checkpoint: "loss" (validation L1) or "steered-spearman" (1 − the mean of the
  // Spearman of both metrics over the steered windows) or "within-spearman" (1 − the mean Spearman
  // within one window's steerings: the sign of a difference between nearby steerings of the same
  // speech, which is what the DOA optimizer follows).
  std::string select_by = "loss";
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

// Mean over pairs (i, j) of one group with label_i > label_j + margin of
// log(1 + exp(−(pred_i − pred_j) / scale)): small when the estimate orders the steerings as the
// truth does. Zero when no pair qualifies.
torch::Tensor pairwise_rank_loss(const torch::Tensor& pred, const torch::Tensor& label, double margin, double scale);

// Scores predictions against labels: MAE, Pearson and Spearman for both metrics.
nlohmann::json quality_scores(const std::vector<double>& stoi_pred, const std::vector<double>& stoi_true,
                              const std::vector<double>& sdr_pred, const std::vector<double>& sdr_true);

}  // namespace masa::training
