#pragma once
// QE-S (docs/quality_estimation.md §1) in libtorch, the twin of masa::quality::QeSmall: same layers, same
// mel filterbank (built by the engine's qe_mel_filterbank()), parameter names equal to the
// safetensors tensor names (conv1.weight, gru.weight_ih_l0_reverse, att_stoi.proj.weight,
// head_stoi.0.weight, feature_mean, …), so state() writes a file the engine loads as is.
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "masa/nn/safetensors.hpp"

namespace masa::training {

// e_t = v·tanh(proj(h_t)), α = softmax_t(e), z = Σ_t α_t h_t.
struct QeAttentionPoolImpl : torch::nn::Module {
  QeAttentionPoolImpl(int channels, int attention);
  torch::Tensor forward(const torch::Tensor& h);  // (B, T, C) → (B, C)
  torch::nn::Linear proj{nullptr};  // C → A, with bias
  torch::nn::Linear v{nullptr};     // A → 1, no bias
};
TORCH_MODULE(QeAttentionPool);

struct QeTorchImpl : torch::nn::Module {
  QeTorchImpl();
  // x: (B, T) float at 16 kHz, T >= 400. Returns {STOI in (0, 1) (B), raw SI-SDR output (B)}, the raw
  // output being the scaled target (SI-SDR − 10) / 10 (so SI-SDR dB = 10·raw + 10). Differentiable.
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x);
  // (B, 64, 1 + T/160) = ln(mel + 1e-6) after level normalisation, before feature normalisation.
  torch::Tensor log_mel(const torch::Tensor& x);
  // Per-band statistics (64 each) applied as (f − mean) / std; copied into the buffers.
  void set_feature_norm(const torch::Tensor& mean, const torch::Tensor& std);
  // fp32 copies of every parameter and buffer under the file's tensor names.
  std::map<std::string, nn::Tensor> state() const;

  torch::nn::Conv1d conv1{nullptr}, conv2{nullptr};
  torch::nn::GRU gru{nullptr};
  QeAttentionPool att_stoi{nullptr}, att_sisdr{nullptr};
  torch::nn::Sequential head_stoi{nullptr}, head_sisdr{nullptr};  // Linear(128→64), ReLU, Linear(64→1)
  torch::Tensor feature_mean, feature_std;                          // buffers (64)
  torch::Tensor window, mel_fb;  // Hann(400) and the (64, 257) filterbank: constants, not saved
};
TORCH_MODULE(QeTorch);

// state() plus the engine's metadata (architecture "qe-s", sample_rate, n_fft, win, hop, n_mels);
// extra_metadata is added on top (and may override, e.g. a training commit or a date).
void save_qe_safetensors(const QeTorch& model, const std::filesystem::path& path,
                         const std::map<std::string, std::string>& extra_metadata);

}  // namespace masa::training
