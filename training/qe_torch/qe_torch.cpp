#include "qe_torch.hpp"

#include <stdexcept>

#include "masa/quality_estimation/qe_small.hpp"

namespace masa::training {

namespace q = masa::quality;

QeAttentionPoolImpl::QeAttentionPoolImpl(int channels, int attention) {
  proj = register_module("proj", torch::nn::Linear(torch::nn::LinearOptions(channels, attention)));
  v = register_module("v", torch::nn::Linear(torch::nn::LinearOptions(attention, 1).bias(false)));
}

torch::Tensor QeAttentionPoolImpl::forward(const torch::Tensor& h) {
  auto e = v->forward(torch::tanh(proj->forward(h)));  // (B, T, 1)
  auto alpha = torch::softmax(e, 1);
  return (alpha * h).sum(1);
}

namespace {
torch::nn::Sequential make_head() {
  const int C = 2 * q::kQeGruHidden;
  return torch::nn::Sequential(torch::nn::Linear(C, q::kQeHeadHidden), torch::nn::ReLU(),
                               torch::nn::Linear(q::kQeHeadHidden, 1));
}
}  // namespace

QeTorchImpl::QeTorchImpl() {
  const int C = q::kQeConvChannels, K = q::kQeKernel, pad = (K - 1) / 2;
  conv1 = register_module("conv1", torch::nn::Conv1d(torch::nn::Conv1dOptions(q::kQeMels, C, K).padding(pad)));
  conv2 = register_module("conv2", torch::nn::Conv1d(torch::nn::Conv1dOptions(C, C, K).padding(pad).stride(2)));
  gru = register_module(
      "gru", torch::nn::GRU(torch::nn::GRUOptions(C, q::kQeGruHidden).bidirectional(true).batch_first(true)));
  att_stoi = register_module("att_stoi", QeAttentionPool(2 * q::kQeGruHidden, q::kQeAttention));
  att_sisdr = register_module("att_sisdr", QeAttentionPool(2 * q::kQeGruHidden, q::kQeAttention));
  head_stoi = register_module("head_stoi", make_head());
  head_sisdr = register_module("head_sisdr", make_head());
  feature_mean = register_buffer("feature_mean", torch::zeros({q::kQeMels}));
  feature_std = register_buffer("feature_std", torch::ones({q::kQeMels}));
  // Constants kept as plain members (not buffers) so they stay out of state_dict and the file;
  // forward() moves them to the input's device.
  window = torch::hann_window(q::kQeWindow, torch::TensorOptions().dtype(torch::kFloat32));
  const auto fb = q::qe_mel_filterbank();
  mel_fb = torch::from_blob(const_cast<float*>(fb.data()), {q::kQeMels, q::kQeBins}, torch::kFloat32).clone();
}

torch::Tensor QeTorchImpl::log_mel(const torch::Tensor& x_in) {
  if (x_in.dim() != 2) throw std::invalid_argument("QeTorch: input must be (batch, samples)");
  if (x_in.size(1) < q::kQeMinSamples) {
    throw std::invalid_argument("QeTorch: input has " + std::to_string(x_in.size(1)) + " samples, expected >= " +
                                std::to_string(q::kQeMinSamples));
  }
  auto x = x_in.to(torch::kFloat32);
  auto rms = x.pow(2).mean(-1, true).sqrt();
  x = x / (20.0 * rms + 1e-8);
  auto spec = torch::stft(x, q::kQeFft, q::kQeHop, q::kQeWindow, window.to(x.device()), /*center=*/true,
                          "reflect", /*normalized=*/false, /*onesided=*/true, /*return_complex=*/true);
  auto power = torch::view_as_real(spec).pow(2).sum(-1);  // (B, 257, frames)
  auto mel = torch::matmul(mel_fb.to(x.device()), power);  // (B, 64, frames)
  return torch::log(mel + q::kQeLogFloor);
}

std::pair<torch::Tensor, torch::Tensor> QeTorchImpl::forward(const torch::Tensor& x) {
  auto f = (log_mel(x) - feature_mean.view({1, -1, 1})) / feature_std.view({1, -1, 1});
  auto h = torch::relu(conv1->forward(f));
  h = torch::relu(conv2->forward(h));
  h = std::get<0>(gru->forward(h.transpose(1, 2)));  // (B, T2, 128)
  auto stoi = torch::sigmoid(head_stoi->forward(att_stoi->forward(h)).squeeze(-1));
  auto sisdr = head_sisdr->forward(att_sisdr->forward(h)).squeeze(-1);
  return {stoi, sisdr};
}

void QeTorchImpl::set_feature_norm(const torch::Tensor& mean, const torch::Tensor& std) {
  if (mean.numel() != q::kQeMels || std.numel() != q::kQeMels) {
    throw std::invalid_argument("QeTorch::set_feature_norm: mean and std need 64 values each");
  }
  torch::NoGradGuard ng;
  feature_mean.copy_(mean.reshape({q::kQeMels}));
  feature_std.copy_(std.reshape({q::kQeMels}));
}

std::map<std::string, nn::Tensor> QeTorchImpl::state() const {
  std::map<std::string, nn::Tensor> out;
  auto add = [&](const std::string& name, const torch::Tensor& value) {
    auto t = value.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    nn::Tensor n;
    n.shape.assign(t.sizes().begin(), t.sizes().end());
    n.data.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    out.emplace(name, std::move(n));
  };
  for (const auto& p : named_parameters()) add(p.key(), p.value());
  for (const auto& b : named_buffers()) add(b.key(), b.value());
  return out;
}

void save_qe_safetensors(const QeTorch& model, const std::filesystem::path& path,
                         const std::map<std::string, std::string>& extra_metadata) {
  auto meta = q::qe_small_metadata();
  for (const auto& [k, v] : extra_metadata) meta[k] = v;
  nn::write_safetensors(path, model->state(), meta);
}

}  // namespace masa::training
