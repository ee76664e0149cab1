// doaoptimizer: corrects the DOA the beamformer is steered at by ascending the speech quality
// (the paper's Algorithms 1 and 2). A thin adapter of masa::doaopt::DoaCorrector: messages in,
// θ_corr out on /theta; time is the sample clock.
#include <cmath>
#include <string>

#include "masa/doa_optimization/doa_corrector.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class DoaOptimizerAgent : public rt::Agent {
 public:
  // initial_doa holds this value when the optimizer waits for soundloc (the reference's 1000).
  static constexpr double kUnsetDoa = 1000.0;

  void declare(rt::Declaration& d) override {
    d.doc(
        "Quality-driven DOA correction (paper Algorithms 1 and 2): an Adam-like ascent of the speech quality (/STOI or "
        "/SDR) over the steering direction, without bias correction, that remembers the best direction and returns to it "
        "after reset_windows windows without improvement; merged with soundloc's /theta_est by boredom and excitement. "
        "Publishes θ_corr (deg) on /theta once per quality window and again every wait_for_qual while no quality comes.");
    theta_pub_ = &d.publisher<msg::Float32>("/theta", "corrected DOA θ_corr (deg, wrapped to (-180, 180])");
    d.subscribe<msg::DOA>("/theta_est", "soundloc's DOAs and confidences: the start point and the merge input",
                          [this](const msg::DOA& m, const rt::MessageInfo& info) { on_estimates(m, info); });
    d.subscribe<msg::Float32>("/STOI", "speech quality (used when quality_type = stoi)",
                              [this](const msg::Float32& m, const rt::MessageInfo& info) { on_quality(m, info, Type::Stoi); });
    d.subscribe<msg::Float32>("/SDR", "speech quality in dB (used when quality_type = sdr)",
                              [this](const msg::Float32& m, const rt::MessageInfo& info) { on_quality(m, info, Type::Sdr); });
    d.param("eta", &p_.optimizer.eta, "learning rate η of the Adam-like step").range(1e-6, 100.0);
    d.param("wait_for_qual", &p_.window_s, "time hop t_h: one window per quality sample, republish period without one")
        .unit("s")
        .range(0.05, 60.0);
    d.param("merge_doas", &p_.optimizer.merge, "merge θ_corr with θ_est by boredom/excitement (Algorithm 2)");
    d.param("quality_type", &quality_type_, "which quality to maximise: stoi (/STOI, Q_MAX 1) or sdr (/SDR, Q_MAX 100)")
        .choices({"stoi", "sdr"});
    d.param("opt_correction", &p_.optimizer.opt_correction,
            "remember-best/reset bookkeeping of Algorithm 1 on from the start (else it starts on the first boredom)");
    d.param("initial_doa", &initial_doa_, "start direction; 1000 = unset: wait for the first DOA of soundloc")
        .unit("deg")
        .range(-180.0, kUnsetDoa);
    d.param("waiting_doa", &waiting_doa_,
            "steering published from the start, and every wait_for_qual, until soundloc gives a DOA the intake accepts "
            "(set it to the beamformer's initial_doa); 1000 = publish nothing while waiting")
        .unit("deg")
        .range(-180.0, kUnsetDoa);
    d.param("min_confidence", &p_.intake.min_confidence,
            "least confidence of a later θ_est entry (the reference: 4); 0 = none: soundloc's confidence is its cluster "
            "size, never below its min_cluster_size")
        .range(0.0, 1000.0);
    d.param("reset_windows", &p_.optimizer.reset_windows, "i_ncm: windows without a better quality before resetting to the best DOA")
        .range(1, 1000);
    d.param("history_length", &p_.optimizer.history_length, "length of θ_hist: warm-up windows after a reset, and the σ_hist window")
        .range(2, 100);
    d.param("warmup_windows", &p_.optimizer.warmup_windows,
            "windows after a start or reset before a quality counts as a best; 0 = history_length (the paper), "
            "8 = the reference's current code")
        .range(0, 1000);
    d.param("keep_best_quality", &p_.optimizer.keep_best_quality_on_reset,
            "after a reset keep Q_best (the paper's listing read literally) instead of forgetting it (reference code)");
    d.param("best_is_measured", &p_.optimizer.best_is_measured_theta,
            "remember as θ_best the θ_corr the quality was measured for, instead of the paper's next candidate");
    d.param("reset_moments", &p_.optimizer.reset_moments,
            "zero the Adam moments m and v at a reset to the best DOA (the reference's current code); off keeps them");
    d.param("probe_start", &p_.optimizer.probe_start_deg,
            "not the paper: after a start or reset measure Q there, step this far and take the first gradient between the two "
            "(0 = the paper's first gradient against θ = 0°, a kick toward 0°)")
        .unit("deg")
        .range(0.0, 30.0);
    windows_ = &d.counter("windows", "optimization windows (one per used quality sample)");
    quality_nan_ = &d.counter("quality_non_finite", "quality samples ignored because they were NaN or infinite");
    quality_early_ = &d.counter("quality_before_doa", "quality samples ignored because no DOA was known yet");
    est_nan_ = &d.counter("theta_est_non_finite", "θ_est entries ignored because the DOA or confidence was NaN or infinite");
    est_rejected_ = &d.counter("theta_est_rejected", "θ_est messages with no entry in front (first) or near and confident enough");
    waiting_ = &d.counter("waiting_periods",
                          "wait_for_qual periods that sent waiting_doa because no soundloc DOA was accepted yet (time waited)");
    resets_ = &d.counter("resets", "resets to the best DOA");
    excitements_ = &d.counter("excitements", "bored → excited transitions (θ_est moved)");
    timer_ = &d.timer("republish", "sends the last θ_corr again when no window closed for wait_for_qual", p_.window_s,
                      [this](rt::TimePoint now) { emit(corrector_.tick(now.seconds()), now); });
  }

  void configure(const rt::ConfigureContext&) override {
    if (initial_doa_ != kUnsetDoa && !(initial_doa_ >= -180.0 && initial_doa_ <= 180.0)) {
      throw rt::ConfigError("parameter initial_doa (" + std::to_string(initial_doa_) +
                            ") must be in [-180, 180] degrees, or 1000 to wait for soundloc");
    }
    type_ = quality_type_ == "sdr" ? Type::Sdr : Type::Stoi;
    p_.optimizer.q_max = doaopt::quality_max(type_);
    if (waiting_doa_ != kUnsetDoa && !(waiting_doa_ >= -180.0 && waiting_doa_ <= 180.0)) {
      throw rt::ConfigError("parameter waiting_doa (" + std::to_string(waiting_doa_) +
                            ") must be in [-180, 180] degrees, or 1000 to publish nothing while waiting");
    }
    p_.initial_doa.reset();
    if (initial_doa_ != kUnsetDoa) p_.initial_doa = initial_doa_;
    p_.waiting_doa.reset();
    if (waiting_doa_ != kUnsetDoa) p_.waiting_doa = waiting_doa_;
    try {
      corrector_.configure(p_);
    } catch (const std::invalid_argument& e) {
      throw rt::ConfigError(e.what());
    }
    timer_->set_period(p_.window_s);
    synced_ = {};
  }

  void activate() override {
    pending_start_ = corrector_.reset(now().seconds());
    synced_ = {};
  }

  void process(const rt::Block& b) override {
    // initial_doa or waiting_doa: the first θ goes out in the first block.
    if (pending_start_) {
      emit(pending_start_, b.start);
      pending_start_.reset();
    }
  }

  const doaopt::DoaCorrector& corrector() const { return corrector_; }

 private:
  using Type = doaopt::QualityType;

  void on_estimates(const msg::DOA& m, const rt::MessageInfo& info) {
    emit(corrector_.on_estimates(m.doas.span(), m.confs.span(), info.delivered.seconds()), info.delivered);
  }

  void on_quality(const msg::Float32& m, const rt::MessageInfo& info, Type t) {
    if (t != type_) return;
    emit(corrector_.on_quality(m.data, info.delivered.seconds()), info.delivered);
  }

  void emit(std::optional<double> theta, rt::TimePoint) {
    sync_counters();
    if (!theta) return;
    msg::Float32 out;
    out.data = static_cast<float>(*theta);
    theta_pub_->publish(out);
  }

  // The library counts; the declared counters follow.
  void sync_counters() {
    const auto& c = corrector_.counters();
    const auto& s = corrector_.optimizer().state();
    auto follow = [](rt::Counter* counter, uint64_t now_value, uint64_t& seen) {
      if (now_value > seen) counter->add(now_value - seen);
      seen = now_value;
    };
    follow(windows_, c.windows, synced_.windows);
    follow(quality_nan_, c.quality_non_finite, synced_.quality_nan);
    follow(quality_early_, c.quality_before_doa, synced_.quality_early);
    follow(est_nan_, c.estimates_non_finite, synced_.est_nan);
    follow(est_rejected_, c.estimates_rejected, synced_.est_rejected);
    follow(waiting_, c.waiting, synced_.waiting);
    follow(resets_, static_cast<uint64_t>(s.resets), synced_.resets);
    follow(excitements_, static_cast<uint64_t>(s.excitements), synced_.excitements);
  }

  struct Synced {
    uint64_t windows = 0, quality_nan = 0, quality_early = 0, est_nan = 0, est_rejected = 0, waiting = 0, resets = 0,
             excitements = 0;
  };

  doaopt::CorrectorParams p_;
  std::string quality_type_ = "sdr";
  double initial_doa_ = kUnsetDoa;
  double waiting_doa_ = 0.0;
  Type type_ = Type::Sdr;
  doaopt::DoaCorrector corrector_;
  std::optional<double> pending_start_;
  Synced synced_;
  rt::Publisher<msg::Float32>* theta_pub_ = nullptr;
  rt::Timer* timer_ = nullptr;
  rt::Counter *windows_ = nullptr, *quality_nan_ = nullptr, *quality_early_ = nullptr, *est_nan_ = nullptr,
              *est_rejected_ = nullptr, *waiting_ = nullptr, *resets_ = nullptr, *excitements_ = nullptr;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::DoaOptimizerAgent, "doaoptimizer")
