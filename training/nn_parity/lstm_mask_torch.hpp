#pragma once
// The libtorch twin of the engine's LstmMask (libs/enhancement/lstm_mask.hpp): the same frames,
// features, running mean, layers and overlap-add, written with torch ops over whole signals so
// that it trains in batches; parameter names are the safetensors keys the engine loads.
#include <torch/torch.h>

#include <map>
#include <string>

#include "masa/enhancement/lstm_mask.hpp"

namespace masa::training {

struct LstmMaskTorchImpl : torch::nn::Module {
  explicit LstmMaskTorchImpl(const enhancement::LstmMaskConfig& c);
  // target m (and interference q for inputs = 2), (B, 1, T) or (B, T) → enhanced (B, 1, T),
  // aligned with the input: the engine's out[i + latency()] is this output's sample i.
  torch::Tensor forward(const torch::Tensor& m, const torch::Tensor& q = {});
  std::map<std::string, nn::Tensor> state() const;  // fp32 copies under the engine's names
  // Copies a state (e.g. lstm_mask_random_state) into the parameters.
  void load_state(const std::map<std::string, nn::Tensor>& s);

  enhancement::LstmMaskConfig cfg;
  torch::nn::Linear input{nullptr}, output{nullptr};
  torch::nn::LSTM lstm{nullptr};
};
TORCH_MODULE(LstmMaskTorch);

}  // namespace masa::training
