#include "enhancer_training.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "demucs_torch.hpp"
#include "lstm_mask_torch.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"

namespace masa::training {

namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void validate(const EnhancerTrainingOptions& o) {
  check(o.arch == enhancement::kArchDemucs || o.arch == enhancement::kArchDemucsMix || is_mask_arch(o.arch),
        "arch: expected demucs, demucsmix, lstmmask or lstmmaskmix, got '" + o.arch + "'");
  if (is_mask_arch(o.arch)) {
    o.mask.validate();
    check(o.mask.inputs == (is_mix_arch(o.arch) ? 2 : 1), "mask: inputs must be 2 for lstmmaskmix, 1 for lstmmask");
    check(o.mask.sample_rate == kModelRate, "mask: sample_rate must be 16000");
  } else {
    o.model.validate();
    check(o.model.chin == 1 && o.model.chout == 1, "model: the agents need a mono model (chin = chout = 1)");
    check(o.model.sample_rate == kModelRate, "model: sample_rate must be 16000");
  }
  check(o.batch >= 1, "batch: must be at least 1");
  check(o.segment_s >= 0.1 && o.segment_s < o.examples.scene.duration_s,
        "segment: must be at least 0.1 s and shorter than the example duration");
  check(o.learning_rate > 0, "lr: must be positive");
  check(o.threads >= 1, "threads: must be at least 1");
  check(o.budget.steps >= 1, "steps: must be at least 1");
  check(o.validate_every >= 1 && o.log_every >= 1, "log/validation intervals must be at least 1");
  check(o.validation_examples >= 1, "validation examples: at least 1");
  for (const auto& v : o.examples.scene.voices) {
    check(v != "ru", "voices: ru is held out for evaluation; never train on it");
    check(!speech::is_held_out_voice(v), "voices: " + v + " is held out (Russian recordings and the validation talker " +
                                             speech::kValidationVoice + " are never trained on)");
  }
  check(!is_mix_arch(o.arch) || o.examples.interference,
        o.arch + " needs the interference beam (examples.interference)");
}

// The network being trained: a Demucs(Mix) or an LstmMask(Mix), behind one face for the loop.
struct EnhancerNet {
  DemucsTorch demucs{nullptr};
  LstmMaskTorch mask{nullptr};
  explicit EnhancerNet(const EnhancerTrainingOptions& o) {
    if (is_mask_arch(o.arch)) {
      mask = LstmMaskTorch(o.mask);
    } else {
      demucs = DemucsTorch(o.model, o.arch);
      demucs->rescale_convs(o.model.rescale);
    }
  }
  torch::nn::Module& module() {
    if (mask.is_empty()) return *demucs;
    return *mask;
  }
  std::map<std::string, nn::Tensor> state() const { return mask.is_empty() ? demucs->state() : mask->state(); }
};

torch::Tensor to_tensor(const float* x, int64_t n) {
  return torch::from_blob(const_cast<float*>(x), {n}, torch::kFloat32).clone();
}

// m split into the target as the beam passes it, a·clean with a = <m, clean>/<clean, clean> the
// least-squares gain, and the rest (docs/training.md §8.2 step 2).
struct BeamParts {
  torch::Tensor speech, noise;
};
BeamParts split_beam(const torch::Tensor& m, const torch::Tensor& clean) {
  const auto a = (m * clean).sum(-1, true) / ((clean * clean).sum(-1, true) + 1e-8);
  return {a * clean, m - a * clean};
}

struct Batch {
  torch::Tensor m, q, clean;  // (B, 1, T)
};

Batch draw_batch(const EnhancerTrainingOptions& o, const ExamplePool& pool, int64_t step, int64_t seg) {
  std::mt19937_64 rng(derive_seed(o.seed, 3, static_cast<uint64_t>(step)));
  const bool mix = is_mix_arch(o.arch);
  std::vector<torch::Tensor> ms, qs, cs;
  for (int b = 0; b < o.batch; ++b) {
    const TrainingExample* ex = nullptr;
    size_t off = 0;
    for (int attempt = 0; attempt < 4; ++attempt) {
      ex = &pool[rng() % pool.size()];
      const size_t n = ex->clean.size();
      off = n > static_cast<size_t>(seg) ? rng() % (n - static_cast<size_t>(seg)) : 0;
      const double t0 = static_cast<double>(off) / kModelRate;
      if (activity_share(ex->activity, t0, t0 + o.segment_s) >= o.min_activity) break;
    }
    auto take = [&](const std::vector<float>& v) {
      std::vector<float> s(static_cast<size_t>(seg), 0.0f);
      std::copy_n(v.begin() + static_cast<std::ptrdiff_t>(off),
                  std::min<size_t>(static_cast<size_t>(seg), v.size() - off), s.begin());
      return to_tensor(s.data(), seg);
    };
    ms.push_back(take(ex->target_beam));
    cs.push_back(take(ex->clean));
    if (mix) qs.push_back(take(ex->interference_beam));
  }
  Batch out;
  out.m = torch::stack(ms).unsqueeze(1);
  out.clean = torch::stack(cs).unsqueeze(1);
  if (mix) out.q = torch::stack(qs).unsqueeze(1);
  if (!mix && o.batch > 1 && std::uniform_real_distribution<double>(0, 1)(rng) < o.remix_probability) {
    // Remix (the denoiser's augmentation): every segment's target part gets another segment's rest.
    std::vector<int64_t> perm(static_cast<size_t>(o.batch));
    for (int b = 0; b < o.batch; ++b) perm[static_cast<size_t>(b)] = b;
    std::shuffle(perm.begin(), perm.end(), rng);
    const auto parts = split_beam(out.m, out.clean);
    out.m = parts.speech + parts.noise.index_select(0, torch::tensor(perm, torch::kInt64));
  }
  return out;
}

struct Losses {
  torch::Tensor total;
  torch::Tensor speech_estimate;
};

// The targets are the beam's own parts: speech = a·clean, noise = m − a·clean, so speech + noise
// is exactly the input and the model only has to take away, never to re-scale (the reference
// trains on clean at gain 1 with the input rebuilt as noise + clean; here that rebuilt input
// differed from real beams enough that validation on real beams lost 4 dB).
Losses compute_loss(EnhancerNet& model, const EnhancerTrainingOptions& o, const torch::Tensor& m,
                    const torch::Tensor& q, const torch::Tensor& clean) {
  const auto parts = split_beam(m, clean);
  if (!model.mask.is_empty()) {
    // The mask models only take away from the beam: their one output is the speech part.
    auto y = is_mix_arch(o.arch) ? model.mask->forward(m, q) : model.mask->forward(m);
    return {enhancer_loss(y, parts.speech, o.loss), y};
  }
  if (o.arch == enhancement::kArchDemucs) {
    auto y = model.demucs->forward(m);
    return {enhancer_loss(y, parts.speech, o.loss), y};
  }
  auto [s_hat, n_hat] = model.demucs->forward_mix(m, q);
  return {enhancer_loss(s_hat, parts.speech, o.loss) + enhancer_loss(n_hat, parts.noise, o.loss), s_hat};
}

nlohmann::json run_validation(EnhancerNet& model, const EnhancerTrainingOptions& o,
                              const std::vector<TrainingExample>& set) {
  torch::NoGradGuard ng;
  model.module().eval();
  double loss = 0, sdr_in = 0, sdr_out = 0;
  for (const auto& ex : set) {
    const auto n = static_cast<int64_t>(ex.clean.size());
    const auto m = to_tensor(ex.target_beam.data(), n).view({1, 1, n});
    const auto c = to_tensor(ex.clean.data(), n).view({1, 1, n});
    torch::Tensor q;
    if (is_mix_arch(o.arch)) q = to_tensor(ex.interference_beam.data(), n).view({1, 1, n});
    const auto l = compute_loss(model, o, m, q, c);
    loss += l.total.item<double>();
    const auto y = l.speech_estimate.contiguous();
    sdr_in += metrics::si_sdr(ex.clean, ex.target_beam);
    sdr_out += metrics::si_sdr(std::span<const float>(ex.clean),
                               std::span<const float>(y.data_ptr<float>(), static_cast<size_t>(n)));
  }
  model.module().train();
  const auto k = static_cast<double>(set.size());
  return {{"loss", loss / k}, {"si_sdr_in_db", sdr_in / k}, {"si_sdr_out_db", sdr_out / k}};
}

}  // namespace

