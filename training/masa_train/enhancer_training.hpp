#pragma once
// Training of the demucs and demucsmix enhancers on beamformer output (docs/training.md §4,
// §8.2, §8.3): batches of random segments from the example pool, L1 + multi-resolution STFT
// loss (demucsmix: speech and noise terms), Adam, validation on held-out seeds, best-model export.
#include <cstdint>
#include <filesystem>
#include <string>

#include "example_pool.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "stft_loss.hpp"
#include "training_run.hpp"

namespace masa::training {

struct EnhancerTrainingOptions {
  std::string arch = enhancement::kArchDemucs;  // or kArchDemucsMix, kArchLstmMask, kArchLstmMaskMix
  enhancement::DemucsConfig model;                // demucs, demucsmix
  enhancement::LstmMaskConfig mask;               // lstmmask, lstmmaskmix (inputs follows arch)
  ExampleOptions examples;
  PoolOptions pool;
  RunBudget budget;
  std::filesystem::path out;
  bool resume = false;
  uint64_t seed = 2036;
  int threads = 2;  // torch intra-op threads
  int batch = 16;
  double segment_s = 2.0;
  double learning_rate = 1e-3;
  double grad_clip = 5.0;  // max gradient norm; 0 = off
  double remix_probability = 0.5;  // demucs only: pair each clean segment with another's residual
  double min_activity = 0.3;       // segments are re-drawn (up to 4 times) below this target speech share
  EnhancerLossWeights loss;
  int log_every = 10;
  int validate_every = 100;
  size_t validation_examples = 16;
};

struct EnhancerTrainingResult {
  int64_t steps = 0;
  double wall_s = 0.0;
  double audio_s = 0.0;  // of input audio seen by the model
  double best_validation_loss = 0.0;
  int64_t best_step = 0;
  nlohmann::json best_validation;  // loss, SI-SDR in/out at the best step
};

bool is_mix_arch(const std::string& arch);   // demucsmix, lstmmaskmix: read the interference beam
bool is_mask_arch(const std::string& arch);  // lstmmask, lstmmaskmix

// Throws std::invalid_argument for bad options (the message names the option).
EnhancerTrainingResult train_enhancer(const EnhancerTrainingOptions& options, const ProviderFactory& providers);

// The safetensors metadata of a trained enhancer (architecture + hyper-parameters + provenance).
std::map<std::string, std::string> enhancer_metadata(const EnhancerTrainingOptions& o, int64_t step);

}  // namespace masa::training
