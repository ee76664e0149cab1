#pragma once
// Official denoiser checkpoints (dns48, dns64, master64, MASA's best.th) → our safetensors.
// Hyper-parameters come from the package kwargs when the file has them; a bare state_dict (the hub
// files) has no kwargs, so they are inferred from the tensor shapes, except stride and resample
// which the weights cannot show: those default to the pretrained models' 4 and 4.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "masa/enhancement/demucs.hpp"
#include "masa/nn/torch_checkpoint.hpp"

namespace masa::enhancement {

struct ConvertOptions {
  std::optional<int> stride, resample;  // override (needed only for non-default bare state_dicts)
  std::optional<int> sample_rate;
  std::string source;  // recorded in the metadata (e.g. the input file name)
};

struct ConvertedModel {
  std::string architecture;  // kArchDemucs or kArchDemucsMix
  DemucsConfig config;
  std::map<std::string, nn::Tensor> tensors;
  std::map<std::string, std::string> metadata;
  std::vector<std::string> ignored;  // tensors of the checkpoint that the architecture does not use
};

// Throws nn::WeightError naming the tensor that is missing or has the wrong shape.
ConvertedModel convert_denoiser_checkpoint(const nn::TorchCheckpoint& ck, const ConvertOptions& opt);

}  // namespace masa::enhancement
