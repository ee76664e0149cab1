#pragma once
// Demucs and DemucsMix written with libtorch modules so that their parameter names are exactly
// the denoiser's state_dict keys (encoder.{i}.0.weight, lstm.lstm.weight_ih_l0, …).
#include <torch/torch.h>

#include <map>
#include <string>

#include "masa/enhancement/demucs.hpp"

namespace masa::training {

torch::Tensor upsample2(const torch::Tensor& x);    // (B, C, T) → (B, C, 2T)
torch::Tensor downsample2(const torch::Tensor& x);  // (B, C, T) → (B, C, ceil(T/2))

struct BLstmImpl : torch::nn::Module {
  BLstmImpl(int dim, int layers, bool bi);
  torch::Tensor forward(const torch::Tensor& x);  // (T, B, dim)
  torch::nn::LSTM lstm{nullptr};
  torch::nn::Linear linear{nullptr};
};
TORCH_MODULE(BLstm);

struct DemucsTorchImpl : torch::nn::Module {
  // arch: enhancement::kArchDemucs or kArchDemucsMix.
  DemucsTorchImpl(const enhancement::DemucsConfig& c, std::string arch);
  // Demucs: (B, chin, T) → (B, chout, T). DemucsMix: forward_mix.
  torch::Tensor forward(const torch::Tensor& mix);
  // (target, interference) (B, 1, T) each → (speech, noise).
  std::pair<torch::Tensor, torch::Tensor> forward_mix(const torch::Tensor& m, const torch::Tensor& q);
  // The denoiser's one-time weight rescaling of every (transposed) convolution.
  void rescale_convs(double reference);
  std::map<std::string, nn::Tensor> state() const;  // fp32 copies under the official names

  enhancement::DemucsConfig cfg;
  std::string arch;
  torch::nn::ModuleList encoder{nullptr}, decoder{nullptr}, encoder_int{nullptr}, decoder_int{nullptr};
  BLstm lstm{nullptr};

};
TORCH_MODULE(DemucsTorch);

}  // namespace masa::training
