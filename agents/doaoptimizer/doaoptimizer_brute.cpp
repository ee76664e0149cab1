// doaoptimizer_brute: the steering side of the Brute paradigm (the reference's doaoptimizer_brute).
// A thin adapter of masa::doaopt::BruteSearch: every wait_for_qual it asks onlinesqa_brute for the
// quality of candidate steerings around the current DOA, moves to the best (merged with soundloc's
// /theta_est, as the reference meant to) and publishes it on /theta.
#include <cmath>
#include <string>

#include "masa/doa_optimization/brute_search.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class DoaOptimizerBruteAgent : public rt::Agent {
 public:
  static constexpr double kUnsetDoa = 1000.0;

  void declare(rt::Declaration& d) override {
    d.doc("Brute-force DOA search (the reference's doaoptimizer_brute): every wait_for_qual it asks onlinesqa_brute for "
          "the estimated quality of steps candidate steerings over θ ± range (the range shrinking from range_initial to "
          "range_final over max_iterations answers), takes the best, merges it with soundloc's /theta_est by their "
          "variability (the reference computes this merge and then discards it) and publishes θ on /theta.");
    theta_pub_ = &d.publisher<msg::Float32>("/theta", "steering θ (deg, wrapped to (-180, 180])");
    request_pub_ = &d.publisher<msg::BruteRequest>("/masa/brute_request", "candidates to evaluate around the current θ");
    d.subscribe<msg::DOA>("/theta_est", "soundloc's DOAs and confidences: the start point and the merge input",
                          [this](const msg::DOA& m, const rt::MessageInfo&) { emit(search_.on_estimates(m.doas.span(), m.confs.span())); });
    d.subscribe<msg::BruteQualities>("/masa/brute_qualities", "onlinesqa_brute's answers",
                                     [this](const msg::BruteQualities& m, const rt::MessageInfo&) { on_answer(m); });
    d.param("wait_for_qual", &period_s_, "time between requests (and republishing θ)").unit("s").range(0.05, 60.0);
    d.param("range_initial", &p_.range_initial_deg, "candidates span θ ± this at the start of a shrink cycle (reqrange_ini)")
        .unit("deg")
        .range(0.1, 90.0);
    d.param("range_final", &p_.range_final_deg, "… and θ ± this at its end (reqrange_fin)").unit("deg").range(0.1, 90.0);
    d.param("steps", &p_.steps, "candidates per request (reqsteps; an even count gets one more, the centre)").range(1, 31);
    d.param("max_iterations", &p_.max_iterations, "answers per shrink cycle (maxiter; 0 = no shrinking)").range(0, 100000);
    d.param("merge_doas", &p_.merge, "merge the best candidate with soundloc's θ_est (what the reference computed but discarded)");
    d.param("history_length", &p_.history_length, "θ_est and search-result entries the merge weighs").range(2, 100);
    d.param("quality_type", &quality_type_, "which estimate to maximise: stoi or sdr").choices({"stoi", "sdr"});
    d.param("initial_doa", &initial_doa_, "start direction; 1000 = unset: wait for soundloc's first accepted DOA")
        .unit("deg")
        .range(-180.0, kUnsetDoa);
    d.param("waiting_doa", &waiting_doa_, "steering published every wait_for_qual until a DOA is known; 1000 = none")
        .unit("deg")
        .range(-180.0, kUnsetDoa);
    requests_ = &d.counter("requests", "requests sent to onlinesqa_brute");
    answers_ = &d.counter("answers", "answers with candidates (the search moved)");
    empty_ = &d.counter("answers_empty", "answers without candidates (window not assessed)");
    stale_ = &d.counter("answers_stale", "answers to a request no longer awaited");
    timeouts_ = &d.counter("timeouts", "requests asked again because no answer came within answer_timeout");
    rejected_ = &d.counter("theta_est_rejected", "θ_est messages with no entry the intake accepts");
    timer_ = &d.timer("ask", "sends the next request and republishes θ", period_s_, [this](rt::TimePoint t) { tick(t); });
  }

  void configure(const rt::ConfigureContext&) override {
    for (auto [name, v] : {std::pair{"initial_doa", initial_doa_}, std::pair{"waiting_doa", waiting_doa_}})
      if (v != kUnsetDoa && !(v >= -180.0 && v <= 180.0))
        throw rt::ConfigError(std::string("parameter ") + name + " (" + std::to_string(v) + ") must be in [-180, 180] degrees, or 1000");
    p_.initial_doa.reset();
    if (initial_doa_ != kUnsetDoa) p_.initial_doa = initial_doa_;
    p_.answer_timeout_s = std::max(2.0, 8.0 * period_s_);
    try {
      search_.configure(p_);
    } catch (const std::invalid_argument& e) {
      throw rt::ConfigError(e.what());
    }
    sdr_ = quality_type_ == "sdr";
    timer_->set_period(period_s_);
  }

  void activate() override {
    search_.reset();
    synced_ = {};
    start_pending_ = true;
  }

  // The first block steers and asks at once, as every tick after it.
  void process(const rt::Block& b) override {
    if (!start_pending_) return;
    start_pending_ = false;
    tick(b.start);
  }

 private:
  // Republishes θ (or the waiting steering) and asks for the next candidates.
  void tick(rt::TimePoint t) {
    if (search_.started()) {
      emit(search_.current_deg());
    } else if (waiting_doa_ != kUnsetDoa) {
      emit(waiting_doa_);
    }
    ask(t);
  }

  void ask(rt::TimePoint t) {
    const auto r = search_.next_request(t.seconds());
    if (r) {
      msg::BruteRequest m;
      m.theta = static_cast<float>(r->theta_deg);
      m.range = static_cast<float>(r->range_deg);
      m.steps = r->steps;
      m.id = r->id;
      m.header.stamp = msg::sample_clock_to_time(t.sample);
      request_pub_->publish(m);
    }
    sync_counters();
  }

  // An empty answer (no speech in the window) frees the search: the next tick asks again.
  void on_answer(const msg::BruteQualities& m) {
    const auto theta = search_.on_answer(m.id, m.thetas.span(), sdr_ ? m.si_sdr.span() : m.stoi.span());
    emit(theta);
    sync_counters();
  }

  void emit(std::optional<double> theta) {
    if (!theta) return;
    theta_pub_->publish(msg::Float32{static_cast<float>(*theta)});
  }

  void sync_counters() {
    const auto& c = search_.counters();
    auto follow = [](rt::Counter* counter, uint64_t now_value, uint64_t& seen) {
      if (now_value > seen) counter->add(now_value - seen);
      seen = now_value;
    };
    follow(requests_, c.requests, synced_.requests);
    follow(answers_, c.answers - c.empty_answers, synced_.answers);
    follow(empty_, c.empty_answers, synced_.empty);
    follow(stale_, c.stale_answers, synced_.stale);
    follow(timeouts_, c.timeouts, synced_.timeouts);
    follow(rejected_, c.estimates_rejected, synced_.rejected);
  }

  struct Synced {
    uint64_t requests = 0, answers = 0, empty = 0, stale = 0, timeouts = 0, rejected = 0;
  };

  doaopt::BruteSearchParams p_;
  double period_s_ = 0.25;
  std::string quality_type_ = "stoi";
  double initial_doa_ = kUnsetDoa;
  double waiting_doa_ = 15.0;
  bool sdr_ = false;
  bool start_pending_ = false;
  doaopt::BruteSearch search_;
  Synced synced_;
  rt::Publisher<msg::Float32>* theta_pub_ = nullptr;
  rt::Publisher<msg::BruteRequest>* request_pub_ = nullptr;
  rt::Timer* timer_ = nullptr;
  rt::Counter *requests_ = nullptr, *answers_ = nullptr, *empty_ = nullptr, *stale_ = nullptr, *timeouts_ = nullptr,
              *rejected_ = nullptr;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::DoaOptimizerBruteAgent, "doaoptimizer_brute")
