#pragma once
// What onlinesqa asks of a non-intrusive speech-quality estimator, and how it finds one: the
// model file's "architecture" metadata names the estimator (qe-small's files say "qe-s"); each
// estimator registers a loader for its architecture. Other estimators implement the same class.
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "masa/nn/safetensors.hpp"

namespace masa::agents::sqa {

// The estimate of one window.
struct WindowQuality {
  double stoi = 0.0;       // [0, 1]
  double si_sdr_db = 0.0;  // dB
};

class QualityEstimator {
 public:
  virtual ~QualityEstimator() = default;
  // Once, before any estimate: the longest window (16 kHz samples) estimate() will get. May allocate.
  virtual void prepare(int max_samples) = 0;
  // Quality of one window of 16 kHz speech. Runs on onlinesqa's worker thread; allocates nothing.
  virtual WindowQuality estimate(std::span<const float> window) = 0;
  // One line for the set-up log, e.g. "qe-small (172484 parameters)".
  virtual std::string describe() const = 0;
};

// Builds an estimator from a loaded model file; throws (any std::exception) when the file's
// tensors do not fit the architecture.
using EstimatorLoader = std::function<std::unique_ptr<QualityEstimator>(const nn::SafeTensors&)>;

// Registers the loader of one architecture (static registration; see MASA_REGISTER_QUALITY_ESTIMATOR).
bool register_quality_estimator(std::string architecture, EstimatorLoader loader);
// The registered architectures, sorted.
std::vector<std::string> quality_estimator_architectures();

// Loads `path` and builds the estimator its architecture names. Throws std::invalid_argument with
// a message naming the file and what was expected (missing file, not safetensors, no or unknown
// architecture, tensors that do not fit).
std::unique_ptr<QualityEstimator> load_quality_estimator(const std::filesystem::path& path);

}  // namespace masa::agents::sqa

#define MASA_REGISTER_QUALITY_ESTIMATOR(arch, loader) MASA_REGISTER_QE_N_(arch, loader, __COUNTER__)
#define MASA_REGISTER_QE_N_(arch, loader, n) MASA_REGISTER_QE_NN_(arch, loader, n)
#define MASA_REGISTER_QE_NN_(arch, loader, n) \
  namespace {                                 \
  [[maybe_unused]] const bool masa_registered_quality_estimator_##n =                     \
      ::masa::agents::sqa::register_quality_estimator(arch, loader);                     \
  }
