#pragma once
// The denoiser's multi-resolution STFT loss (docs/training.md §8.1): spectral convergence and
// log-magnitude distance averaged over three resolutions, and the waveform L1 beside it.
#include <torch/torch.h>

namespace masa::training {

struct StftLoss {
  torch::Tensor sc, mag;  // each averaged over the resolutions
};

// estimate, reference: (B, 1, T) or (B, T).
StftLoss multi_resolution_stft_loss(const torch::Tensor& estimate, const torch::Tensor& reference);

struct EnhancerLossWeights {
  double factor_sc = 0.1;
  double factor_mag = 0.1;
  double factor_si_sdr = 0.0;  // weight of −SI-SDR / 10 dB (the metric the enhancers are judged on)
};

// L1 + factor_sc·SC + factor_mag·LM − factor_si_sdr·SI-SDR/10 dB, the L1 taken on both signals divided by the reference's
// standard deviation (per example). Our scenes' speech images have an RMS of a few hundredths,
// so a raw L1 is two orders of magnitude below the STFT terms and the waveform (hence SI-SDR)
// is barely trained; dividing by the level makes the L1 level-independent, like SI-SDR.
// SI-SDR in dB per example (B), differentiable.
torch::Tensor si_sdr_db(const torch::Tensor& estimate, const torch::Tensor& reference);

torch::Tensor enhancer_loss(const torch::Tensor& estimate, const torch::Tensor& reference,
                            const EnhancerLossWeights& w);

}  // namespace masa::training
