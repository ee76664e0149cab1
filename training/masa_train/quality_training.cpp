#include "quality_training.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <stdexcept>

#include "masa/quality_estimation/qe_small.hpp"
#include "qe_torch.hpp"

namespace masa::training {

namespace {

// The windows as one half-precision tensor (memory: 2 bytes per sample) plus the labels.
struct WindowSet {
  torch::Tensor samples;  // (N, W) kHalf
  torch::Tensor stoi, sdr;  // (N) float
  std::vector<std::string> kinds;
  std::vector<double> errors;
  std::vector<std::vector<size_t>> groups;  // steering groups (quality_dataset.hpp)
  size_t size() const { return kinds.size(); }
  bool steered(size_t i) const { return kinds[i] != "mic" && kinds[i] != "noisy" && kinds[i] != "clean"; }
};

WindowSet pack(std::vector<QualityWindow>&& w, int window) {
  WindowSet s;
  s.groups = steering_groups(w);
  const auto n = static_cast<int64_t>(w.size());
  s.samples = torch::empty({n, window}, torch::kHalf);
  s.stoi = torch::empty({n});
  s.sdr = torch::empty({n});
  for (int64_t i = 0; i < n; ++i) {
    auto& q = w[static_cast<size_t>(i)];
    s.samples[i].copy_(torch::from_blob(q.samples.data(), {window}, torch::kFloat32));
    s.stoi[i] = q.stoi;
    s.sdr[i] = q.si_sdr_db;
    s.kinds.push_back(q.kind);
    s.errors.push_back(q.steering_error_deg);
    std::vector<float>().swap(q.samples);
  }
  return s;
}

void save_set(const WindowSet& s, const std::filesystem::path& path) {
  torch::save(std::vector<torch::Tensor>{s.samples, s.stoi, s.sdr}, path.string());
  nlohmann::json j = {{"kinds", s.kinds}, {"errors", s.errors}, {"groups", s.groups}};
  TrainingRun::write_json(path.string() + ".json", j);
}

WindowSet load_set(const std::filesystem::path& path) {
  std::vector<torch::Tensor> t;
  torch::load(t, path.string());
  WindowSet s{t.at(0), t.at(1), t.at(2), {}, {}, {}};
  std::ifstream in(path.string() + ".json");
  const auto j = nlohmann::json::parse(in);
  s.kinds = j.at("kinds").get<std::vector<std::string>>();
  s.errors = j.at("errors").get<std::vector<double>>();
  // Sets labelled before the ranking loss have no groups: they train by regression alone.
  s.groups = j.value("groups", std::vector<std::vector<size_t>>{});
  return s;
}

WindowSet make_or_load(const QualityTrainingOptions& o, const TrainingRun& run, const std::string& name,
                       uint64_t stream, size_t scenes, const QualityDatasetOptions& data,
                       const ProviderFactory& providers) {
  const auto path = run.out() / (name + ".pt");
  if (std::filesystem::exists(path)) {
    std::printf("loading %s\n", path.c_str());
    return load_set(path);
  }
  std::printf("labelling %zu %s scenes\n", scenes, name.c_str());
  std::fflush(stdout);
  auto s = pack(quality_dataset(data, o.seed, stream, scenes, o.render_threads, providers), data.window);
  save_set(s, path);
  return s;
}

torch::Tensor scaled_sdr(const torch::Tensor& db) { return (db - 10.0) / 10.0; }

// Pairs closer than the margin carry no order; the scale is the difference that counts as sure
// (STOI 0.02; SI-SDR 1 dB, i.e. 0.1 on the scaled output).
constexpr double kStoiMargin = 0.005, kStoiScale = 0.02, kSdrMargin = 0.05, kSdrScale = 0.1;

torch::Tensor group_rank_loss(const torch::Tensor& stoi, const torch::Tensor& raw, const torch::Tensor& t_stoi,
                              const torch::Tensor& t_sdr) {
  return pairwise_rank_loss(stoi, t_stoi, kStoiMargin, kStoiScale) +
         pairwise_rank_loss(raw, scaled_sdr(t_sdr), kSdrMargin, kSdrScale);
}

nlohmann::json validate_on(QeTorch& model, const WindowSet& s, const std::string& select_by, double& loss) {
  torch::NoGradGuard ng;
  model->eval();
  std::vector<double> sp, st, dp, dt;
  double l1 = 0;
  const int64_t n = static_cast<int64_t>(s.size());
  for (int64_t at = 0; at < n; at += 64) {
    const int64_t k = std::min<int64_t>(64, n - at);
    const auto x = s.samples.narrow(0, at, k).to(torch::kFloat32);
    auto [stoi, raw] = model->forward(x);
    const auto ts = s.stoi.narrow(0, at, k), td = s.sdr.narrow(0, at, k);
    l1 += (torch::abs(stoi - ts).sum() + torch::abs(raw - scaled_sdr(td)).sum()).item<double>();
    const auto db = raw * 10.0 + 10.0;
    for (int64_t i = 0; i < k; ++i) {
      sp.push_back(stoi[i].item<double>());
      st.push_back(ts[i].item<double>());
      dp.push_back(db[i].item<double>());
      dt.push_back(td[i].item<double>());
    }
  }
  l1 /= static_cast<double>(n);
  model->train();
  auto j = quality_scores(sp, st, dp, dt);
  j["l1"] = l1;
  std::vector<double> ssp, sst, sdp, sdt;
  for (size_t i = 0; i < s.size(); ++i)
    if (s.steered(i)) {
      ssp.push_back(sp[i]);
      sst.push_back(st[i]);
      sdp.push_back(dp[i]);
      sdt.push_back(dt[i]);
    }
  if (!ssp.empty()) j["steered"] = quality_scores(ssp, sst, sdp, sdt);
  if (!s.groups.empty())
    j["within_steering_groups"] = {{"groups", s.groups.size()},
                                   {"stoi_spearman", mean_group_spearman(s.groups, sp, st)},
                                   {"si_sdr_spearman", mean_group_spearman(s.groups, dp, dt)}};
  if (select_by == "steered-spearman" && j.contains("steered"))
    loss = 1.0 - 0.5 * (j["steered"]["stoi"]["spearman"].get<double>() + j["steered"]["si_sdr"]["spearman"].get<double>());
  else if (select_by == "within-spearman" && j.contains("within_steering_groups"))
    loss = 1.0 - 0.5 * (j["within_steering_groups"]["stoi_spearman"].get<double>() +
                        j["within_steering_groups"]["si_sdr_spearman"].get<double>());
  else
    loss = l1;
  j["loss"] = loss;
  return j;
}

}  // namespace

torch::Tensor pairwise_rank_loss(const torch::Tensor& pred, const torch::Tensor& label, double margin, double scale) {
  const auto dp = pred.unsqueeze(1) - pred.unsqueeze(0);
  const auto dl = label.unsqueeze(1) - label.unsqueeze(0);
  const auto ordered = dl > margin;
  if (ordered.sum().item<int64_t>() == 0) return pred.sum() * 0.0;
  return torch::softplus(-dp / scale).masked_select(ordered).mean();
}

nlohmann::json quality_scores(const std::vector<double>& sp, const std::vector<double>& st,
                              const std::vector<double>& dp, const std::vector<double>& dt) {
  auto mae = [](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += std::abs(a[i] - b[i]);
    return a.empty() ? NAN : s / static_cast<double>(a.size());
  };
  return {{"windows", sp.size()},
          {"stoi", {{"mae", mae(sp, st)}, {"pearson", pearson(sp, st)}, {"spearman", spearman(sp, st)}}},
          {"si_sdr", {{"mae_db", mae(dp, dt)}, {"pearson", pearson(dp, dt)}, {"spearman", spearman(dp, dt)}}}};
}

QualityTrainingResult train_quality(const QualityTrainingOptions& o, const ProviderFactory& providers) {
  if (o.batch < 1) throw std::invalid_argument("batch: must be at least 1");
  if (o.train_scenes < 1 || o.validation_scenes < 1) throw std::invalid_argument("scenes: at least 1 of each");
  if (o.data.window < quality::kQeMinSamples) throw std::invalid_argument("window: too short");
  if (o.rank_weight < 0) throw std::invalid_argument("rank weight: must not be negative");
  if (o.rank_weight > 0 && (o.rank_groups < 1 || o.rank_members < 2))
    throw std::invalid_argument("ranking: at least 1 group of 2 windows per step");
  if (o.select_by != "loss" && o.select_by != "steered-spearman" && o.select_by != "within-spearman")
    throw std::invalid_argument("select-by: 'loss', 'steered-spearman' or 'within-spearman', not '" + o.select_by + "'");
  for (const auto& v : o.data.examples.scene.voices)
    if (v == "ru") throw std::invalid_argument("voices: ru is held out for evaluation; never train on it");
  torch::set_num_threads(o.threads);
  torch::manual_seed(o.seed);
  QeTorch model;
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(o.learning_rate));
  TrainingRun run(o.out);
  QualityTrainingResult r;
  r.best_validation_loss = INFINITY;
  double earlier_s = 0;
  const bool resuming = run.resuming(o.resume);
  WallClock clock0;
  const WindowSet train = make_or_load(o, run, "train", 1, o.train_scenes, o.data, providers);
  QualityDatasetOptions vdata = o.data;
  vdata.examples.scene.speech_subset = "validation";
  vdata.examples.scene.voices = validation_voices(vdata.examples.scene.voices);
  const WindowSet val = make_or_load(o, run, "validation", 2, o.validation_scenes, vdata, providers);
  r.train_windows = train.size();
  r.validation_windows = val.size();
  if (train.size() < static_cast<size_t>(o.batch)) throw std::runtime_error("fewer labelled windows than one batch");
  std::printf("%zu training windows (%zu steering groups), %zu validation windows (labelled in %s)\n", train.size(),
              train.groups.size(), val.size(), clock_text(clock0.seconds()).c_str());
  if (o.rank_weight > 0 && train.groups.empty())
    throw std::runtime_error("ranking loss asked for, but no training window has a steering group");

