// The engine against libtorch on the same random weights: every hyper-parameter family, both
// architectures, within 1e-4 relative L2 error. Weights travel through a safetensors file, so the
// loader and the official key names are exercised too. Also: libtorch-written checkpoints (zip
// format) through the converter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "demucs_torch.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/demucs_convert.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/nn/torch_checkpoint.hpp"
#include "masa/subprocess/subprocess.hpp"

using namespace masa;
using enhancement::DemucsConfig;

namespace {
std::filesystem::path tmp(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("masa_parity_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

std::vector<float> signal(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.3f);
  std::vector<float> x(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<size_t>(i)] = 0.5f * std::sin(0.05f * i) + g(rng);
  return x;
}

double rel_err(const std::vector<float>& a, const torch::Tensor& ref_t) {
  auto r = ref_t.contiguous();
  const float* b = r.data_ptr<float>();
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * static_cast<double>(a[i] - b[i]);
    den += static_cast<double>(b[i]) * b[i];
  }
  return std::sqrt(num / std::max(den, 1e-30));
}

nn::SafeTensors export_model(training::DemucsTorch& m, const std::string& file) {
  auto meta = m->cfg.to_metadata();
  meta["architecture"] = m->arch;
  const auto p = tmp(file);
  nn::write_safetensors(p, m->state(), meta);
  return nn::SafeTensors::load(p);
}

training::DemucsTorch random_model(const DemucsConfig& c, const std::string& arch, uint64_t seed) {
  torch::manual_seed(seed);
  training::DemucsTorch m(c, arch);
  m->rescale_convs(c.rescale);
  m->eval();
  return m;
}

struct Case {
  const char* name;
  DemucsConfig cfg;
  int length;
};

DemucsConfig make(int H, int L, int R, bool causal = true, bool glu = true, int S = 4, int K = 8) {
  DemucsConfig c;
  c.hidden = H;
  c.depth = L;
  c.resample = R;
  c.causal = causal;
  c.glu = glu;
  c.stride = S;
  c.kernel_size = K;
  return c;
}
}  // namespace

class DemucsParity : public ::testing::TestWithParam<Case> {};

TEST_P(DemucsParity, EngineMatchesLibtorch) {
  torch::NoGradGuard ng;
  torch::set_num_threads(1);
  const Case& k = GetParam();
  auto model = random_model(k.cfg, enhancement::kArchDemucs, 11);
  const auto st = export_model(model, std::string(k.name) + ".safetensors");
  const auto w = enhancement::DemucsWeights::load(st);
  const auto x = signal(k.length * k.cfg.chin, 5);
  auto xt = torch::from_blob(const_cast<float*>(x.data()), {1, k.length, k.cfg.chin}).permute({0, 2, 1}).contiguous();
  auto ref = model->forward(xt).permute({0, 2, 1}).contiguous();  // frame-interleaved like the engine
  enhancement::Demucs engine;
  engine.configure(w, k.length + 100);
  std::vector<float> y(static_cast<size_t>(k.length) * k.cfg.chout);
  engine.process(x, y);
  const double e = rel_err(y, ref);
  std::printf("parity %s: relative L2 error %.3g\n", k.name, e);
  EXPECT_LT(e, 1e-4) << k.name;
  EXPECT_GT(ref.abs().max().item<float>(), 1e-3f) << "trivial output";
}

INSTANTIATE_TEST_SUITE_P(
    Configs, DemucsParity,
    ::testing::Values(Case{"H16_L4_R1", make(16, 4, 1), 4000}, Case{"H8_L5_R4", make(8, 5, 4), 3001},
                      Case{"H8_L3_R2", make(8, 3, 2), 2500}, Case{"H8_L3_R4_noncausal", make(8, 3, 4, false), 2000},
                      Case{"H8_L3_noglu_S2K5", make(8, 3, 2, true, false, 2, 5), 1800},
                      Case{"H6_L2_growth3_cap", [] {
                             auto c = make(6, 3, 1);
                             c.growth = 3.0;
                             c.max_hidden = 30;
                             c.normalize = false;
                             c.lstm_layers = 1;
                             return c;
                           }(),
                           1500},
                      Case{"stereo_in_out", [] {
                             auto c = make(8, 3, 2);
                             c.chin = 2;
                             c.chout = 2;
                             return c;
                           }(),
                           1200}),
    [](const auto& p) { return std::string(p.param.name); });

