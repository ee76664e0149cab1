#include <cmath>
#include <random>

#include "masa/enhancement/demucs.hpp"

namespace masa::enhancement {

std::map<std::string, std::vector<int64_t>> demucs_expected_shapes(const DemucsConfig& c, const std::string& arch) {
  c.validate();
  const auto h = c.channels();
  const int L = c.depth, K = c.kernel_size, g = c.glu ? 2 : 1;
  std::map<std::string, std::vector<int64_t>> m;
  auto stack = [&](const std::string& enc, const std::string& dec) {
    for (int i = 0; i < L; ++i) {
      const int64_t ci = i == 0 ? c.chin : h[static_cast<size_t>(i - 1)];
      const int64_t oi = i == 0 ? c.chout : h[static_cast<size_t>(i - 1)];
      const int64_t hi = h[static_cast<size_t>(i)];
      const std::string e = enc + "." + std::to_string(i), d = dec + "." + std::to_string(L - 1 - i);
      m[e + ".0.weight"] = {hi, ci, K};
      m[e + ".0.bias"] = {hi};
      m[e + ".2.weight"] = {g * hi, hi, 1};
      m[e + ".2.bias"] = {g * hi};
      m[d + ".0.weight"] = {g * hi, hi, 1};
      m[d + ".0.bias"] = {g * hi};
      m[d + ".2.weight"] = {hi, oi, K};
      m[d + ".2.bias"] = {oi};
    }
  };
  auto lstm = [&](const std::string& prefix, int64_t dim) {
    const bool bi = !c.causal;
    for (int n = 0; n < c.lstm_layers; ++n) {
      for (int d = 0; d < (bi ? 2 : 1); ++d) {
        const std::string sfx = "_l" + std::to_string(n) + (d ? "_reverse" : "");
        const int64_t in = n == 0 ? dim : (bi ? 2 * dim : dim);
        m[prefix + ".lstm.weight_ih" + sfx] = {4 * dim, in};
        m[prefix + ".lstm.weight_hh" + sfx] = {4 * dim, dim};
        m[prefix + ".lstm.bias_ih" + sfx] = {4 * dim};
        m[prefix + ".lstm.bias_hh" + sfx] = {4 * dim};
      }
    }
    if (bi) {
      m[prefix + ".linear.weight"] = {dim, 2 * dim};
      m[prefix + ".linear.bias"] = {dim};
    }
  };
  stack("encoder", "decoder");
  if (arch == kArchDemucs) {
    lstm("lstm", h.back());
  } else if (arch == kArchDemucsMix) {
    stack("encoder_int", "decoder_int");
    lstm("lstm_can", 2LL * h.back());
  } else {
    throw std::invalid_argument("unknown architecture '" + arch + "' (expected demucs or demucsmix)");
  }
  return m;
}

std::map<std::string, nn::Tensor> demucs_random_state(const DemucsConfig& c, const std::string& arch, uint64_t seed) {
  const auto shapes = demucs_expected_shapes(c, arch);
  std::mt19937_64 rng(seed);
  std::map<std::string, nn::Tensor> out;
  auto uniform = [&](nn::Tensor& t, double bound) {
    std::uniform_real_distribution<double> u(-bound, bound);
    for (auto& v : t.data) v = static_cast<float>(u(rng));
  };
  for (const auto& [name, shape] : shapes) {
    nn::Tensor t;
    t.shape = shape;
    t.data.resize(static_cast<size_t>(t.numel()));
    out.emplace(name, std::move(t));
  }
  for (auto& [name, t] : out) {
    const bool is_lstm = name.find(".lstm.") != std::string::npos;
    if (is_lstm) {
      uniform(t, 1.0 / std::sqrt(static_cast<double>(t.shape[0] / 4)));  // U(±1/√hidden)
      continue;
    }
    if (name.size() < 7 || name.compare(name.size() - 7, 7, ".weight") != 0) continue;
    // PyTorch default (Kaiming-uniform, a = √5): bound 1/√fan_in for weight and bias, with
    // fan_in = size(1) · kernel (for a transposed conv that is out·K, as PyTorch computes it).
    int64_t fan_in = t.shape[1];
    if (t.shape.size() == 3) fan_in *= t.shape[2];
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    uniform(t, bound);
    nn::Tensor& b = out.at(name.substr(0, name.size() - 7) + ".bias");
    uniform(b, bound);
    if (t.shape.size() == 3) {  // the denoiser rescales every (transposed) conv once
      double mean = 0.0, sq = 0.0;
      for (float v : t.data) mean += v;
      mean /= static_cast<double>(t.data.size());
      for (float v : t.data) sq += (v - mean) * (v - mean);
      const double sd = std::sqrt(sq / static_cast<double>(t.data.size() > 1 ? t.data.size() - 1 : 1));
      const double s = std::sqrt(sd / c.rescale);
      for (auto& v : t.data) v = static_cast<float>(v / s);
      for (auto& v : b.data) v = static_cast<float>(v / s);
    }
  }
  return out;
}

}  // namespace masa::enhancement
