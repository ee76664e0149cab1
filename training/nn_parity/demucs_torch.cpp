#include "demucs_torch.hpp"

#include <cmath>

#include "masa/enhancement/sinc_resampler.hpp"

namespace masa::training {

namespace F = torch::nn::functional;

namespace {
torch::Tensor kernel() {
  const auto& k = enhancement::sinc_kernel();
  return torch::from_blob(const_cast<float*>(k.data()), {1, 1, enhancement::kSincTaps}, torch::kFloat32).clone();
}
}  // namespace

// Written from the definitions in docs/models.md §4.6 with torch ops (cross-correlation with
// padding 56), independently of the engine's loop implementation.
torch::Tensor upsample2(const torch::Tensor& x) {
  const auto B = x.size(0), C = x.size(1), T = x.size(2);
  auto flat = x.reshape({B * C, 1, T});
  auto out = F::conv1d(flat, kernel(), F::Conv1dFuncOptions().padding(enhancement::kSincZeros));
  out = out.index({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(1, torch::indexing::None)});
  out = out.reshape({B, C, T});
  return torch::stack({x, out}, -1).reshape({B, C, 2 * T});
}

torch::Tensor downsample2(const torch::Tensor& x_in) {
  auto x = x_in;
  if (x.size(-1) % 2) x = F::pad(x, F::PadFuncOptions({0, 1}));
  using torch::indexing::Slice;
  auto even = x.index({Slice(), Slice(), Slice(0, torch::indexing::None, 2)});
  auto odd = x.index({Slice(), Slice(), Slice(1, torch::indexing::None, 2)});
  const auto B = x.size(0), C = x.size(1), T = odd.size(2);
  auto c = F::conv1d(odd.reshape({B * C, 1, T}), kernel(), F::Conv1dFuncOptions().padding(enhancement::kSincZeros));
  c = c.index({Slice(), Slice(), Slice(0, -1)}).reshape({B, C, T});
  return (even + c).mul(0.5);
}

BLstmImpl::BLstmImpl(int dim, int layers, bool bi) {
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(dim, dim).num_layers(layers).bidirectional(bi)));
  if (bi) linear = register_module("linear", torch::nn::Linear(2 * dim, dim));
}

torch::Tensor BLstmImpl::forward(const torch::Tensor& x) {
  auto y = std::get<0>(lstm->forward(x));
  if (linear) y = linear->forward(y);
  return y;
}

namespace {
void build_stack(torch::nn::ModuleList& enc, torch::nn::ModuleList& dec, const enhancement::DemucsConfig& c) {
  const auto h = c.channels();
  const int L = c.depth, K = c.kernel_size, S = c.stride, g = c.glu ? 2 : 1;
  std::vector<torch::nn::Sequential> decs;
  for (int i = 0; i < L; ++i) {
    const int ci = i == 0 ? c.chin : h[static_cast<size_t>(i - 1)];
    const int oi = i == 0 ? c.chout : h[static_cast<size_t>(i - 1)];
    const int hi = h[static_cast<size_t>(i)];
    torch::nn::Sequential e;
    e->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(ci, hi, K).stride(S)));
    e->push_back(torch::nn::ReLU());
    e->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(hi, g * hi, 1)));
    if (c.glu) {
      e->push_back(torch::nn::GLU(torch::nn::GLUOptions(1)));
    } else {
      e->push_back(torch::nn::ReLU());
    }
    enc->push_back(e);
    torch::nn::Sequential d;
    d->push_back(torch::nn::Conv1d(torch::nn::Conv1dOptions(hi, g * hi, 1)));
    if (c.glu) {
      d->push_back(torch::nn::GLU(torch::nn::GLUOptions(1)));
    } else {
      d->push_back(torch::nn::ReLU());
    }
    d->push_back(torch::nn::ConvTranspose1d(torch::nn::ConvTranspose1dOptions(hi, oi, K).stride(S)));
    if (i > 0) d->push_back(torch::nn::ReLU());
    decs.push_back(d);
  }
  for (auto it = decs.rbegin(); it != decs.rend(); ++it) dec->push_back(*it);  // deepest first
}
}  // namespace

