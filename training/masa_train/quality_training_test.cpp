// The quality estimator's training pieces: steering groups, the pairwise ranking loss, the
// within-group Spearman, and a smoke training with the ranking loss on (labels, groups and the
// checkpoint), and bad options refused before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "masa/runtime/array_config.hpp"
#include "masa/scene_signals/signal_provider.hpp"
#include "quality_training.hpp"

namespace fs = std::filesystem;
using namespace masa;
using namespace masa::training;

namespace {

QualityWindow window(uint64_t scene, const std::string& kind, size_t start, double error) {
  QualityWindow w;
  w.scene_seed = scene;
  w.kind = kind;
  w.start = start;
  w.steering_error_deg = error;
  return w;
}

fs::path fresh(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("masa_train_qe_" + name);
  fs::remove_all(p);
  return p;
}

QualityTrainingOptions smoke(const fs::path& out) {
  QualityTrainingOptions o;
  o.data.examples.arrays = {rt::load_array("aira3", rt::default_data_dir())};
  o.data.examples.scene.duration_s = 4.0;
  o.data.min_speech = 0.3;
  o.data.steering_offsets_deg = {0.0, -10.0, 10.0, 25.0};
  o.train_scenes = 2;
  o.validation_scenes = 1;
  o.budget.steps = 6;
  o.out = out;
  o.threads = 1;
  o.render_threads = 1;
  o.batch = 2;
  o.validate_every = 3;
  o.log_every = 1;
  o.rank_weight = 0.5;
  o.rank_groups = 1;
  o.rank_members = 4;
  o.select_by = "within-spearman";
  return o;
}

}  // namespace

TEST(QualityTraining, SteeringGroupsJoinOnlyTheSteeringsOfOneWindow) {
  const std::vector<QualityWindow> w = {
      window(1, "beam", 0, 0),       window(1, "beam", 0, 10),  window(1, "beam", 24000, 0),
      window(1, "lstmmask", 0, 0),   window(1, "lstmmask", 0, 10), window(2, "beam", 0, 0),
      window(1, "mic", 0, 0),        window(1, "mic", 0, 0),   window(1, "beam", 0, -20)};
  const auto g = steering_groups(w);
  ASSERT_EQ(g.size(), 2u);  // scene 1 beam at 0 (three steerings) and scene 1 lstmmask at 0
  EXPECT_EQ(g[0], (std::vector<size_t>{0, 1, 8}));
  EXPECT_EQ(g[1], (std::vector<size_t>{3, 4}));
}

TEST(QualityTraining, DefaultOffsetsAreDenserNearZero) {
  const auto v = default_training_offsets();
  ASSERT_EQ(v.size(), 15u);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_EQ(std::count(v.begin(), v.end(), 30.0), 1);
  EXPECT_EQ(std::count(v.begin(), v.end(), -2.5), 1);
  EXPECT_EQ(std::count_if(v.begin(), v.end(), [](double d) { return std::abs(d) <= 10.0; }), 9);
}

TEST(QualityTraining, RankLossIsSmallForTheRightOrderAndLargeForTheWrongOne) {
  const auto label = torch::tensor({0.9f, 0.8f, 0.5f});
  const auto right = pairwise_rank_loss(torch::tensor({0.95f, 0.7f, 0.2f}), label, 0.005, 0.02).item<double>();
  const auto wrong = pairwise_rank_loss(torch::tensor({0.2f, 0.7f, 0.95f}), label, 0.005, 0.02).item<double>();
  const auto tied = pairwise_rank_loss(torch::tensor({0.5f, 0.5f, 0.5f}), label, 0.005, 0.02).item<double>();
  EXPECT_LT(right, 1e-3);
  EXPECT_GT(wrong, 10.0);
  EXPECT_NEAR(tied, std::log(2.0), 1e-6);
  // Labels closer than the margin carry no order: nothing to learn, and a zero that still backpropagates.
  auto pred = torch::tensor({0.2f, 0.9f}, torch::requires_grad());
  const auto none = pairwise_rank_loss(pred, torch::tensor({0.5f, 0.502f}), 0.005, 0.02);
  EXPECT_EQ(none.item<double>(), 0.0);
  none.backward();
  EXPECT_EQ(pred.grad().abs().sum().item<double>(), 0.0);
}

TEST(QualityTraining, GroupSpearmanAveragesTheGroupsOfThreeOrMore) {
  const std::vector<double> truth = {1, 2, 3, 1, 2, 3, 5, 6};
  const std::vector<double> pred = {1, 2, 3, 3, 2, 1, 0, 9};
  EXPECT_NEAR(mean_group_spearman({{0, 1, 2}, {3, 4, 5}, {6, 7}}, pred, truth), 0.0, 1e-12);
  EXPECT_NEAR(mean_group_spearman({{0, 1, 2}}, pred, truth), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(mean_group_spearman({{6, 7}}, pred, truth)));
}

TEST(QualityTraining, SmokeTrainingWithTheRankingLossLabelsGroupsAndSavesTheBest) {
  const auto out = fresh("smoke");
  const auto o = smoke(out);
  const auto r = train_quality(o, [] { return scene_signals::make_signal_provider({}); });
  EXPECT_EQ(r.steps, 6);
  EXPECT_GT(r.train_windows, 0u);
  // Every labelled window of a beam comes in all four steerings.
  std::ifstream in(out / "train.pt.json");
  const auto j = nlohmann::json::parse(in);
  const auto groups = j.at("groups").get<std::vector<std::vector<size_t>>>();
  ASSERT_FALSE(groups.empty());
  for (const auto& g : groups) EXPECT_EQ(g.size(), 4u);
  EXPECT_TRUE(fs::exists(out / "best.safetensors"));
  ASSERT_TRUE(r.best_validation.contains("steered"));
  ASSERT_TRUE(r.best_validation.contains("within_steering_groups"));
  // Selected by the within-window Spearman: its complement is the validation loss.
  const auto& w = r.best_validation["within_steering_groups"];
  EXPECT_NEAR(r.best_validation["loss"].get<double>(),
              1.0 - 0.5 * (w["stoi_spearman"].get<double>() + w["si_sdr_spearman"].get<double>()), 1e-12);
}

TEST(QualityTraining, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  const auto providers = [] { return scene_signals::make_signal_provider({}); };
  struct Case {
    std::function<void(QualityTrainingOptions&)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](QualityTrainingOptions& o) { o.rank_weight = -1; }, "rank weight: must not be negative"},
      {[](QualityTrainingOptions& o) { o.rank_members = 1; }, "ranking: at least 1 group of 2 windows per step"},
      {[](QualityTrainingOptions& o) { o.select_by = "best"; }, "select-by: 'loss', 'steered-spearman' or 'within-spearman', not 'best'"},
  };
  for (const auto& c : cases) {
    const auto out = fresh("bad");
    auto o = smoke(out);
    c.edit(o);
    try {
      train_quality(o, providers);
      ADD_FAILURE() << "accepted: " << c.message;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), c.message);
    }
    EXPECT_FALSE(fs::exists(out)) << c.message;
  }
}
