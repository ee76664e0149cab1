#pragma once
// Scores a trained enhancer the way the agents run it: the project's engine (not libtorch) on
// consecutive 0.512-s blocks with no state carried between them, on beamformer output steered
// at the target, against the target's reverberant image. Reports SI-SDR and STOI in and out.
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "training_example.hpp"

namespace masa::training {

struct EnhancerEvaluationOptions {
  std::filesystem::path model;  // demucs or demucsmix safetensors
  int block = 8192;             // samples per model call (the agents' input_length 0.512 s)
};

// Runs the model over every example; the examples must carry the interference beam for demucsmix.
// Returns per-example rows and the means (and the improvement) under "mean".
nlohmann::json evaluate_enhancer(const EnhancerEvaluationOptions& options, const std::vector<TrainingExample>& set);

// The engine's enhancement of one example, in blocks (empty interference for demucs).
std::vector<float> enhance_blocks(const std::filesystem::path& model, const std::vector<float>& target,
                                  const std::vector<float>& interference, int block);

}  // namespace masa::training
