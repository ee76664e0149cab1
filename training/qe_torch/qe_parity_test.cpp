// The engine's QE-S against its libtorch twin on the same random weights: log-mel features and
// both outputs, for several input lengths including MASA's 48128-sample window. Weights travel
// through a safetensors file written by save_qe_safetensors, so the names, shapes and metadata
// the lead's training writes are what the engine's loader checks.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>

#include "masa/quality_estimation/qe_small.hpp"
#include "qe_torch.hpp"

using namespace masa;

namespace {
std::filesystem::path tmp(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("masa_qe_parity_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

// White-ish noise plus a tone.
std::vector<float> noise_signal(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> x(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<size_t>(i)] = 0.2f * std::sin(0.07f * i) + g(rng);
  return x;
}

// Speech-like: a harmonic source with a gliding 100–220 Hz pitch, syllable-rate (4 Hz) amplitude
// modulation with short pauses, a crude formant tilt, plus faint noise.
std::vector<float> speech_like(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.003f);
  std::vector<float> x(static_cast<size_t>(n));
  double phase = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = i / 16000.0;
    const double f0 = 160.0 + 60.0 * std::sin(2.0 * std::numbers::pi * 0.7 * t);
    phase += 2.0 * std::numbers::pi * f0 / 16000.0;
    double s = 0.0;
    for (int h = 1; h <= 30; ++h) s += std::sin(h * phase) / (1.0 + 0.15 * h * h * 0.1);
    const double env = std::max(0.0, std::sin(2.0 * std::numbers::pi * 4.0 * t));
    x[static_cast<size_t>(i)] = static_cast<float>(0.1 * env * s) + g(rng);
  }
  return x;
}

// weight_gain > 1 makes the random net far more input-sensitive than PyTorch's default init (whose
// scores barely move between inputs), so the comparison of outputs is not trivially met.
training::QeTorch random_model(uint64_t seed, bool feature_norm, double weight_gain = 1.0) {
  torch::manual_seed(seed);
  training::QeTorch m;
  if (feature_norm) m->set_feature_norm(torch::randn({64}) - 5.0, torch::rand({64}) * 2.0 + 0.5);
  if (weight_gain != 1.0) {
    torch::NoGradGuard ng;
    for (auto& p : m->parameters()) p.mul_(weight_gain);
  }
  m->eval();
  return m;
}

struct Case {
  const char* name;
  int length;
  bool speech;
  double weight_gain = 1.0;
};
}  // namespace

class QeParity : public ::testing::TestWithParam<Case> {};

