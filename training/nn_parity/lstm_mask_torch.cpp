#include "lstm_mask_torch.hpp"

#include <cmath>
#include <numbers>

namespace masa::training {

namespace F = torch::nn::functional;
using torch::indexing::Slice;

LstmMaskTorchImpl::LstmMaskTorchImpl(const enhancement::LstmMaskConfig& c) : cfg(c) {
  cfg.validate();
  input = register_module("input", torch::nn::Linear(cfg.inputs * cfg.bins(), cfg.hidden));
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(cfg.hidden, cfg.hidden)
                                                     .num_layers(cfg.layers)
                                                     .batch_first(true)));
  output = register_module("output", torch::nn::Linear(cfg.hidden, cfg.gains * cfg.bins()));
  load_state(enhancement::lstm_mask_random_state(cfg, 1));
}

torch::Tensor LstmMaskTorchImpl::forward(const torch::Tensor& m_in, const torch::Tensor& q_in) {
  const int64_t n = cfg.n_fft, hop = cfg.hop();
  auto flat = [](const torch::Tensor& x) { return x.dim() == 3 ? x.squeeze(1) : x; };
  const auto m = flat(m_in);
  const int64_t B = m.size(0), T = m.size(1);
  // hop zeros before the signal (the engine's first frame), enough after it that every output
  // sample is final: frames 0..K with K = ceil(T / hop).
  const int64_t K = (T + hop - 1) / hop;
  const int64_t padded = (K + 2) * hop;
  auto frames_of = [&](const torch::Tensor& x) {
    return F::pad(x, F::PadFuncOptions({hop, padded - hop - T})).unfold(-1, n, hop);  // (B, K+1, n)
  };
  const auto window = torch::hann_window(n, torch::TensorOptions().dtype(torch::kFloat32)).sqrt();
  const auto X = torch::fft::rfft(frames_of(m) * window, n, -1);  // (B, K+1, bins)
  auto logpow = [](const torch::Tensor& S) { return (torch::real(S).square() + torch::imag(S).square() + enhancement::kLstmMaskLogFloor).log(); };
  auto feat = logpow(X);
  torch::Tensor mean;
  {
    // Running mean of the frames' mean log power, frame by frame as the engine does.
    torch::NoGradGuard ng;
    const auto mu = feat.mean(-1);  // (B, K+1)
    const double a = cfg.mean_decay();
    std::vector<torch::Tensor> ms;
    ms.reserve(static_cast<size_t>(K + 1));
    auto cur = mu.select(1, 0);
    ms.push_back(cur);
    for (int64_t k = 1; k <= K; ++k) {
      cur = cur * a + mu.select(1, k) * (1.0 - a);
      ms.push_back(cur);
    }
    mean = torch::stack(ms, 1).unsqueeze(-1);  // (B, K+1, 1)
  }
  feat = feat - mean;
  torch::Tensor Q;
  if (cfg.inputs == 2) {
    Q = torch::fft::rfft(frames_of(flat(q_in)) * window, n, -1);
    feat = torch::cat({feat, logpow(Q) - mean}, -1);
  }
  auto h = torch::relu(input->forward(feat));
  h = std::get<0>(lstm->forward(h));
  const auto gains = cfg.max_gain * torch::sigmoid(output->forward(h));  // (B, K+1, gains·bins)
  auto Y = cfg.gains == 2 ? X * gains.narrow(-1, 0, cfg.bins()) + Q * gains.narrow(-1, cfg.bins(), cfg.bins())
                          : X * gains;
  const auto y_frames = torch::fft::irfft(Y, n, -1) * window;  // (B, K+1, n)
  const auto y = F::fold(y_frames.transpose(1, 2),
                         F::FoldFuncOptions({1, padded}, {1, n}).stride({1, hop}))
                     .reshape({B, padded});
  return y.index({Slice(), Slice(hop, hop + T)}).unsqueeze(1);
}

std::map<std::string, nn::Tensor> LstmMaskTorchImpl::state() const {
  std::map<std::string, nn::Tensor> out;
  for (const auto& p : named_parameters()) {
    auto t = p.value().detach().contiguous().to(torch::kFloat32);
    nn::Tensor x;
    x.shape.assign(t.sizes().begin(), t.sizes().end());
    x.data.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    out.emplace(p.key(), std::move(x));
  }
  return out;
}

void LstmMaskTorchImpl::load_state(const std::map<std::string, nn::Tensor>& s) {
  torch::NoGradGuard ng;
  for (auto& p : named_parameters()) {
    const auto it = s.find(p.key());
    if (it == s.end()) throw std::invalid_argument("LstmMask state: no tensor " + p.key());
    const auto& t = it->second;
    auto src = torch::from_blob(const_cast<float*>(t.data.data()), t.shape, torch::kFloat32);
    if (src.sizes() != p.value().sizes()) throw std::invalid_argument("LstmMask state: shape of " + p.key());
    p.value().copy_(src);
  }
}

}  // namespace masa::training