  if (resuming) {
    const auto st = run.load_checkpoint(model, optimizer);
    r.steps = st.at("step");
    earlier_s = st.at("wall_s");
    r.best_validation_loss = st.at("best_validation_loss");
    r.best_step = st.at("best_step");
    r.best_validation = st.value("best_validation", nlohmann::json{});
  } else {
    // Fixed per-band feature statistics from (up to) 1024 training windows.
    torch::NoGradGuard ng;
    const int64_t k = std::min<int64_t>(1024, static_cast<int64_t>(train.size()));
    std::vector<torch::Tensor> mels;
    for (int64_t at = 0; at < k; at += 64)
      mels.push_back(model->log_mel(train.samples.narrow(0, at, std::min<int64_t>(64, k - at)).to(torch::kFloat32)));
    const auto all = torch::cat(mels, 0).permute({1, 0, 2}).reshape({quality::kQeMels, -1});
    model->set_feature_norm(all.mean(1), all.std(1).clamp_min(1e-3));
  }
  WallClock clock(earlier_s + (resuming ? 0.0 : clock0.seconds()));

  const int64_t per_epoch = static_cast<int64_t>(train.size()) / o.batch;
  std::vector<int64_t> perm;
  int64_t perm_epoch = -1;
  double running = 0;
  int running_n = 0;
  const int64_t first = r.steps;
  const double loop_start = clock.this_segment();
  auto save = [&](const nlohmann::json& v) {
    nlohmann::json st = {{"step", r.steps},
                         {"wall_s", clock.seconds()},
                         {"best_validation_loss", r.best_validation_loss},
                         {"best_step", r.best_step},
                         {"best_validation", r.best_validation},
                         {"last_validation", v}};
    run.save_checkpoint(st, model, optimizer);
  };
  auto validate_now = [&] {
    double vl = 0;
    auto v = validate_on(model, val, o.select_by, vl);
    if (vl < r.best_validation_loss) {
      r.best_validation_loss = vl;
      r.best_step = r.steps;
      r.best_validation = v;
      save_qe_safetensors(model, o.out / "best.safetensors",
                          {{"trained_by", "masa-train"},
                           {"training_seed", std::to_string(o.seed)},
                           {"training_steps", std::to_string(r.steps)}});
    }
    run.log({{"step", r.steps}, {"validation", v}, {"wall_s", clock.seconds()}});
    std::printf("step %lld validation loss %.4f  STOI MAE %.3f rho %.3f  SI-SDR MAE %.2f dB rho %.3f\n",
                static_cast<long long>(r.steps), vl, v["stoi"]["mae"].get<double>(),
                v["stoi"]["spearman"].get<double>(), v["si_sdr"]["mae_db"].get<double>(),
                v["si_sdr"]["spearman"].get<double>());
    std::fflush(stdout);
    save(v);
  };
  model->train();
  while (r.steps < o.budget.steps) {
    if (o.budget.out_of_time(clock.seconds())) {
      std::printf("time limit reached at step %lld\n", static_cast<long long>(r.steps));
      break;
    }
    const int64_t epoch = r.steps / per_epoch, b = r.steps % per_epoch;
    if (epoch != perm_epoch) {
      perm.resize(train.size());
      std::iota(perm.begin(), perm.end(), 0);
      std::mt19937_64 rng(derive_seed(o.seed, 5, static_cast<uint64_t>(epoch)));
      std::shuffle(perm.begin(), perm.end(), rng);
      perm_epoch = epoch;
    }
    std::vector<int64_t> picked(perm.begin() + b * o.batch, perm.begin() + (b + 1) * o.batch);
    // The ranking part of the batch: groups and members drawn from the step's own seed, so a
    // resumed run draws what an unbroken one would.
    std::vector<std::pair<int64_t, int64_t>> spans;  // [begin, end) in `picked`
    if (o.rank_weight > 0) {
      std::mt19937_64 rng(derive_seed(o.seed, 6, static_cast<uint64_t>(r.steps)));
      for (int g = 0; g < o.rank_groups; ++g) {
        auto members = train.groups[rng() % train.groups.size()];
        std::shuffle(members.begin(), members.end(), rng);
        members.resize(std::min(members.size(), static_cast<size_t>(o.rank_members)));
        const auto begin = static_cast<int64_t>(picked.size());
        for (size_t m : members) picked.push_back(static_cast<int64_t>(m));
        spans.emplace_back(begin, static_cast<int64_t>(picked.size()));
      }
    }
    const auto idx = torch::tensor(picked);
    const auto x = train.samples.index_select(0, idx).to(torch::kFloat32);
    auto [stoi, raw] = model->forward(x);
    const auto t_stoi = train.stoi.index_select(0, idx), t_sdr = train.sdr.index_select(0, idx);
    auto loss = torch::l1_loss(stoi, t_stoi) + torch::l1_loss(raw, scaled_sdr(t_sdr));
    if (!spans.empty()) {
      auto rank = torch::zeros({});
      for (const auto& [b0, b1] : spans)
        rank = rank + group_rank_loss(stoi.slice(0, b0, b1), raw.slice(0, b0, b1), t_stoi.slice(0, b0, b1),
                                      t_sdr.slice(0, b0, b1));
      loss = loss + o.rank_weight * rank / static_cast<double>(spans.size());
    }
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    ++r.steps;
    running += loss.item<double>();
    ++running_n;
    if (r.steps % o.log_every == 0) {
      const double seg_s = clock.this_segment() - loop_start;
      const double per_step = seg_s / static_cast<double>(r.steps - first);
      std::printf("step %lld/%lld (epoch %lld) loss %.4f  %.1f windows/s  ETA %s\n", static_cast<long long>(r.steps),
                  static_cast<long long>(o.budget.steps), static_cast<long long>(epoch), running / running_n,
                  o.batch / per_step,
                  clock_text(o.budget.eta_s(r.steps, r.steps - first, seg_s, clock.seconds())).c_str());
      std::fflush(stdout);
      run.log({{"step", r.steps}, {"loss", running / running_n}, {"wall_s", clock.seconds()}});
      running = 0;
      running_n = 0;
    }
    if (r.steps % o.validate_every == 0) validate_now();
  }
  if (r.steps % o.validate_every != 0 || r.steps == first) validate_now();
  r.wall_s = clock.seconds();
  return r;
}

}  // namespace masa::training
