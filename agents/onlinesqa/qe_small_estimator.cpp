// qe-small (libs/quality_estimation, architecture "qe-s") behind onlinesqa's estimator interface.
#include <memory>
#include <string>

#include "masa/quality_estimation/qe_small.hpp"
#include "quality_estimator.hpp"

namespace masa::agents::sqa {
namespace {

class QeSmallEstimator : public QualityEstimator {
 public:
  explicit QeSmallEstimator(const nn::SafeTensors& st)
      : weights_(std::make_unique<quality::QeSmallWeights>(quality::QeSmallWeights::load(st))) {}
  void prepare(int max_samples) override { model_.configure(*weights_, max_samples); }
  // A non-finite output (the model's answer to a non-finite sample) is reported by the worker as a failure.
  WindowQuality estimate(std::span<const float> window) override {
    const auto q = model_.process(window);
    return {q.stoi, q.si_sdr_db};
  }
  std::string describe() const override { return "qe-small (QE-S)"; }

 private:
  std::unique_ptr<quality::QeSmallWeights> weights_;  // the model keeps a reference: stable address
  quality::QeSmall model_;
};

}  // namespace
}  // namespace masa::agents::sqa

MASA_REGISTER_QUALITY_ESTIMATOR(masa::quality::kArchQeSmall,
                                [](const masa::nn::SafeTensors& st) -> std::unique_ptr<masa::agents::sqa::QualityEstimator> {
                                  return std::make_unique<masa::agents::sqa::QeSmallEstimator>(st);
                                })
