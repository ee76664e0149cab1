// masa train-urban: trains freqselect's urban-sound SVM on a seeded synthetic training set and
// writes the model, its feature/scaling file, the class -> frequencies table and a summary.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "command_registry.hpp"
#include "masa/classification/spectrum_to_peaks.hpp"
#include "masa/classification/urban_classifier.hpp"
#include "masa/classification/urban_training_set.hpp"

namespace {

namespace cl = masa::classification;
namespace fs = std::filesystem;
using nlohmann::json;

struct Options {
  fs::path out = "models/urban-svm.model";
  uint64_t seed = 1;
  int per_class = 300;
  int val_per_class = 100;
  int heldout_per_class = 200;
  uint64_t heldout_seed = 1001;
  std::vector<double> costs{1, 10, 100};
  std::vector<double> gamma_scales{0.5, 1, 2};
  bool eval_only = false;
  bool summary = false;  // FeatureParams::summary for a new model
  bool json = false;
  bool quiet = false;
};

struct Dataset {
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  std::vector<cl::ExampleInfo> info;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Dataset make_set(const masa::speech::SpeechCorpus& corpus, cl::SetRole role, uint64_t seed, int per_class, const Options& o,
                 const cl::FeatureParams& features) {
  cl::TrainingSetParams p;
  p.role = role;
  p.seed = seed;
  p.per_class = per_class;
  cl::WindowToFeatures f;
  f.configure(features);
  Dataset d;
  const int total = per_class * (static_cast<int>(cl::kUrbanClassNames.size()) - 1 + (role == cl::SetRole::heldout ? 1 : p.other_factor));
  const auto t0 = std::chrono::steady_clock::now();
  cl::generate_training_set(p, corpus, [&](std::span<const float> w, const cl::ExampleInfo& info) {
    std::vector<float> feat(f.feature_count());
    f.compute(w, feat);
    d.x.push_back(std::move(feat));
    d.y.push_back(info.label);
    d.info.push_back(info);
    if (!o.quiet && (d.x.size() % 100 == 0 || static_cast<int>(d.x.size()) == total))
      std::fprintf(stderr, "\r%s set: %zu/%d examples (%.0f s)", cl::to_string(role), d.x.size(), total, seconds_since(t0));
  });
  if (!o.quiet) std::fprintf(stderr, "\n");
  return d;
}

struct Eval {
  double accuracy = 0;
  std::vector<std::vector<int>> confusion;  // [truth][predicted]
  json by_kind = json::object();
};

Eval evaluate(cl::UrbanClassifier& m, const Dataset& d) {
  const size_t k = m.classes().size();
  Eval e;
  e.confusion.assign(k, std::vector<int>(k, 0));
  std::vector<float> scores(k);
  int ok = 0;
  for (size_t i = 0; i < d.x.size(); ++i) {
    const int p = m.predict(d.x[i], scores);
    e.confusion[static_cast<size_t>(d.y[i])][static_cast<size_t>(p)]++;
    ok += p == d.y[i];
    auto& kind = e.by_kind[d.info[i].kind];
    if (kind.is_null()) kind = {{"n", 0}, {"correct", 0}};
    kind["n"] = kind["n"].get<int>() + 1;
    kind["correct"] = kind["correct"].get<int>() + (p == d.y[i]);
  }
  e.accuracy = d.x.empty() ? 0 : static_cast<double>(ok) / static_cast<double>(d.x.size());
  return e;
}

void print_confusion(const Eval& e, const std::vector<std::string>& classes) {
  std::printf("%-10s", "truth\\pred");
  for (const auto& c : classes) std::printf(" %9s", c.c_str());
  std::printf("\n");
  for (size_t i = 0; i < classes.size(); ++i) {
    std::printf("%-10s", classes[i].c_str());
    for (size_t j = 0; j < classes.size(); ++j) std::printf(" %9d", e.confusion[i][j]);
    std::printf("\n");
  }
}

// Each urban class' dominant peaks in soundloc's band, from the dry training clips.
json measure_frequencies(const Options& o, json& details) {
  json classes = json::object();
  cl::PeakParams pp;
  const int clips = std::max(4, o.per_class / 2);  // the training set draws a new clip every two windows
  for (auto c : {masa::urban::UrbanClass::car_horn, masa::urban::UrbanClass::siren, masa::urban::UrbanClass::dog_bark,
                 masa::urban::UrbanClass::gun_shot, masa::urban::UrbanClass::drilling}) {
    cl::PowerSpectrumAverager avg;
    avg.configure(16384, 48000);
    cl::for_each_dry_clip(c, clips, 6.0, 48000, o.seed, [&](std::span<const float> x) { avg.add(x); });
    const auto peaks = cl::spectrum_to_peaks(avg.mean(), avg.bin_hz(), pp);
    json list = json::array(), det = json::array();
    for (const auto& p : peaks) {
      list.push_back(std::round(p.hz * 10.0) / 10.0);
      det.push_back({{"hz", std::round(p.hz * 10.0) / 10.0},
                     {"level_db", std::round(p.level_db * 10.0) / 10.0},
                     {"prominence_db", std::round(p.prominence_db * 10.0) / 10.0}});
    }
    classes[masa::urban::to_string(c)] = list;
    details[masa::urban::to_string(c)] = det;
  }
  classes["other"] = json::array();  // speech is the target: nothing to mask
  return {{"format", "masa-urban-frequencies-1"},
          {"band_hz", {pp.f_lo, pp.f_hi}},
          {"method",
           "dominant peaks of each class' Welch spectrum (Hann 16384, 50 % overlap) over its dry training clips (" +
               std::to_string(clips) + " clips of 6 s, seed " + std::to_string(o.seed) + "): local maxima >= " +
               std::to_string(static_cast<int>(pp.prominence_db)) + " dB above the median over +-" +
               std::to_string(static_cast<int>(pp.floor_halfwidth_hz)) + " Hz, within " +
               std::to_string(static_cast<int>(pp.within_db)) + " dB of the band's strongest, >= " +
               std::to_string(static_cast<int>(pp.min_separation_hz)) + " Hz apart, at most " + std::to_string(pp.max_peaks)},
          {"classes", classes}};
}

int run(const Options& o) {
  const auto t_start = std::chrono::steady_clock::now();
  masa::speech::SpeechCorpus corpus;
  std::vector<std::string> classes(cl::kUrbanClassNames.begin(), cl::kUrbanClassNames.end());
  json summary = {{"command", "masa train-urban"}, {"model", o.out.string()}};
  cl::UrbanClassifier best;

  if (!o.eval_only) {
    cl::FeatureParams features;
    features.summary = o.summary;
    const auto train = make_set(corpus, cl::SetRole::train, o.seed, o.per_class, o, features);
    const auto val = make_set(corpus, cl::SetRole::validation, o.seed + 100, o.val_per_class, o, features);
    const double d = static_cast<double>(train.x[0].size());
    double best_acc = -1;
    json grid = json::array();
    const auto t_grid = std::chrono::steady_clock::now();
    for (double C : o.costs)
      for (double gs : o.gamma_scales) {
        cl::SvmTrainParams sp;
        sp.C = C;
        sp.gamma = gs / d;
        auto m = cl::UrbanClassifier::train(train.x, train.y, classes, features, sp);
        const auto e = evaluate(m, val);
        grid.push_back({{"C", C}, {"gamma", sp.gamma}, {"validation_accuracy", e.accuracy}, {"support_vectors", m.support_vectors()}});
        if (!o.quiet)
          std::fprintf(stderr, "C %g gamma %.3g: validation accuracy %.4f, %zu support vectors\n", C, sp.gamma, e.accuracy,
                       m.support_vectors());
        if (e.accuracy > best_acc) {
          best_acc = e.accuracy;
          best = std::move(m);
        }
      }
    fs::create_directories(o.out.parent_path().empty() ? fs::path(".") : o.out.parent_path());
    best.save(o.out);
    json details = json::object();
    const json freq = measure_frequencies(o, details);
    auto freq_file = o.out;
    if (freq_file.extension() == ".model") freq_file.replace_extension();
    freq_file += ".frequencies.json";
    {
      std::ofstream f(freq_file);
      json out = freq;
      out["peaks"] = details;
      f << out.dump(1) << "\n";
      if (!f) throw std::runtime_error(freq_file.string() + ": cannot be written");
    }
    summary["training"] = {{"seed", o.seed},
                           {"examples", train.x.size()},
                           {"per_class", o.per_class},
                           {"validation_seed", o.seed + 100},
                           {"validation_examples", val.x.size()},
                           {"voices", corpus.training_voices()},
                           {"grid", grid},
                           {"grid_seconds", seconds_since(t_grid)},
                           {"chosen", {{"C", best.cost()}, {"gamma", best.gamma()}, {"validation_accuracy", best_acc}}},
                           {"support_vectors", best.support_vectors()},
                           {"features", best.feature_count()}};
    summary["frequencies"] = freq["classes"];
    summary["frequencies_file"] = freq_file.string();
  }

  // Held-out: other seeds (rooms, levels, mixes, clips) and the ru voice, through the saved files.
  auto model = cl::UrbanClassifier::load(o.out);
  const auto held = make_set(corpus, cl::SetRole::heldout, o.heldout_seed, o.heldout_per_class, o, model.feature_params());
  const auto e = evaluate(model, held);
  json conf = json::object();
  for (size_t i = 0; i < classes.size(); ++i) {
    json row = json::object();
    for (size_t j = 0; j < classes.size(); ++j) row[classes[j]] = e.confusion[i][j];
    conf[classes[i]] = row;
  }
  summary["heldout"] = {{"seed", o.heldout_seed},
                        {"examples", held.x.size()},
                        {"voices", corpus.evaluation_voices()},
                        {"accuracy", e.accuracy},
                        {"confusion", conf},
                        {"by_kind", e.by_kind}};
  summary["seconds"] = seconds_since(t_start);
  if (!o.eval_only) {
    auto sfile = o.out;
    if (sfile.extension() == ".model") sfile.replace_extension();
    sfile += ".training.json";
    std::ofstream f(sfile);
    f << summary.dump(1) << "\n";
  }
  if (o.json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::printf("held-out accuracy %.4f on %zu examples (seed %llu, voices ru)\n", e.accuracy, held.x.size(),
                static_cast<unsigned long long>(o.heldout_seed));
    print_confusion(e, classes);
    if (!o.eval_only) std::printf("wrote %s (+ .features.json, .frequencies.json, .training.json) in %.0f s\n", o.out.string().c_str(),
                                  summary["seconds"].get<double>());
  }
  return masa::cli::kExitOk;
}

std::function<int()> add_train_urban(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("-o,--out", o->out, "model file to write (next to it: .features.json, .frequencies.json, .training.json)");
  app.add_option("--seed", o->seed, "training seed (validation uses seed + 100)");
  app.add_option("--per-class", o->per_class, "training examples per class")->check(CLI::Range(10, 100000));
  app.add_option("--val-per-class", o->val_per_class, "validation examples per class (for choosing C and gamma)")->check(CLI::Range(5, 100000));
  app.add_option("--heldout-per-class", o->heldout_per_class, "held-out examples per class (ru voice)")->check(CLI::Range(5, 100000));
  app.add_option("--heldout-seed", o->heldout_seed, "held-out seed");
  app.add_option("--C", o->costs, "SVM costs to try")->expected(1, 16);
  app.add_option("--gamma-scale", o->gamma_scales, "RBF gammas to try, times 1/feature count")->expected(1, 16);
  app.add_flag("--evaluate-only", o->eval_only, "only evaluate the model at --out on the held-out set");
  app.add_flag("--summary-features", o->summary,
               "append each MFCC's mean, deviation and maximum over the window to the flattened MFCCs (position-free)");
  app.add_flag("--json", o->json, "print the summary as JSON");
  app.add_flag("-q,--quiet", o->quiet, "no progress on stderr");
  app.footer(
      "Examples: the urban_sounds synthesizers (car_horn, siren, dog_bark, gun_shot, drilling; engine_idling counts as "
      "'other') and en/es/fr/it speech, each through its own synthetic room response, mixed at random ratios and "
      "levels with sensor noise. The held-out set uses other seeds and the ru voice.");
  return [o] {
    for (double c : o->costs)
      if (!(c > 0)) throw std::invalid_argument("--C: every cost must be > 0");
    for (double g : o->gamma_scales)
      if (!(g > 0)) throw std::invalid_argument("--gamma-scale: every value must be > 0");
    return run(*o);
  };
}

}  // namespace

MASA_REGISTER_COMMAND("train-urban", "train freqselect's urban-sound SVM and its class -> frequencies table", add_train_urban)
