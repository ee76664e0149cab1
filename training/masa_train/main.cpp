// masa-train: trains the project's own models on simulated scenes (docs/training.md §8.3, §8.4).
//   masa-train demucs    --out DIR [--steps N] [--time-limit MIN] [--export models/demucs-small.safetensors]
//   masa-train demucsmix --out DIR ...
//   masa-train lstmmask  --out DIR ...   (and lstmmaskmix: the streaming STFT-mask enhancers)
//   masa-train eval-enhancer --model FILE [--scenes N] [--voices ru]
// Long runs belong in the background (nohup ... &); a killed run continues with --resume.
#include <CLI/CLI.hpp>
#include <malloc.h>
#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "enhancer_evaluation.hpp"
#include "enhancer_training.hpp"
#include "quality_evaluation.hpp"
#include "quality_training.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/scene_signals/signal_provider.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"
#include "training_run.hpp"

namespace fs = std::filesystem;
using namespace masa;
using namespace masa::training;

namespace {

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (i == 0) a = fs::path(a).filename().string();
    s += (i ? " " : "") + a;
  }
  return s;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// Scene and beamformer choices shared by every command.
struct SceneArgs {
  std::string arrays = "aira3,testbench,8soundusb_carboard";
  std::string voices = "all";
  std::string methods = "phase";
  double duration_s = 6.0;
  double min_error = 0.0, max_error = 0.0;

  void add(CLI::App& app) {
    app.add_option("--arrays", arrays, "arrays to simulate (names or YAML paths), one drawn per scene")
        ->capture_default_str();
    app.add_option("--voices", voices,
                   "speech voices, or 'all': every installed training voice (training: never a held-out one)")
        ->capture_default_str();
    app.add_option("--methods", methods, "beamformers: phase, mvdr (one drawn per scene)")->capture_default_str();
    app.add_option("--duration", duration_s, "seconds per simulated scene")->capture_default_str();
    app.add_option("--min-steering-error", min_error, "smallest |steering error| (degrees)")->capture_default_str();
    app.add_option("--max-steering-error", max_error, "largest |steering error| (degrees)")->capture_default_str();
  }
  ExampleOptions build(bool interference) const {
    ExampleOptions e;
    const fs::path data = rt::default_data_dir();
    for (const auto& a : split(arrays)) e.arrays.push_back(rt::load_array(a, data));
    e.scene.voices = voices == "all" ? speech::SpeechCorpus().training_voices() : split(voices);
    e.scene.duration_s = duration_s;
    e.min_steering_error_deg = min_error;
    e.max_steering_error_deg = max_error;
    e.methods.clear();
    for (const auto& m : split(methods)) {
      if (m == "phase") e.methods.push_back(beamforming::Method::PhaseMask);
      else if (m == "mvdr") e.methods.push_back(beamforming::Method::Mvdr);
      else throw CLI::ValidationError("--methods", "expected phase or mvdr, got '" + m + "'");
    }
    if (e.methods.empty()) throw CLI::ValidationError("--methods", "give at least one beamformer");
    e.interference = interference;
    return e;
  }
};

// Options every training command has.
void add_run_options(CLI::App& app, std::string& out, std::string& export_to, RunBudget& budget, bool& resume,
                     uint64_t& seed, int& threads) {
  app.add_option("--out", out, "run folder (checkpoints, log.jsonl, best.safetensors)")->required();
  app.add_option("--export", export_to, "copy the best model here at the end (+ .training.json)");
  app.add_option("--steps", budget.steps, "training steps")->capture_default_str();
  app.add_option("--time-limit", budget.time_limit_min, "stop after this many minutes (0 = none)")
      ->capture_default_str();
  app.add_option("--patience", budget.patience_min,
                 "enhancers: past --time-limit, go on while validation improved within this many minutes")
      ->capture_default_str();
  app.add_flag("--resume", resume, "continue the checkpoint in --out");
  app.add_option("--seed", seed, "seed of the weights, the scenes and the batches")->capture_default_str();
  app.add_option("--threads", threads, "torch threads")->capture_default_str();
}