bool is_mix_arch(const std::string& arch) {
  return arch == enhancement::kArchDemucsMix || arch == enhancement::kArchLstmMaskMix;
}
bool is_mask_arch(const std::string& arch) {
  return arch == enhancement::kArchLstmMask || arch == enhancement::kArchLstmMaskMix;
}

std::map<std::string, std::string> enhancer_metadata(const EnhancerTrainingOptions& o, int64_t step) {
  auto meta = is_mask_arch(o.arch) ? o.mask.to_metadata() : o.model.to_metadata();
  meta["architecture"] = o.arch;
  meta["trained_by"] = "masa-train";
  meta["training_seed"] = std::to_string(o.seed);
  meta["training_steps"] = std::to_string(step);
  return meta;
}

EnhancerTrainingResult train_enhancer(const EnhancerTrainingOptions& o, const ProviderFactory& providers) {
  validate(o);
  torch::set_num_threads(o.threads);
  torch::manual_seed(static_cast<uint64_t>(o.seed));
  EnhancerNet model(o);
  torch::optim::Adam optimizer(model.module().parameters(), torch::optim::AdamOptions(o.learning_rate));

  TrainingRun run(o.out);
  EnhancerTrainingResult r;
  r.best_validation_loss = INFINITY;
  double earlier_s = 0, best_wall_s = 0;
  if (run.resuming(o.resume)) {
    if (run.read_state().value("arch", "") != o.arch)
      throw std::invalid_argument("the checkpoint is of another architecture");
    const auto st = model.mask.is_empty() ? run.load_checkpoint(model.demucs, optimizer)
                                          : run.load_checkpoint(model.mask, optimizer);
    r.steps = st.at("step");
    earlier_s = st.at("wall_s");
    r.audio_s = st.at("audio_s");
    r.best_validation_loss = st.at("best_validation_loss");
    r.best_step = st.at("best_step");
    // Checkpoints from before the patience rule lack it: count from the resume.
    best_wall_s = st.value("best_wall_s", st.at("wall_s").get<double>());
    r.best_validation = st.value("best_validation", nlohmann::json{});
    set_learning_rate(optimizer, o.learning_rate);
    std::printf("resuming %s at step %lld, learning rate %g\n", o.out.c_str(), static_cast<long long>(r.steps),
                o.learning_rate);
    run.log({{"step", r.steps}, {"resume", true}, {"learning_rate", o.learning_rate}, {"wall_s", earlier_s}});
  }
  WallClock clock(earlier_s);

  std::printf("rendering %zu validation examples\n", o.validation_examples);
  std::fflush(stdout);
  ExampleOptions val_examples = o.examples;
  val_examples.scene.speech_subset = "validation";
  val_examples.scene.voices = validation_voices(o.examples.scene.voices);
  const auto validation = render_examples(val_examples, o.seed, 2, o.validation_examples, o.pool.threads, providers);
  PoolOptions po = o.pool;
  po.seed = o.seed;
  po.stream = 1;
  ExamplePool pool(o.examples, po, providers);
  std::printf("rendering the example pool (%zu scenes of %.1f s)\n", po.size, o.examples.scene.duration_s);
  std::fflush(stdout);
  pool.advance_to(r.steps);

  const auto seg = static_cast<int64_t>(std::lround(o.segment_s * kModelRate));
  const double step_audio = static_cast<double>(o.batch) * static_cast<double>(seg) / kModelRate;
  const int64_t first = r.steps;
  const double loop_start = clock.this_segment();  // rates and ETA leave the rendering out
  double running = 0;
  int running_n = 0;
  auto save = [&](const nlohmann::json& val) {
    nlohmann::json st = {{"arch", o.arch},
                         {"step", r.steps},
                         {"wall_s", clock.seconds()},
                         {"audio_s", r.audio_s},
                         {"best_validation_loss", r.best_validation_loss},
                         {"best_step", r.best_step},
                         {"best_wall_s", best_wall_s},
                         {"best_validation", r.best_validation},
                         {"last_validation", val},
                         {"examples_rendered", pool.rendered()}};
    if (model.mask.is_empty()) {
      run.save_checkpoint(st, model.demucs, optimizer);
    } else {
      run.save_checkpoint(st, model.mask, optimizer);
    }
  };
  auto validate_now = [&] {
    const auto val = run_validation(model, o, validation);
    const double vl = val.at("loss");
    if (vl < r.best_validation_loss) {
      r.best_validation_loss = vl;
      r.best_step = r.steps;
      best_wall_s = clock.seconds();
      r.best_validation = val;
      nn::write_safetensors(o.out / "best.safetensors", model.state(), enhancer_metadata(o, r.steps));
    }
    run.log({{"step", r.steps}, {"validation", val}, {"wall_s", clock.seconds()}, {"audio_s", r.audio_s}});
    std::printf("step %lld validation loss %.4f  SI-SDR %.2f -> %.2f dB  (best %.4f at step %lld)\n",
                static_cast<long long>(r.steps), vl, val.at("si_sdr_in_db").get<double>(),
                val.at("si_sdr_out_db").get<double>(), r.best_validation_loss, static_cast<long long>(r.best_step));
    std::fflush(stdout);
    save(val);
  };

  model.module().train();
  while (r.steps < o.budget.steps) {
    if (o.budget.should_stop(clock.seconds(), best_wall_s)) {
      std::printf("time limit reached at step %lld (best validation %.0f min ago)\n", static_cast<long long>(r.steps),
                  (clock.seconds() - best_wall_s) / 60.0);
      break;
    }
    pool.advance_to(r.steps);
    const Batch b = draw_batch(o, pool, r.steps, seg);
    optimizer.zero_grad();
    const auto l = compute_loss(model, o, b.m, b.q, b.clean);
    l.total.backward();
    if (o.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model.module().parameters(), o.grad_clip);
    optimizer.step();
    ++r.steps;
    r.audio_s += step_audio;
    running += l.total.item<double>();
    ++running_n;
    if (r.steps % o.log_every == 0) {
      const double seg_s = clock.this_segment() - loop_start;
      const double rate = static_cast<double>(r.steps - first) * step_audio / std::max(seg_s, 1e-9);
      const double eta = o.budget.eta_s(r.steps, r.steps - first, seg_s, clock.seconds());
      std::printf("step %lld/%lld loss %.4f  %.1f audio s/s  %.2f h of audio  ETA %s\n",
                  static_cast<long long>(r.steps), static_cast<long long>(o.budget.steps), running / running_n, rate,
                  r.audio_s / 3600.0, clock_text(eta).c_str());
      std::fflush(stdout);
      run.log({{"step", r.steps}, {"loss", running / running_n}, {"audio_s_per_s", rate}, {"wall_s", clock.seconds()}});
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
