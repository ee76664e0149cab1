// Smoke trainings (20 steps, tiny data) of both enhancers: the loss goes down, the exported
// model loads in the engine, runs are deterministic, a resumed run equals an unbroken one, and
// bad options are refused before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "enhancer_evaluation.hpp"
#include "enhancer_training.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/scene_signals/signal_provider.hpp"

namespace fs = std::filesystem;
using namespace masa;
using namespace masa::training;

namespace {

ProviderFactory providers() {
  return [] { return scene_signals::make_signal_provider({}); };
}

EnhancerTrainingOptions smoke(const std::string& arch, const fs::path& out, int64_t steps) {
  EnhancerTrainingOptions o;
  o.arch = arch;
  o.model.hidden = 8;
  o.model.depth = 3;
  o.model.resample = 1;
  o.examples.arrays = {rt::load_array("aira3", rt::default_data_dir())};
  o.examples.scene.duration_s = 3.0;
  o.examples.interference = is_mix_arch(arch);
  o.mask.hidden = 32;
  o.mask.n_fft = 256;
  o.mask.inputs = is_mix_arch(arch) ? 2 : 1;
  o.loss.factor_si_sdr = is_mask_arch(arch) ? 1.0 : 0.0;
  o.pool.size = 2;
  o.pool.refresh_every = 0;
  o.pool.threads = 1;
  o.budget.steps = steps;
  o.out = out;
  o.seed = 11;
  o.threads = 1;
  o.batch = 4;
  o.segment_s = 0.5;
  o.learning_rate = 3e-3;
  o.log_every = 1;
  o.validate_every = 10;
  o.validation_examples = 1;
  return o;
}

fs::path fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("masa_train_" + name);
  fs::remove_all(p);
  return p;
}

std::vector<double> losses(const fs::path& out) {
  std::ifstream in(out / "log.jsonl");
  std::vector<double> v;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("loss")) v.push_back(j["loss"]);
  }
  return v;
}

double mean(const std::vector<double>& v, size_t from, size_t to) {
  double s = 0;
  for (size_t i = from; i < to; ++i) s += v[i];
  return s / static_cast<double>(to - from);
}

void expect_same_weights(const fs::path& a, const fs::path& b) {
  const auto x = nn::SafeTensors::load(a), y = nn::SafeTensors::load(b);
  ASSERT_EQ(x.tensors().size(), y.tensors().size());
  for (const auto& [name, t] : x.tensors()) EXPECT_EQ(t.data, y.tensors().at(name).data) << name;
}

void check_smoke(const std::string& arch) {
  const auto out = fresh(arch + "_smoke");
  const auto r = train_enhancer(smoke(arch, out, 20), providers());
  EXPECT_EQ(r.steps, 20);
  const auto l = losses(out);
  ASSERT_EQ(l.size(), 20u);
  EXPECT_LT(mean(l, 15, 20), 0.9 * mean(l, 0, 5)) << "the loss did not go down";
  // The exported model is what the agents load.
  const auto st = nn::SafeTensors::load(out / "best.safetensors");
  EXPECT_EQ(st.meta("architecture"), arch);
  EXPECT_EQ(st.meta("trained_by"), "masa-train");
  ExampleOptions eo = smoke(arch, out, 1).examples;
  eo.scene.voices = {"ru"};
  const auto set = render_examples(eo, 5, 4, 1, 1, providers());
  const auto y = enhance_blocks(out / "best.safetensors", set[0].target_beam, set[0].interference_beam, 8192);
  ASSERT_EQ(y.size(), set[0].target_beam.size());
  double energy = 0;
  for (float v : y) energy += static_cast<double>(v) * v;
  EXPECT_TRUE(std::isfinite(energy));
  EXPECT_GT(energy, 0.0);
}

// 10 steps at once, and 5 + 5 with a resume: the same weights, one log.
void expect_resume_equals_unbroken(const std::string& arch) {
  const auto whole = fresh(arch + "_whole"), parts = fresh(arch + "_parts");
  auto o = smoke(arch, whole, 10);
  o.validate_every = 5;
  train_enhancer(o, providers());
  o.out = parts;
  o.budget.steps = 5;
  train_enhancer(o, providers());
  o.budget.steps = 10;
  o.resume = true;
  train_enhancer(o, providers());
  expect_same_weights(whole / "best.safetensors", parts / "best.safetensors");
  // The second segment appended to the same log.
  EXPECT_EQ(losses(parts).size(), 10u);
}

}  // namespace