// Writes the run's training.json and, when asked, copies the best model and the card data.
void finish_run(const std::string& out, const std::string& export_to, const nlohmann::json& card) {
  TrainingRun::write_json(fs::path(out) / "training.json", card);
  if (export_to.empty()) return;
  const fs::path dest = export_to;
  if (!dest.parent_path().empty()) fs::create_directories(dest.parent_path());
  fs::copy_file(fs::path(out) / "best.safetensors", dest, fs::copy_options::overwrite_existing);
  fs::path side = dest;
  side.replace_extension(".training.json");
  TrainingRun::write_json(side, card);
  std::printf("exported %s and %s\n", dest.c_str(), side.c_str());
}

// speed_perturbation: see scene_signals::SignalOptions (training scenes only).
ProviderFactory providers(double speed_perturbation = 0.0) {
  return [speed_perturbation] {
    scene_signals::SignalOptions so;
    so.speed_perturbation = speed_perturbation;
    return scene_signals::make_signal_provider(so);
  };
}

struct EnhancerArgs {
  EnhancerTrainingOptions o;
  SceneArgs scene;
  std::string out, export_to;
  int hidden = 16, depth = 4, resample = 1, lstm_layers = 2;
  size_t pool = 128;
  double speed_perturbation = 0.0;

  void add(CLI::App& app) {
    add_run_options(app, out, export_to, o.budget, o.resume, o.seed, o.threads);
    app.add_option("--batch", o.batch, "segments per step")->capture_default_str();
    app.add_option("--segment", o.segment_s, "seconds per training segment")->capture_default_str();
    app.add_option("--lr", o.learning_rate, "Adam learning rate")->capture_default_str();
    app.add_option("--grad-clip", o.grad_clip, "max gradient norm (0 = off)")->capture_default_str();
    app.add_option("--hidden", hidden, "H: channels of the first level")->capture_default_str();
    app.add_option("--depth", depth, "L: levels")->capture_default_str();
    app.add_option("--resample", resample, "R: 1, 2 or 4")->capture_default_str();
    app.add_option("--lstm-layers", lstm_layers, "LSTM layers")->capture_default_str();
    app.add_option("--pool", pool, "scenes held in memory")->capture_default_str();
    app.add_option("--refresh", o.pool.refresh_every, "steps per newly rendered scene (0 = never)")
        ->capture_default_str();
    app.add_option("--render-threads", o.pool.threads, "threads for the first fill")->capture_default_str();
    app.add_option("--validation-examples", o.validation_examples, "held-out scenes")->capture_default_str();
    app.add_option("--validate-every", o.validate_every, "steps between validations and checkpoints")
        ->capture_default_str();
    app.add_option("--log-every", o.log_every, "steps between progress lines")->capture_default_str();
    app.add_option("--stft-factor", o.loss.factor_sc, "factor of both MR-STFT terms")->capture_default_str();
    app.add_option("--si-sdr-factor", o.loss.factor_si_sdr, "weight of -SI-SDR/10 dB in the loss")
        ->capture_default_str();
    app.add_option("--speed-perturbation", speed_perturbation,
                   "training talkers played up to this fraction faster or slower (0 = off)")
        ->capture_default_str();
    app.add_option("--n-fft", o.mask.n_fft, "lstmmask: frame length (hop = half)")->capture_default_str();
    app.add_option("--mask-hidden", o.mask.hidden, "lstmmask: LSTM width")->capture_default_str();
    app.add_option("--mask-layers", o.mask.layers, "lstmmask: LSTM layers")->capture_default_str();
    app.add_option("--mask-gains", o.mask.gains,
                   "lstmmaskmix: 1 = a gain on the target beam, 2 = gains on target and interference beams")
        ->capture_default_str();
    app.add_option("--max-gain", o.mask.max_gain, "lstmmask: gains lie in [0, max-gain]")->capture_default_str();
    scene.add(app);
  }
};