TEST_P(QeParity, EngineMatchesLibtorch) {
  torch::NoGradGuard ng;
  torch::set_num_threads(1);
  const Case& k = GetParam();
  auto model = random_model(17, true, k.weight_gain);
  const auto path = tmp(std::string(k.name) + ".safetensors");
  training::save_qe_safetensors(model, path, {{"note", "parity test"}});
  const auto w = quality::QeSmallWeights::load(path);

  const auto x = k.speech ? speech_like(k.length, 3) : noise_signal(k.length, 4);
  auto xt = torch::from_blob(const_cast<float*>(x.data()), {1, k.length}, torch::kFloat32).clone();
  auto [stoi_t, sisdr_t] = model->forward(xt);
  auto feat_t = ((model->log_mel(xt) - model->feature_mean.view({1, -1, 1})) / model->feature_std.view({1, -1, 1}))
                    .squeeze(0)
                    .transpose(0, 1)
                    .contiguous();  // (frames, 64), the engine's frame-major layout

  quality::QeSmall engine;
  engine.configure(w, 48128);
  const auto q = engine.process(x);

  const auto f = engine.features();
  ASSERT_EQ(static_cast<int64_t>(f.size()), feat_t.numel());
  const float* ft = feat_t.data_ptr<float>();
  double max_feat = 0.0;
  for (size_t i = 0; i < f.size(); ++i) max_feat = std::max(max_feat, std::abs(static_cast<double>(f[i]) - ft[i]));

  const double stoi_ref = stoi_t.item<double>(), sisdr_ref = 10.0 * sisdr_t.item<double>() + 10.0;
  std::printf("parity %s (%d samples): max |Δfeature| %.3g, STOI %.6f (|Δ| %.2g), SI-SDR %.4f dB (|Δraw| %.2g)\n",
              k.name, k.length, max_feat, q.stoi, std::abs(q.stoi - stoi_ref), q.si_sdr_db,
              std::abs(q.si_sdr_db - sisdr_ref) / 10.0);
  EXPECT_LT(max_feat, 2e-3) << "log-mel features";
  EXPECT_LT(std::abs(q.stoi - stoi_ref), 1e-4);
  // Compared on the raw output scale (dB / 10), where the 1e-4 target applies.
  EXPECT_LT(std::abs(q.si_sdr_db - sisdr_ref) / 10.0, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Lengths, QeParity,
                         ::testing::Values(Case{"noise_400", 400, false}, Case{"noise_1234", 1234, false},
                                           Case{"speech_16000", 16000, true}, Case{"noise_48128", 48128, false},
                                           Case{"speech_48128", 48128, true}, Case{"speech_30001", 30001, true},
                                           Case{"speech_48128_gain3", 48128, true, 3.0},
                                           Case{"noise_20000_gain3", 20000, false, 3.0}),
                         [](const ::testing::TestParamInfo<Case>& c) { return std::string(c.param.name); });

TEST(QeTorch, StateNamesAndShapesAreTheEngineFile) {
  training::QeTorch m;
  const auto state = m->state();
  const auto expected = quality::qe_small_expected_shapes();
  ASSERT_EQ(state.size(), expected.size());
  int64_t params = 0;
  for (const auto& [name, shape] : expected) {
    ASSERT_TRUE(state.count(name)) << name;
    EXPECT_EQ(state.at(name).shape, shape) << name;
    if (name.rfind("feature_", 0) != 0) params += state.at(name).numel();
  }
  // The first design sketch counted 172,484 (docs/quality_estimation.md §1); that count gives the
  // attention scores v a bias (2 × 1). The fixed architecture has v without bias.
  EXPECT_EQ(params, 172482);
}

TEST(QeTorch, BatchedForwardMatchesSingleAndIsDifferentiable) {
  auto model = random_model(5, false);
  auto a = torch::from_blob(speech_like(8000, 1).data(), {1, 8000}).clone();
  auto b = torch::from_blob(noise_signal(8000, 2).data(), {1, 8000}).clone();
  auto batch = torch::cat({a, b}, 0);
  auto [stoi, sisdr] = model->forward(batch);
  ASSERT_EQ(stoi.sizes(), torch::IntArrayRef({2}));
  ASSERT_EQ(sisdr.sizes(), torch::IntArrayRef({2}));
  {
    torch::NoGradGuard ng;
    EXPECT_NEAR(model->forward(b).first.item<double>(), stoi[1].item<double>(), 1e-5);
  }
  (stoi.sum() + sisdr.sum()).backward();
  ASSERT_TRUE(model->conv1->weight.grad().defined());
  EXPECT_GT(model->conv1->weight.grad().abs().sum().item<double>(), 0.0);
  EXPECT_GT(model->gru->named_parameters()["weight_hh_l0_reverse"].grad().abs().sum().item<double>(), 0.0);
}

TEST(QeTorch, EngineRandomStateRunsInTorchToo) {
  // The engine's qe_small_random_state, loaded into the twin, gives the same scores: the
  // initialisation used by engine-only tests is a valid torch model.
  torch::NoGradGuard ng;
  const auto state = quality::qe_small_random_state(9);
  training::QeTorch m;
  for (auto& p : m->named_parameters()) {
    const auto& t = state.at(p.key());
    p.value().copy_(torch::from_blob(const_cast<float*>(t.data.data()), p.value().sizes(), torch::kFloat32));
  }
  m->eval();
  nn::SafeTensors st;
  st.mutable_tensors() = state;
  st.mutable_metadata() = quality::qe_small_metadata();
  const auto w = quality::QeSmallWeights::load(st);
  quality::QeSmall engine;
  engine.configure(w, 16000);
  const auto x = speech_like(16000, 8);
  const auto q = engine.process(x);
  auto [stoi, sisdr] = m->forward(torch::from_blob(const_cast<float*>(x.data()), {1, 16000}).clone());
  EXPECT_NEAR(q.stoi, stoi.item<double>(), 1e-4);
  EXPECT_NEAR(q.si_sdr_db, 10.0 * sisdr.item<double>() + 10.0, 1e-3);
}
