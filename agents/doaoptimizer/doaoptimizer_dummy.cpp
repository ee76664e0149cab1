// doaoptimizer_dummy: no correction. Keeps the most confident DOA of every /theta_est message
// and publishes it on /theta every wait_for_qual seconds, forever once one is known (the
// Linear and FrequencySelection sets).
#include <optional>

#include "masa/doa_optimization/estimate_intake.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class DoaOptimizerDummy : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc(
        "Pass-through DOA: the most confident entry of the latest /theta_est message, published on /theta every "
        "wait_for_qual seconds once the first DOA is known (no quality feedback).");
    pub_ = &d.publisher<msg::Float32>("/theta", "the most confident DOA (deg)");
    d.subscribe<msg::DOA>("/theta_est", "soundloc's DOAs and confidences", [this](const msg::DOA& m, const rt::MessageInfo&) {
      const auto r = doaopt::pick_most_confident(m.doas.span(), m.confs.span());
      if (r.non_finite > 0) non_finite_->add(static_cast<uint64_t>(r.non_finite));
      if (r.theta) theta_ = *r.theta;
    });
    d.param("wait_for_qual", &period_s_, "publish period").unit("s").range(0.01, 60.0);
    non_finite_ = &d.counter("theta_est_non_finite", "θ_est entries ignored because the DOA or confidence was NaN or infinite");
    timer_ = &d.timer("publish", "publishes the kept DOA", period_s_, [this](rt::TimePoint) {
      if (!theta_) return;
      msg::Float32 out;
      out.data = static_cast<float>(*theta_);
      pub_->publish(out);
    });
  }

  void configure(const rt::ConfigureContext&) override {
    timer_->set_period(period_s_);
    theta_.reset();
  }

 private:
  double period_s_ = 1.5;
  std::optional<double> theta_;
  rt::Publisher<msg::Float32>* pub_ = nullptr;
  rt::Timer* timer_ = nullptr;
  rt::Counter* non_finite_ = nullptr;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::DoaOptimizerDummy, "doaoptimizer_dummy")