int run_enhancer(const std::string& arch, EnhancerArgs& a, const std::string& cmd) {
  auto& o = a.o;
  o.arch = arch;
  o.out = a.out;
  o.model.hidden = a.hidden;
  o.model.depth = a.depth;
  o.model.resample = a.resample;
  o.model.lstm_layers = a.lstm_layers;
  o.loss.factor_mag = o.loss.factor_sc;
  o.pool.size = a.pool;
  o.mask.inputs = is_mix_arch(arch) ? 2 : 1;
  o.examples = a.scene.build(is_mix_arch(arch));
  o.examples.scene.duration_s = a.scene.duration_s;
  const auto r = train_enhancer(o, providers(a.speed_perturbation));
  nlohmann::json card = {{"command", cmd},
                         {"architecture", arch},
                         {"config", is_mask_arch(arch) ? o.mask.to_metadata() : o.model.to_metadata()},
                         {"seed", o.seed},
                         {"steps", r.steps},
                         {"batch", o.batch},
                         {"segment_s", o.segment_s},
                         {"learning_rate", o.learning_rate},
                         {"wall_s", r.wall_s},
                         {"audio_hours_seen", r.audio_s / 3600.0},
                         {"best_step", r.best_step},
                         {"best_validation", r.best_validation},
                         {"machine", {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}}},
                         {"data",
                          {{"scenes", "masa random scenes (libs/sim random_scene), " + a.scene.voices + " voices"},
                           {"arrays", a.scene.arrays},
                           {"beamformers", a.scene.methods},
                           {"scene_duration_s", a.scene.duration_s},
                           {"steering_error_deg", {a.scene.min_error, a.scene.max_error}},
                           {"voices", o.examples.scene.voices},
                           {"speed_perturbation", a.speed_perturbation},
                           {"target", "the target's reverberant image at the reference mic, 16 kHz"}}}};
  std::printf("done: %lld steps, %s, %.2f h of audio; best validation at step %lld\n",
              static_cast<long long>(r.steps), clock_text(r.wall_s).c_str(), r.audio_s / 3600.0,
              static_cast<long long>(r.best_step));
  finish_run(a.out, a.export_to, card);
  return 0;
}

// --enhancer (any enhancer, repeatable); --demucs and --demucsmix, the older names, add to the same list.
void add_enhancer_options(CLI::App& app, std::vector<fs::path>& enhancers) {
  app.add_option("--enhancer,--demucs,--demucsmix", enhancers,
                 "enhancer whose outputs are labelled too (repeatable; any architecture)")
      ->check(CLI::ExistingFile);
}