TEST(MasaTrain, DemucsSmokeTrainingLossGoesDown) { check_smoke(enhancement::kArchDemucs); }
TEST(MasaTrain, DemucsMixSmokeTrainingLossGoesDown) { check_smoke(enhancement::kArchDemucsMix); }
TEST(MasaTrain, LstmMaskSmokeTrainingLossGoesDown) { check_smoke(enhancement::kArchLstmMask); }
TEST(MasaTrain, LstmMaskMixSmokeTrainingLossGoesDown) { check_smoke(enhancement::kArchLstmMaskMix); }

TEST(MasaTrain, ResumedLstmMaskRunEqualsAnUnbrokenOne) { expect_resume_equals_unbroken(enhancement::kArchLstmMask); }

TEST(MasaTrain, ResumedRunEqualsAnUnbrokenOne) { expect_resume_equals_unbroken(enhancement::kArchDemucs); }

TEST(MasaTrain, ExistingCheckpointWithoutResumeIsRefused) {
  const auto out = fresh("refuse");
  auto o = smoke(enhancement::kArchDemucs, out, 2);
  o.validate_every = 2;
  train_enhancer(o, providers());
  const auto before = fs::last_write_time(out / "checkpoint" / "state.json");
  try {
    train_enhancer(o, providers());
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("already holds a checkpoint: pass --resume"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fs::last_write_time(out / "checkpoint" / "state.json"), before);
}

TEST(MasaTrain, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  auto expect_refused = [](EnhancerTrainingOptions o, const std::string& text) {
    o.out = fresh("bad");
    try {
      train_enhancer(o, providers());
      FAIL() << "expected: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(o.out)) << "wrote " << o.out;
  };
  auto o = smoke(enhancement::kArchDemucs, "", 2);
  auto ru = o;
  ru.examples.scene.voices = {"en", "ru"};
  expect_refused(ru, "ru is held out for evaluation");
  auto arch = o;
  arch.arch = "wavenet";
  expect_refused(arch, "arch: expected demucs, demucsmix, lstmmask or lstmmaskmix");
  auto held = o;
  held.examples.scene.voices = {"en", "klettres-ru"};
  expect_refused(held, "klettres-ru is held out");
  auto val = o;
  val.examples.scene.voices = {"en", "klettres-es"};
  expect_refused(val, "klettres-es is held out");
  auto mask_inputs = smoke(enhancement::kArchLstmMaskMix, "", 2);
  mask_inputs.mask.inputs = 1;
  expect_refused(mask_inputs, "mask: inputs must be 2 for lstmmaskmix");
  auto mono_gains = smoke(enhancement::kArchLstmMask, "", 2);
  mono_gains.mask.gains = 2;  // --mask-gains 2 on the mono model: no interference beam to gain
  expect_refused(mono_gains, "gains: 2 needs the interference input");
  auto seg = o;
  seg.segment_s = 5.0;
  expect_refused(seg, "segment: must be at least 0.1 s and shorter than the example duration");
  auto mix = smoke(enhancement::kArchDemucsMix, "", 2);
  mix.examples.interference = false;
  expect_refused(mix, "demucsmix needs the interference beam");
}

TEST(MasaTrain, PatienceExtendsTheTimeLimitWhileValidationImproves) {
  RunBudget b;
  b.time_limit_min = 120;
  EXPECT_FALSE(b.should_stop(100 * 60, 0));
  EXPECT_TRUE(b.should_stop(121 * 60, 0));  // no patience: the time limit
  b.patience_min = 30;
  EXPECT_FALSE(b.should_stop(121 * 60, 100 * 60));  // best 21 min ago: go on
  EXPECT_TRUE(b.should_stop(131 * 60, 100 * 60));   // 31 min without improvement
  EXPECT_FALSE(b.should_stop(90 * 60, 0));          // never before the time limit
}
