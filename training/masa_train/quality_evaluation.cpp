#include "quality_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "enhancer_evaluation.hpp"
#include "masa/audio_io/wav_file.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/metrics/stoi.hpp"
#include "masa/quality_estimation/qe_small.hpp"
#include "masa/scene_truth/scene_truth.hpp"
#include "masa/sim/trajectory.hpp"
#include "quality_training.hpp"

namespace masa::training {

namespace {

struct Estimator {
  explicit Estimator(const std::filesystem::path& path, int max_samples) : weights(quality::QeSmallWeights::load(path)) {
    qe.configure(weights, max_samples);
  }
  quality::QualityEstimate operator()(std::span<const float> x) { return qe.process(x); }
  quality::QeSmallWeights weights;
  quality::QeSmall qe;
};

nlohmann::json score(const std::vector<const QualityWindow*>& ws, const std::vector<quality::QualityEstimate>& est) {
  std::vector<double> sp, st, dp, dt;
  for (size_t i = 0; i < ws.size(); ++i) {
    sp.push_back(est[i].stoi);
    st.push_back(ws[i]->stoi);
    dp.push_back(est[i].si_sdr_db);
    dt.push_back(ws[i]->si_sdr_db);
  }
  return quality_scores(sp, st, dp, dt);
}

}  // namespace

nlohmann::json evaluate_quality(const std::filesystem::path& model, const std::vector<QualityWindow>& set) {
  if (set.empty()) throw std::invalid_argument("no windows to evaluate on");
  size_t longest = 0;
  for (const auto& w : set) longest = std::max(longest, w.samples.size());
  Estimator est(model, static_cast<int>(longest));
  std::vector<quality::QualityEstimate> all;
  std::vector<const QualityWindow*> ptrs;
  for (const auto& w : set) {
    all.push_back(est(w.samples));
    ptrs.push_back(&w);
  }
  nlohmann::json out = {{"model", model.string()}, {"overall", score(ptrs, all)}};
  std::map<std::string, std::pair<std::vector<const QualityWindow*>, std::vector<quality::QualityEstimate>>> by_kind;
  std::vector<const QualityWindow*> steered;
  std::vector<quality::QualityEstimate> steered_est;
  for (size_t i = 0; i < set.size(); ++i) {
    by_kind[set[i].kind].first.push_back(&set[i]);
    by_kind[set[i].kind].second.push_back(all[i]);
    if (set[i].steered()) {
      steered.push_back(&set[i]);
      steered_est.push_back(all[i]);
    }
  }
  for (const auto& [k, v] : by_kind) out["by_kind"][k] = score(v.first, v.second);
  if (!steered.empty()) out["steered_0_30"] = score(steered, steered_est);
  // Within each window's steerings (same scene, kind and start): is the order right?
  const auto groups = steering_groups(set);
  std::vector<double> sp, st, dp, dt;
  for (size_t i = 0; i < set.size(); ++i) {
    sp.push_back(all[i].stoi);
    st.push_back(set[i].stoi);
    dp.push_back(all[i].si_sdr_db);
    dt.push_back(set[i].si_sdr_db);
  }
  if (!groups.empty())
    out["within_steering_groups"] = {{"groups", groups.size()},
                                     {"stoi_spearman", mean_group_spearman(groups, sp, st)},
                                     {"si_sdr_spearman", mean_group_spearman(groups, dp, dt)}};
  return out;
}

nlohmann::json sweep_quality(const QualitySweepOptions& o) {
  const auto truth = scene::read_truth(o.scene_dir / "truth.json");
  const auto mix = audio_io::read_audio(o.scene_dir / "mixture.wav");
  if (!truth.array) throw std::runtime_error(o.scene_dir.string() + ": truth.json has no array");
  const ArrayGeometry& array = *truth.array;
  const scene::TruthSource* target = truth.target();
  if (target == nullptr) throw std::runtime_error(o.scene_dir.string() + ": truth.json has no target source");
  std::vector<sim::AzimuthKnot> knots;
  for (const auto& k : target->azimuth) knots.push_back({k.t, k.deg});
  std::vector<sim::Interval> activity(target->activity.begin(), target->activity.end());
  const auto clean_file = audio_io::read_audio(o.scene_dir / "refs" / (target->id + ".image.16k.wav"));
  const std::vector<float>& clean = clean_file.samples;

  Estimator est(o.model, o.window);
  beamforming::BeamformerParams p;
  p.method = o.method;
  p.sample_rate = mix.sample_rate;
  nlohmann::json rows = nlohmann::json::array();
  double best_stoi = -INFINITY, best_sdr = -INFINITY, at_stoi = NAN, at_sdr = NAN;
  for (double off : o.offsets_deg) {
    std::vector<float> t48, i48;
    beamform_mixture(mix.samples, mix.channels, array, p, knots, off, t48, i48);
    auto y = to_model_rate(t48, mix.sample_rate);
    // Two-input enhancers get the interference beam; the others ignore it.
    if (!o.enhancer.empty()) y = enhance_blocks(o.enhancer, y, to_model_rate(i48, mix.sample_rate), 8192);
    const size_t n = std::min(y.size(), clean.size()), w = static_cast<size_t>(o.window);
    double es = 0, ed = 0, ts = 0, td = 0;
    int k = 0;
    for (size_t at = 0; at + w <= n; at += static_cast<size_t>(o.hop)) {
      const double t0 = static_cast<double>(at) / kModelRate;
      if (activity_share(activity, t0, t0 + static_cast<double>(w) / kModelRate) < o.min_speech) continue;
      std::span<const float> yw(y.data() + at, w), cw(clean.data() + at, w);
      const auto e = est(yw);
      es += e.stoi;
      ed += e.si_sdr_db;
      ts += metrics::stoi(cw, yw, kModelRate);
      td += metrics::si_sdr(cw, yw);
      ++k;
    }
    if (k == 0) throw std::runtime_error(o.scene_dir.string() + ": no window with enough target speech");
    const double kk = k;
    rows.push_back({{"offset_deg", off},
                    {"windows", k},
                    {"stoi_estimate", es / kk},
                    {"si_sdr_estimate_db", ed / kk},
                    {"stoi_true", ts / kk},
                    {"si_sdr_true_db", td / kk}});
    if (es / kk > best_stoi) {
      best_stoi = es / kk;
      at_stoi = off;
    }
    if (ed / kk > best_sdr) {
      best_sdr = ed / kk;
      at_sdr = off;
    }
  }
  return {{"scene", o.scene_dir.string()},
          {"model", o.model.string()},
          {"enhancer", o.enhancer.string()},
          {"target_doa_deg", sim::azimuth_at(knots, 0.0)},
          {"rows", rows},
          {"stoi_peak_offset_deg", at_stoi},
          {"si_sdr_peak_offset_deg", at_sdr}};
}

}  // namespace masa::training
