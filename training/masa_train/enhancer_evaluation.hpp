#pragma once
// Scores a trained enhancer the way the agents run it: the project's engine (not libtorch) on
// beamformer output steered at the target, against the target's reverberant image. Demucs runs
// on consecutive blocks with no state carried between them (the reference's way); LstmMask
// streams in chunks of `block` samples with its state carried, its latency removed. Reports
// SI-SDR and STOI in and out, overall and by scene kind (speech interferers 0, 1, 2; urban).
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "training_example.hpp"

namespace masa::training {

struct EnhancerEvaluationOptions {
  std::filesystem::path model;  // demucs or demucsmix safetensors
  int block = 8192;             // samples per model call (the agents' input_length 0.512 s)
  float dry = 0.0f;             // output = dry·input + (1 − dry)·estimate, as the agents' parameter
  bool streaming = true;        // Demucs models: as a stream, as the agents run them (false: independent blocks)
};

// Runs the model over every example; the examples must carry the interference beam for demucsmix.
// Returns per-example rows and the means (and the improvement) under "mean".
nlohmann::json evaluate_enhancer(const EnhancerEvaluationOptions& options, const std::vector<TrainingExample>& set);

// The ceiling of any STFT gain model on these examples: the oracle gain min(|clean| / |beam|,
// max_gain) per bin of the LstmMask's frames (512, sqrt-Hann, hop 256), applied to the beam.
// Same result layout as evaluate_enhancer (model = "oracle gain ≤ max_gain").
nlohmann::json evaluate_oracle_gain(const std::vector<TrainingExample>& set, double max_gain);

// Mic 0 unprocessed, scored as if it were the enhancer's output: what the beam costs or gives
// against the metric's reference (the target's image at mic 0). Same result layout.
nlohmann::json evaluate_reference_mic(const std::vector<TrainingExample>& set);

// The engine's enhancement of one example, in chunks of block samples (empty interference for
// mono models), aligned with the input. streaming: Demucs models as the agents run them by
// default (state carried across chunks); false: independent blocks, as the reference.
std::vector<float> enhance_blocks(const std::filesystem::path& model, const std::vector<float>& target,
                                  const std::vector<float>& interference, int block, float dry = 0.0f,
                                  bool streaming = true);

}  // namespace masa::training
