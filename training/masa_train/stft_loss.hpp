#pragma once
// The denoiser's multi-resolution STFT loss (specs/models.md §1.12): spectral convergence and
// log-magnitude distance averaged over three resolutions, and the waveform L1 beside it.
#include <torch/torch.h>

namespace masa::training {

struct StftLoss {
  torch::Tensor sc, mag;  // each averaged over the resolutions
};

// estimate, reference: (B, 1, T) or (B, T).
StftLoss multi_resolution_stft_loss(const torch::Tensor& estimate, const torch::Tensor& reference);

struct EnhancerLossWeights {
  double factor_sc = 0.5;
  double factor_mag = 0.5;
};

// L1 + factor_sc·SC + factor_mag·LM.
torch::Tensor enhancer_loss(const torch::Tensor& estimate, const torch::Tensor& reference,
                            const EnhancerLossWeights& w);

}  // namespace masa::training
