#include "stft_loss.hpp"

#include <array>

namespace masa::training {

namespace {

struct Resolution {
  int64_t fft, hop, win;
};
constexpr std::array<Resolution, 3> kResolutions{{{1024, 120, 600}, {2048, 240, 1200}, {512, 50, 240}}};

torch::Tensor magnitude(const torch::Tensor& x, const Resolution& r) {
  const auto window = torch::hann_window(r.win, torch::TensorOptions().dtype(x.dtype()));
  const auto spec = torch::stft(x, r.fft, r.hop, r.win, window, /*center=*/true, "reflect", /*normalized=*/false,
                                /*onesided=*/true, /*return_complex=*/true);
  return torch::sqrt(torch::clamp(torch::real(spec).pow(2) + torch::imag(spec).pow(2), 1e-7));
}

}  // namespace

StftLoss multi_resolution_stft_loss(const torch::Tensor& estimate, const torch::Tensor& reference) {
  const auto x = estimate.reshape({-1, estimate.size(-1)});
  const auto y = reference.reshape({-1, reference.size(-1)});
  StftLoss out{torch::zeros({}), torch::zeros({})};
  for (const auto& r : kResolutions) {
    const auto mx = magnitude(x, r), my = magnitude(y, r);
    out.sc = out.sc + torch::norm(my - mx) / torch::norm(my);
    out.mag = out.mag + torch::mean(torch::abs(torch::log(my) - torch::log(mx)));
  }
  out.sc = out.sc / static_cast<double>(kResolutions.size());
  out.mag = out.mag / static_cast<double>(kResolutions.size());
  return out;
}

torch::Tensor enhancer_loss(const torch::Tensor& estimate, const torch::Tensor& reference,
                            const EnhancerLossWeights& w) {
  const auto stft = multi_resolution_stft_loss(estimate, reference);
  const auto level = reference.std(-1, /*unbiased=*/false, /*keepdim=*/true) + 1e-4;
  auto loss = torch::l1_loss(estimate / level, reference / level) + w.factor_sc * stft.sc + w.factor_mag * stft.mag;
  if (w.factor_si_sdr != 0.0) loss = loss - w.factor_si_sdr * si_sdr_db(estimate, reference).mean() / 10.0;
  return loss;
}

torch::Tensor si_sdr_db(const torch::Tensor& estimate, const torch::Tensor& reference) {
  const auto x = estimate.reshape({-1, estimate.size(-1)});
  const auto s = reference.reshape({-1, reference.size(-1)});
  const auto a = (x * s).sum(-1, true) / ((s * s).sum(-1, true) + 1e-8);
  const auto target = a * s;
  const auto err = x - target;
  return 10.0 * torch::log10((target.square().sum(-1) + 1e-8) / (err.square().sum(-1) + 1e-8));
}

}  // namespace masa::training
