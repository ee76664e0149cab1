#pragma once
// The urban-sound classifier of the freqselect agent: the last ~2 s of the reference mic, faded
// in and out, become flattened MFCCs (audio_to_mfcc.hpp); the features are standardised with
// the training set's mean and deviation and classified by an RBF-kernel C-SVC trained with
// libsvm (one-vs-one, majority vote, as svm_predict does).
//
// On disk a model is two files: MODEL (libsvm's own text format, readable by svm-predict) and
// MODEL's stem + ".features.json" (class names in label order, the feature parameters and the
// scaling) — libsvm's format has no room for the scaling, and a model is useless without it.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "masa/classification/audio_to_mfcc.hpp"

struct svm_model;

namespace masa::classification {

struct ModelError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The classes the shipped model knows, in label order.
inline constexpr std::array<const char*, 6> kUrbanClassNames = {"car_horn", "siren", "dog_bark", "gun_shot", "drilling", "other"};

struct FeatureParams {
  MfccParams mfcc;
  int window_samples = 93 * 1024;  // 1.984 s at 48 kHz: the reference's 93 periods
  double fade_s = 0.25;            // linear fade-in and fade-out at the window's ends
  // Also append, per coefficient, its mean, standard deviation and maximum over the frames: a
  // description of the window that does not move when the sound moves inside it (the flattened
  // MFCCs of the reference are position-sensitive). Off: exactly the reference's features.
  bool summary = false;
};
void validate(const FeatureParams& p);  // std::invalid_argument naming the field

// Window → flattened MFCCs (then the summary, when asked). configure() allocates; compute() does not.
class WindowToFeatures {
 public:
  void configure(const FeatureParams& p);
  size_t feature_count() const { return mfcc_.feature_count() + (p_.summary ? 3 * static_cast<size_t>(p_.mfcc.n_mfcc) : 0); }
  const FeatureParams& params() const { return p_; }
  // window: window_samples samples, oldest first; out: feature_count() values.
  void compute(std::span<const float> window, std::span<float> out);

 private:
  FeatureParams p_;
  AudioToMfcc mfcc_;
  std::vector<float> fade_;    // gain of the first fade_.size() samples (mirrored at the end)
  std::vector<float> faded_;
};

// Root mean square of a window (the voice-activity test of the agent).
double rms(std::span<const float> x);

struct SvmTrainParams {
  double C = 10.0;
  double gamma = 0.0;  // RBF width on standardised features; 0 = 1 / feature count (libsvm's default)
  double cache_mb = 200.0;
  double eps = 1e-3;
};

class UrbanClassifier {
 public:
  UrbanClassifier();
  ~UrbanClassifier();
  UrbanClassifier(UrbanClassifier&&) noexcept;
  UrbanClassifier& operator=(UrbanClassifier&&) noexcept;

  // Reads MODEL and its .features.json. Throws ModelError naming the file and what is wrong
  // (missing, unreadable, not a libsvm model, not an RBF C-SVC, classes or sizes inconsistent).
  static UrbanClassifier load(const std::filesystem::path& model_file);
  // Trains on raw (unscaled) features; labels index into `classes`. Every class must occur.
  // The result is what load() would give back after save() (it goes through libsvm's file
  // format once, so in-memory and shipped models predict the same).
  static UrbanClassifier train(const std::vector<std::vector<float>>& features, const std::vector<int>& labels,
                               const std::vector<std::string>& classes, const FeatureParams& fp, const SvmTrainParams& sp);
  // Writes MODEL and its .features.json (throws ModelError on I/O failure).
  void save(const std::filesystem::path& model_file) const;

  static std::filesystem::path features_file_for(const std::filesystem::path& model_file);

  const std::vector<std::string>& classes() const { return classes_; }
  const FeatureParams& feature_params() const { return fp_; }
  size_t feature_count() const { return mean_.size(); }
  size_t support_vectors() const { return static_cast<size_t>(sv_rows_); }
  double gamma() const { return gamma_; }
  double cost() const { return cost_; }

  // features: feature_count() raw values; scores: classes().size() values — each class' mean
  // one-vs-one decision value against the others (> 0 favours it). Returns the class index
  // chosen by libsvm's vote. Allocates nothing.
  int predict(std::span<const float> features, std::span<float> scores);
  // The same decision through libsvm's svm_predict (which allocates): for tests.
  int predict_with_libsvm(std::span<const float> features) const;

 private:
  struct Deleter {
    void operator()(svm_model* m) const;
  };
  std::unique_ptr<svm_model, Deleter> model_;
  std::vector<std::string> classes_;
  FeatureParams fp_;
  std::vector<double> mean_, inv_scale_;
  double gamma_ = 0.0, cost_ = 0.0;
  // Dense copy of the support vectors (row-major sv_rows_ x feature count) and what the
  // one-vs-one sums need, so prediction is a matrix-vector product with no allocation.
  long sv_rows_ = 0;
  std::vector<double> sv_, sv_norm2_;
  int nr_class_ = 0;
  std::vector<int> start_, count_, label_;
  std::vector<double> coef_;  // (nr_class - 1) x sv_rows_
  std::vector<double> rho_;
  // Scratch.
  std::vector<double> x_, kvalue_, score_;
  std::vector<int> vote_;
  void build_dense(const std::string& where);
};

}  // namespace masa::classification