TEST(DemucsMixParity, EngineMatchesLibtorch) {
  torch::NoGradGuard ng;
  torch::set_num_threads(1);
  for (const auto& c : {make(8, 4, 1), make(8, 3, 4)}) {
    auto model = random_model(c, enhancement::kArchDemucsMix, 23);
    const auto st = export_model(model, "mix.safetensors");
    const auto w = enhancement::DemucsMixWeights::load(st);
    const int n = 3000;
    const auto m = signal(n, 1), q = signal(n, 2);
    auto mt = torch::from_blob(const_cast<float*>(m.data()), {1, 1, n}).clone();
    auto qt = torch::from_blob(const_cast<float*>(q.data()), {1, 1, n}).clone();
    auto [speech_ref, noise_ref] = model->forward_mix(mt, qt);
    enhancement::DemucsMix engine;
    engine.configure(w, n);
    std::vector<float> speech(n), noise(n), speech_only(n);
    engine.process(m, q, speech, noise);
    const double es = rel_err(speech, speech_ref), en = rel_err(noise, noise_ref);
    std::printf("parity demucsmix H%d L%d R%d: speech %.3g, noise %.3g\n", c.hidden, c.depth, c.resample, es, en);
    EXPECT_LT(es, 1e-4);
    EXPECT_LT(en, 1e-4);
    engine.process(m, q, speech_only, {});  // the speech-only path gives the same speech
    EXPECT_EQ(speech_only, speech);
  }
}

// Random initialisation of the engine's test helper follows PyTorch's defaults + rescaling: the
// per-tensor spread must match libtorch's within sampling error.
TEST(DemucsRandomInit, SpreadMatchesLibtorch) {
  const auto c = make(16, 4, 1);
  auto model = random_model(c, enhancement::kArchDemucs, 3);
  const auto torch_state = model->state();
  const auto ours = enhancement::demucs_random_state(c, enhancement::kArchDemucs, 3);
  ASSERT_EQ(torch_state.size(), ours.size());
  for (const auto& [name, t] : torch_state) {
    ASSERT_TRUE(ours.count(name)) << name;
    ASSERT_EQ(ours.at(name).shape, t.shape) << name;
    if (t.numel() < 200) continue;
    auto rms = [](const nn::Tensor& x) {
      double s = 0;
      for (float v : x.data) s += static_cast<double>(v) * v;
      return std::sqrt(s / static_cast<double>(x.data.size()));
    };
    EXPECT_NEAR(rms(ours.at(name)) / rms(t), 1.0, 0.15) << name;
  }
}

// Checkpoints written by libtorch itself (zip format, official keys) convert to exactly the
// tensors the model holds.
TEST(TorchCheckpoint, LibtorchWrittenStateDictConverts) {
  for (const char* arch : {"demucs", "demucsmix"}) {
    const auto th = tmp(std::string(arch) + ".th"), ref = tmp(std::string(arch) + "_ref.safetensors");
    const auto made = subprocess::run({MASA_TORCH_CHECKPOINT_TOOL, th.string(), ref.string(), arch, "4"},
                                      {.working_dir = {}, .merge_stderr = true, .capture = true});
    ASSERT_TRUE(made.ok()) << MASA_TORCH_CHECKPOINT_TOOL << ": " << made.describe() << "\n" << made.out;
    const auto ck = nn::read_torch_checkpoint(th);
    EXPECT_EQ(ck.format, "zip");
    EXPECT_EQ(ck.layout, "state_dict");
    enhancement::ConvertOptions opt;
    opt.resample = 4;
    const auto conv = enhancement::convert_denoiser_checkpoint(ck, opt);
    EXPECT_EQ(conv.architecture, arch);
    const auto expected = nn::SafeTensors::load(ref);
    ASSERT_EQ(conv.tensors.size(), expected.tensors().size());
    for (const auto& [name, t] : expected.tensors()) {
      ASSERT_TRUE(conv.tensors.count(name)) << name;
      EXPECT_EQ(conv.tensors.at(name).shape, t.shape) << name;
      EXPECT_EQ(conv.tensors.at(name).data, t.data) << name;
    }
    EXPECT_EQ(conv.config.hidden, std::stoi(expected.meta("hidden")));
    EXPECT_EQ(conv.config.depth, std::stoi(expected.meta("depth")));
    EXPECT_EQ(conv.config.lstm_layers, std::stoi(expected.meta("lstm_layers")));
  }
}