DemucsTorchImpl::DemucsTorchImpl(const enhancement::DemucsConfig& c, std::string a) : cfg(c), arch(std::move(a)) {
  c.validate();
  encoder = register_module("encoder", torch::nn::ModuleList());
  decoder = register_module("decoder", torch::nn::ModuleList());
  build_stack(encoder, decoder, c);
  const int D = c.bottleneck();
  if (arch == enhancement::kArchDemucsMix) {
    encoder_int = register_module("encoder_int", torch::nn::ModuleList());
    decoder_int = register_module("decoder_int", torch::nn::ModuleList());
    build_stack(encoder_int, decoder_int, c);
    lstm = register_module("lstm_can", BLstm(2 * D, c.lstm_layers, !c.causal));
  } else {
    lstm = register_module("lstm", BLstm(D, c.lstm_layers, !c.causal));
  }
}

void DemucsTorchImpl::rescale_convs(double reference) {
  torch::NoGradGuard ng;
  for (auto& m : modules(false)) {
    torch::Tensor w, b;
    if (auto* c1 = m->as<torch::nn::Conv1d>()) {
      w = c1->weight;
      b = c1->bias;
    } else if (auto* ct = m->as<torch::nn::ConvTranspose1d>()) {
      w = ct->weight;
      b = ct->bias;
    } else {
      continue;
    }
    const double s = std::sqrt(w.std().item<double>() / reference);
    w.div_(s);
    b.div_(s);
  }
}

std::map<std::string, nn::Tensor> DemucsTorchImpl::state() const {
  std::map<std::string, nn::Tensor> out;
  for (const auto& p : named_parameters()) {
    auto t = p.value().detach().contiguous().to(torch::kFloat32);
    nn::Tensor n;
    n.shape.assign(t.sizes().begin(), t.sizes().end());
    n.data.assign(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    out.emplace(p.key(), std::move(n));
  }
  return out;
}

namespace {
struct Encoded {
  torch::Tensor x, std;
  std::vector<torch::Tensor> skips;
  int64_t length = 0;
};

Encoded encode(const torch::Tensor& mix_in, torch::nn::ModuleList& enc, const enhancement::DemucsConfig& c) {
  Encoded e;
  auto mix = mix_in;
  e.length = mix.size(-1);
  if (c.normalize) {
    auto mono = mix.mean(1, true);
    auto centred = mono - mono.mean(-1, true);
    e.std = (centred * centred).sum(-1, true).div(static_cast<double>(e.length - 1)).sqrt();  // unbiased std
    mix = mix / (c.floor + e.std);
  } else {
    e.std = torch::ones({mix.size(0), 1, 1});
  }
  auto x = F::pad(mix, F::PadFuncOptions({0, c.valid_length(static_cast<int>(e.length)) - e.length}));
  if (c.resample >= 2) x = upsample2(x);
  if (c.resample == 4) x = upsample2(x);
  for (const auto& m : *enc) {
    x = m->as<torch::nn::Sequential>()->forward(x);
    e.skips.push_back(x);
  }
  e.x = x;
  return e;
}

torch::Tensor decode(torch::Tensor x, Encoded& e, torch::nn::ModuleList& dec, const enhancement::DemucsConfig& c) {
  using torch::indexing::Slice;
  for (const auto& m : *dec) {
    auto skip = e.skips.back();
    e.skips.pop_back();
    x = x + skip.index({Slice(), Slice(), Slice(0, x.size(-1))});
    x = m->as<torch::nn::Sequential>()->forward(x);
  }
  if (c.resample == 4) x = downsample2(x);
  if (c.resample >= 2) x = downsample2(x);
  x = x.index({Slice(), Slice(), Slice(0, e.length)});
  return e.std * x;
}
}  // namespace

torch::Tensor DemucsTorchImpl::forward(const torch::Tensor& mix) {
  auto e = encode(mix, encoder, cfg);
  auto x = lstm->forward(e.x.permute({2, 0, 1})).permute({1, 2, 0});
  return decode(x, e, decoder, cfg);
}

std::pair<torch::Tensor, torch::Tensor> DemucsTorchImpl::forward_mix(const torch::Tensor& m, const torch::Tensor& q) {
  auto ex = encode(m, encoder, cfg);
  auto ei = encode(q, encoder_int, cfg);
  auto cat = torch::cat({ex.x, ei.x}, 1);
  auto y = lstm->forward(cat.permute({2, 0, 1})).permute({1, 2, 0});
  const int64_t D = cfg.bottleneck();
  using torch::indexing::Slice;
  auto speech = decode(y.index({Slice(), Slice(0, D)}), ex, decoder, cfg);
  auto noise = decode(y.index({Slice(), Slice(D, 2 * D)}), ei, decoder_int, cfg);
  return {speech, noise};
}

}  // namespace masa::training
