// The libtorch LstmMask (what training optimises) and the engine's streaming LstmMask (what the
// agents run) compute the same signal: same weights, same input, outputs within float rounding,
// the engine's latency removed.
#include <gtest/gtest.h>

#include <random>

#include "lstm_mask_torch.hpp"

using namespace masa;

namespace {
std::vector<float> signal(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.05f);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = g(rng) + 0.1f * std::sin(0.013f * static_cast<float>(i));
  return x;
}
}  // namespace

TEST(LstmMaskParity, EngineStreamingEqualsTheTorchModel) {
  for (const auto& [inputs, gains] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{2, 2}}) {
    enhancement::LstmMaskConfig c;
    c.n_fft = 512;
    c.hidden = 48;
    c.layers = 2;
    c.inputs = inputs;
    c.gains = gains;  // 2: the interference's gains too
    c.max_gain = 4.0;  // gains above 1 too
    c.initial_gain = 2.0;
    const auto state = enhancement::lstm_mask_random_state(c, 11);
    training::LstmMaskTorch model(c);
    model->load_state(state);
    const size_t n = 10000;  // not a multiple of the hop
    const auto m = signal(n, 1), q = signal(n, 2);
    auto tensor = [](const std::vector<float>& v) {
      return torch::from_blob(const_cast<float*>(v.data()), {1, 1, static_cast<int64_t>(v.size())}, torch::kFloat32).clone();
    };
    torch::NoGradGuard ng;
    const auto y_t = (inputs == 2 ? model->forward(tensor(m), tensor(q)) : model->forward(tensor(m))).contiguous();
    ASSERT_EQ(y_t.size(2), static_cast<int64_t>(n));

    const auto path = std::filesystem::temp_directory_path() / ("masa_lstm_mask_parity_" + std::to_string(inputs) + std::to_string(gains) + ".safetensors");
    nn::write_safetensors(path, model->state(), c.to_metadata());
    const auto w = enhancement::LstmMaskWeights::load(nn::SafeTensors::load(path));
    enhancement::LstmMask engine;
    engine.configure(w, 1000);
    const auto lat = static_cast<size_t>(c.latency());
    std::vector<float> mp(m), qp(q), out(n + lat);
    mp.resize(n + lat, 0.0f);
    qp.resize(n + lat, 0.0f);
    for (size_t at = 0; at < out.size(); at += 1000) {
      const size_t k = std::min<size_t>(1000, out.size() - at);
      engine.process(std::span<const float>(mp.data() + at, k),
                     inputs == 2 ? std::span<const float>(qp.data() + at, k) : std::span<const float>(),
                     std::span<float>(out.data() + at, k));
    }
    const float* yt = y_t.data_ptr<float>();
    double max_err = 0, peak = 0;
    for (size_t i = 0; i < n; ++i) {
      max_err = std::max(max_err, static_cast<double>(std::abs(out[i + lat] - yt[i])));
      peak = std::max(peak, static_cast<double>(std::abs(yt[i])));
    }
    EXPECT_GT(peak, 0.01) << inputs;
    EXPECT_LT(max_err, 1e-4 * std::max(1.0, peak)) << "inputs " << inputs << ", gains " << gains;
  }
}