std::vector<double> parse_offsets(const std::string& text) {
  if (text.empty()) return {};
  if (text == "grid") return default_training_offsets();
  std::vector<double> out;
  for (const auto& part : split(text)) {
    try {
      size_t used = 0;
      out.push_back(std::stod(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--steering-offsets", "expected degrees or 'grid', got '" + part + "'");
    }
  }
  return out;
}

struct QualityArgs {
  QualityTrainingOptions o;
  SceneArgs scene;
  std::string out, export_to, offsets;

  void add(CLI::App& app) {
    add_run_options(app, out, export_to, o.budget, o.resume, o.seed, o.threads);
    add_enhancer_options(app, o.data.enhancers);
    app.add_option("--steering-offsets", offsets,
                   "signed offsets (degrees, comma-separated) labelled for every scene instead of random errors; "
                   "'grid' = 0, ±2.5, ±5, ±7.5, ±10, ±15, ±20, ±30");
    app.add_option("--steering-jitter", o.data.steering_jitter_deg, "each offset but 0 moved by up to this (degrees)")
        ->capture_default_str();
    app.add_option("--min-speech", o.data.min_speech, "labelled windows hold at least this share of target speech")
        ->capture_default_str();
    app.add_option("--rank-weight", o.rank_weight, "weight of the ranking loss between steerings (0 = off)")
        ->capture_default_str();
    app.add_option("--rank-groups", o.rank_groups, "steering groups added to each batch")->capture_default_str();
    app.add_option("--rank-members", o.rank_members, "windows per steering group in a batch")->capture_default_str();
    app.add_option("--select-by", o.select_by, "best checkpoint by 'loss', 'steered-spearman' or 'within-spearman'")
        ->capture_default_str();
    app.add_option("--train-scenes", o.train_scenes, "scenes labelled for training")->capture_default_str();
    app.add_option("--validation-scenes", o.validation_scenes, "held-out scenes")->capture_default_str();
    app.add_option("--steering-errors", o.data.steering_errors, "beams per scene (0° and random 0–30°)")
        ->capture_default_str();
    app.add_option("--render-threads", o.render_threads, "threads labelling scenes")->capture_default_str();
    app.add_option("--batch", o.batch, "windows per step")->capture_default_str();
    app.add_option("--lr", o.learning_rate, "Adam learning rate")->capture_default_str();
    app.add_option("--validate-every", o.validate_every, "steps between validations")->capture_default_str();
    scene.duration_s = 10.0;
    scene.methods = "phase,mvdr";
    scene.add(app);
  }
};

int run_quality(QualityArgs& a, const std::string& cmd) {
  auto& o = a.o;
  o.out = a.out;
  o.data.examples = a.scene.build(false);
  o.data.steering_offsets_deg = parse_offsets(a.offsets);
  const auto r = train_quality(o, providers());
  nlohmann::json card = {{"command", cmd},
                         {"architecture", "qe-s"},
                         {"seed", o.seed},
                         {"steps", r.steps},
                         {"batch", o.batch},
                         {"learning_rate", o.learning_rate},
                         {"wall_s", r.wall_s},
                         {"train_windows", r.train_windows},
                         {"validation_windows", r.validation_windows},
                         {"best_step", r.best_step},
                         {"best_validation", r.best_validation},
                         {"machine", {{"cpu", cpu_model()}, {"cores", std::thread::hardware_concurrency()}}},
                         {"data",
                          {{"scenes", "masa random scenes, " + a.scene.voices + " voices"},
                           {"train_scenes", o.train_scenes},
                           {"validation_scenes", o.validation_scenes},
                           {"arrays", a.scene.arrays},
                           {"beamformers", a.scene.methods},
                           {"enhancers", o.data.enhancers},
                           {"steering_offsets_deg", o.data.steering_offsets_deg},
                           {"steering_jitter_deg", o.data.steering_jitter_deg},
                           {"ranking", {{"weight", o.rank_weight}, {"groups", o.rank_groups}, {"members", o.rank_members}}},
                           {"select_by", o.select_by},
                           {"window_samples", o.data.window},
                           {"labels", "STOI and SI-SDR (clipped to [-20, 40] dB) against the target's reverberant image"}}}};
  std::printf("done: %lld steps in %s; best validation at step %lld\n", static_cast<long long>(r.steps),
              clock_text(r.wall_s).c_str(), static_cast<long long>(r.best_step));
  finish_run(a.out, a.export_to, card);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // libtorch allocates and frees tensors of megabytes every step; glibc's defaults hand each back
  // to the kernel (mmap/munmap, trimming), and the page faults took about half of a training
  // step's CPU time. Keeping freed memory in the heap doubled the audio seconds per second of
  // an lstmmask run (5.3 -> 9.3 on the 2-core VM, same run otherwise).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 256 << 20);
  CLI::App app{"masa-train: trains MASA's enhancers and quality estimator on simulated scenes"};
  app.require_subcommand(1);
  const std::string cmd = command_line(argc, argv);

  EnhancerArgs demucs_args, mix_args, mask_args, maskmix_args;
  auto* demucs = app.add_subcommand("demucs", "train the demucs enhancer on beamformer output");
  demucs_args.add(*demucs);
  auto* mix = app.add_subcommand("demucsmix", "train demucsmix (target + interference beams, two decoders)");
  mix_args.add(*mix);
  auto* mask = app.add_subcommand("lstmmask", "train the streaming STFT-mask enhancer on beamformer output");
  mask_args.add(*mask);
  auto* maskmix = app.add_subcommand("lstmmaskmix", "train lstmmaskmix (gains from target + interference beams)");
  maskmix_args.add(*maskmix);

  std::string model, eval_out;
  SceneArgs eval_scene;
  eval_scene.voices = "ru";
  size_t eval_scenes = 24;
  uint64_t eval_seed = 77;
  int eval_block = 8192;
  float eval_dry = 0.0f;
  auto* eval = app.add_subcommand("eval-enhancer", "score an enhancer with the engine on held-out scenes");
  eval->add_option("--model", model, "safetensors file")->required()->check(CLI::ExistingFile);
  eval->add_option("--scenes", eval_scenes, "scenes to evaluate on")->capture_default_str();
  eval->add_option("--seed", eval_seed, "seed of the evaluation scenes")->capture_default_str();
  eval->add_option("--block", eval_block, "samples per model call")->capture_default_str();
  eval->add_option("--json", eval_out, "write the per-scene results here");
  eval->add_option("--dry", eval_dry, "output = dry*input + (1-dry)*estimate")->capture_default_str();
  bool eval_blocks = false;
  eval->add_flag("--independent-blocks", eval_blocks,
                 "demucs models: independent --block-sample blocks, as the reference (default: a stream, as the agents)");
  double oracle_gain = 0;
  eval->add_option("--oracle-gain", oracle_gain,
                   "instead of --model's output, score the oracle STFT gain min(|clean|/|beam|, G) (the ceiling of "
                   "any gain model)")
      ->capture_default_str();
  bool eval_reference_mic = false;
  eval->add_flag("--reference-mic", eval_reference_mic,
                 "instead of --model's output, score mic 0 unprocessed (what the beam costs against the reference)");
  eval_scene.duration_s = 10.0;
  eval_scene.add(*eval);

  QualityArgs qe_args;
  auto* qe = app.add_subcommand("qe", "label windows and train the QE-S quality estimator");
  qe_args.add(*qe);

  std::string qe_model, qe_json;
  std::vector<fs::path> qe_enhancers;
  SceneArgs qe_eval_scene;
  qe_eval_scene.voices = "ru";
  qe_eval_scene.duration_s = 10.0;
  qe_eval_scene.methods = "phase,mvdr";
  size_t qe_eval_scenes = 30;
  uint64_t qe_eval_seed = 78;
  auto* eval_qe = app.add_subcommand("eval-qe", "correlate a QE-S model (engine) with the true metrics");
  eval_qe->add_option("--model", qe_model, "qe-s safetensors")->required()->check(CLI::ExistingFile);
  add_enhancer_options(*eval_qe, qe_enhancers);
  eval_qe->add_option("--scenes", qe_eval_scenes, "evaluation scenes")->capture_default_str();
  eval_qe->add_option("--seed", qe_eval_seed, "seed of the evaluation scenes")->capture_default_str();
  eval_qe->add_option("--json", qe_json, "write the results here");
  qe_eval_scene.add(*eval_qe);

  QualitySweepOptions sweep_o;
  std::string sweep_json;
  double sweep_span = 30, sweep_step = 5;
  auto* sweep = app.add_subcommand("sweep-qe", "QE-S estimate over steering offsets on a rendered scene");
  sweep->add_option("--scene-dir", sweep_o.scene_dir, "folder written by masa sim")->required()->check(CLI::ExistingDirectory);
  sweep->add_option("--model", sweep_o.model, "qe-s safetensors")->required()->check(CLI::ExistingFile);
  sweep->add_option("--enhancer", sweep_o.enhancer, "enhancer between beamformer and estimator (any architecture)")
      ->check(CLI::ExistingFile);
  sweep->add_option("--span", sweep_span, "offsets from -span to +span degrees")->capture_default_str();
  sweep->add_option("--step", sweep_step, "degrees between offsets")->capture_default_str();
  sweep->add_option("--json", sweep_json, "write the results here");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*demucs) return run_enhancer(enhancement::kArchDemucs, demucs_args, cmd);
    if (*mix) return run_enhancer(enhancement::kArchDemucsMix, mix_args, cmd);
    if (*mask) return run_enhancer(enhancement::kArchLstmMask, mask_args, cmd);
    if (*maskmix) return run_enhancer(enhancement::kArchLstmMaskMix, maskmix_args, cmd);
    if (*qe) return run_quality(qe_args, cmd);
    if (*eval_qe) {
      QualityDatasetOptions d;
      d.examples = qe_eval_scene.build(false);
      d.enhancers = qe_enhancers;
      d.steering_errors = 4;
      // Stream 4: never the training (1) or validation (2) scenes.
      const auto set = quality_dataset(d, qe_eval_seed, 4, qe_eval_scenes, 2, providers());
      const auto r = evaluate_quality(qe_model, set);
      std::printf("%s\n", r.dump(2).c_str());
      if (!qe_json.empty()) TrainingRun::write_json(qe_json, r);
      return 0;
    }
    if (*sweep) {
      for (double a = -sweep_span; a <= sweep_span + 1e-9; a += sweep_step) sweep_o.offsets_deg.push_back(a);
      const auto r = sweep_quality(sweep_o);
      for (const auto& row : r.at("rows"))
        std::printf("offset %+6.1f  STOI est %.3f true %.3f   SI-SDR est %6.2f true %6.2f dB\n",
                    row.at("offset_deg").get<double>(), row.at("stoi_estimate").get<double>(),
                    row.at("stoi_true").get<double>(), row.at("si_sdr_estimate_db").get<double>(),
                    row.at("si_sdr_true_db").get<double>());
      std::printf("estimate peaks at %+.1f (STOI) and %+.1f (SI-SDR) degrees from the target\n",
                  r.at("stoi_peak_offset_deg").get<double>(), r.at("si_sdr_peak_offset_deg").get<double>());
      if (!sweep_json.empty()) TrainingRun::write_json(sweep_json, r);
      return 0;
    }
    if (*eval) {
      const bool is_mix = is_mix_arch(nn::SafeTensors::load(model).meta("architecture"));
      const auto examples = eval_scene.build(is_mix);
      // Stream 4: evaluation scenes never overlap the training (1) or validation (2) streams.
      const auto set = render_examples(examples, eval_seed, 4, eval_scenes, 2, providers());
      const auto result =
          eval_reference_mic ? evaluate_reference_mic(set)
          : oracle_gain > 0  ? evaluate_oracle_gain(set, oracle_gain)
                             : evaluate_enhancer({model, eval_block, eval_dry, !eval_blocks}, set);
      const auto& m = result.at("mean");
      std::printf("%s on %zu scenes (%s): SI-SDR %.2f -> %.2f dB (%+.2f), STOI %.3f -> %.3f (%+.3f)\n",
                  result.at("model").get<std::string>().c_str(),
                  set.size(), eval_scene.voices.c_str(), m.at("si_sdr_in_db").get<double>(),
                  m.at("si_sdr_out_db").get<double>(), m.at("si_sdr_gain_db").get<double>(),
                  m.at("stoi_in").get<double>(), m.at("stoi_out").get<double>(), m.at("stoi_gain").get<double>());
      for (const auto& [kind, k] : result.at("by_kind").items())
        std::printf("  %-8s %2d scenes: SI-SDR %+.2f dB, STOI %+.3f\n", kind.c_str(), k.at("examples").get<int>(),
                    k.at("si_sdr_gain_db").get<double>(), k.at("stoi_gain").get<double>());
      if (!eval_out.empty()) TrainingRun::write_json(eval_out, result);
      return 0;
    }
  } catch (const CLI::Error& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "masa-train: %s\n", e.what());
    return 1;
  }
  return 0;
}
