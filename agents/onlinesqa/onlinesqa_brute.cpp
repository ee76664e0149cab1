// onlinesqa_brute: the quality side of the Brute paradigm (the reference's online_sqa_brute and
// its BruteTheta service). It keeps the last capture window of the microphones; when
// doaoptimizer_brute asks (/masa/brute_request: θ, range, steps) it beamforms that same window
// once per candidate steering (θ + linspace(−range, range, steps)), checks the centre candidate's
// beam (levels and voice activity, as onlinesqa checks a window), estimates STOI and SI-SDR of
// every candidate's beam with the quality model and answers on /masa/brute_qualities (empty when
// the window is not assessed, so the optimizer asks again).
//
// What is evaluated is the beam before the enhancer (the reference's audio_to_eval 'pre'): the
// enhancer's state depends on the steering history, and running it per candidate would cost
// steps × its real-time share. The candidates run off the audio path, in the host's deferred work
// (offline synchronously at the request time + deadline, live on a worker); nothing allocates
// once configured.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "masa/beamforming/beamformer.hpp"
#include "masa/core/angles.hpp"
#include "masa/dsp/fir_decimator.hpp"
#include "masa/messages/messages.hpp"
#include "masa/quality_estimation/window_checks.hpp"
#include "masa/runtime/registry.hpp"
#include "masa/voice_activity/voice_activity_detector.hpp"
#include "quality_estimator.hpp"

namespace masa::agents {

class OnlineSqaBrute : public rt::Agent {
 public:
  static constexpr int kRate16 = 16000;
  static constexpr int kSlots = 2;

  void declare(rt::Declaration& d) override {
    d.doc("Brute-force quality of candidate steerings (the reference's online_sqa_brute): on each /masa/brute_request it "
          "beamforms the last capture window of the microphones once per candidate direction, checks the centre beam's "
          "levels and voice activity, estimates STOI and SI-SDR of every candidate's beam (before the enhancer) off the "
          "audio path and answers on /masa/brute_qualities.");
    d.latency_doc("an answer is published at the end of the first block ending at or after the request + deadline "
                  "(offline the candidates are evaluated there; live on a worker, published when ready)");
    in_ = &d.audio_input("mics", {rt::kSampleRate, 0, "one channel per mic of the set's array, as the beamformer's"});
    d.subscribe<msg::BruteRequest>("/masa/brute_request", "candidates to evaluate: θ ± range in steps directions",
                                   [this](const msg::BruteRequest& m, const rt::MessageInfo&) { on_request(m); });
    answer_pub_ = &d.publisher<msg::BruteQualities>(
        "/masa/brute_qualities", "each candidate's estimated STOI and SI-SDR (empty: window not assessed); stamp = window end");
    d.param("window", &window_s_, "capture window beamformed per candidate (t_w)").unit("s").range(0.5, 10.0);
    d.param("method", &method_, "beamformer rebuilt for each candidate (the reference's beamformtype)").choices({"mvdr", "phase"});
    d.param("cov_smooth", &cov_smooth_,
            "MVDR covariance smoothing per block for the candidates; each starts from a cleared covariance, so it must "
            "settle within the window (0.95: ~20 blocks, 0.4 s)")
        .range(0.0, 0.9999);
    d.param("max_steps", &max_steps_, "most candidates one request may ask for").range(1, static_cast<double>(msg::kMaxBruteCandidates));
    d.param("min_speech_share", &min_speech_share_,
            "a window is assessed only when this share of the centre beam's 10 ms VAD frames is speech")
        .range(0.0, 1.0);
    d.param("vad_likelihood", &vad_likelihood_, "WebRTC voice detection likelihood").choices({"very_low", "low", "moderate", "high"});
    d.param("model", &model_, "safetensors weight file of the quality estimator (as onlinesqa's)");
    d.param("deadline", &deadline_s_, "time after a request by which its answer is due (offline it is computed then)")
        .unit("s")
        .range(0.0, 1.5);
    d.param("silence_level", &checks_.silence_db, "a centre beam whose RMS is below this is silence").unit("dBFS").range(-120.0, 0.0);
    answered_ = &d.counter("answers", "requests answered with candidate qualities");
    empty_ = &d.counter("answers_empty", "requests answered empty: the window was not assessed (see the other counters)");
    early_ = &d.counter("requests_early", "requests before one capture window had been received");
    busy_ = &d.counter("requests_busy", "requests while every evaluation slot was in flight");
    bad_ = &d.counter("requests_bad", "requests with a non-finite direction, a negative range or too many steps");
    low_speech_ = &d.counter("windows_low_speech", "windows not assessed: VAD speech share below min_speech_share");
    silent_ = &d.counter("windows_silent", "windows not assessed: silent, clipped or non-finite");
    failed_ = &d.counter("estimates_failed", "candidates the model failed on (exception or non-finite output)");
    late_ = &d.counter("answers_late", "live: answers not ready by their deadline");
    evaluated_ = &d.counter("candidates_evaluated", "candidate beams estimated");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    if (ctx.array == nullptr) throw rt::ConfigError("needs the set's microphone array (add `array:` to the set)");
    const ArrayGeometry& array = *ctx.array;
    if (in_->channels() != array.mic_count())
      throw rt::ConfigError("input 'mics' has " + std::to_string(in_->channels()) + " channel(s) but array '" + array.name +
                            "' has " + std::to_string(array.mic_count()) + " mics");
    mics_ = array.mic_count();
    blocks_ = static_cast<int>(std::lround(window_s_ * rt::kSampleRate / rt::kBlockFrames));
    window48_ = blocks_ * rt::kBlockFrames;
    window16_ = window48_ / 3;
    deadline_ = rt::seconds_to_samples(deadline_s_);
    beamforming::BeamformerParams p;
    p.method = method_ == "phase" ? beamforming::Method::PhaseMask : beamforming::Method::Mvdr;
    p.hop = rt::kBlockFrames;
    p.sample_rate = rt::kSampleRate;
    p.mvdr.cov_smooth = cov_smooth_;
    try {
      bf_.configure(array, p);
      vad::VoiceActivityParams vp;
      vp.sample_rate = kRate16;
      vp.likelihood = vad::likelihood_from_string(vad_likelihood_);
      vad_.configure(vp);
    } catch (const std::exception& e) {
      throw rt::ConfigError(e.what());
    }
    const auto path = ctx.resolve(model_);
    try {
      estimator_ = sqa::load_quality_estimator(path);
      estimator_->prepare(window16_);
    } catch (const std::exception& e) {
      throw rt::ConfigError(std::string("parameter model: ") + e.what());
    }
    decimator_.configure({.factor = rt::kSampleRate / kRate16, .half_length = 48, .cutoff = 0.45});
    ring_.assign(static_cast<size_t>(mics_) * window48_, 0.0f);
    beam48_.assign(static_cast<size_t>(window48_), 0.0f);
    frame_.assign(static_cast<size_t>(vad_.frame_samples()), 0.0f);
    jobs_.assign(kSlots, Job{});
    for (auto& j : jobs_) {
      j.mics.assign(ring_.size(), 0.0f);
      j.beams.assign(static_cast<size_t>(max_steps_) * window16_, 0.0f);
    }
    work_ = ctx.make_deferred_work();
    if (ctx.info)
      ctx.info("onlinesqa_brute: " + estimator_->describe() + " from " + path.string() + "; " + method_ + " candidates over " +
               std::to_string(window48_) + " samples");
    reset();
  }

  void activate() override {
    reset();
    if (estimator_ && work_) work_->start([this](int slot) { evaluate(jobs_[static_cast<size_t>(slot)]); }, kSlots);
  }
  void deactivate() override {
    if (work_) work_->stop();
  }

  void process(const rt::Block& block) override {
    // The audio path: the block goes into the ring, nothing else.
    const int n = std::min(in_->frames(), rt::kBlockFrames);
    for (int c = 0; c < mics_; ++c) {
      const auto x = in_->channel(c);
      float* ring = ring_.data() + static_cast<size_t>(c) * window48_;
      for (int i = 0; i < n; ++i) ring[(received_ + i) % window48_] = std::isfinite(x[static_cast<size_t>(i)]) ? x[static_cast<size_t>(i)] : 0.0f;
    }
    received_ += n;
    while (work_->pending()) {
      const auto p = work_->poll(block.start.sample, block.end().sample);
      if (p.became_late) late_->add();
      if (p.slot < 0) break;
      answer(jobs_[static_cast<size_t>(p.slot)]);
      work_->release();
    }
  }

  int64_t latency_samples() const override { return deadline_; }

 private:
  struct Job {
    std::vector<float> mics;   // planar, window48_ per mic, in time order
    std::vector<float> beams;  // the candidates' 16 kHz beams, window16_ each
    uint32_t id = 0;
    int steps = 0;
    std::array<float, msg::kMaxBruteCandidates> thetas{}, stoi{}, sdr{};
    std::array<bool, msg::kMaxBruteCandidates> ok{};
    int64_t window_end_clock = 0;
    bool assessed = false;
  };

  void reset() {
    received_ = 0;
    std::fill(ring_.begin(), ring_.end(), 0.0f);
  }

  void reply_empty(uint32_t id) {
    msg::BruteQualities a;
    a.id = id;
    a.header.stamp = msg::sample_clock_to_time(now().sample);
    answer_pub_->publish(a);
    empty_->add();
  }

  void on_request(const msg::BruteRequest& r) {
    if (!std::isfinite(r.theta) || !std::isfinite(r.range) || r.range < 0.0f || r.steps < 1 || r.steps > max_steps_) {
      bad_->add();
      reply_empty(r.id);
      return;
    }
    if (received_ < window48_) {
      early_->add();
      reply_empty(r.id);
      return;
    }
    const int slot = work_->free_slot();
    if (slot < 0) {
      busy_->add();
      reply_empty(r.id);
      return;
    }
    Job& j = jobs_[static_cast<size_t>(slot)];
    j.id = r.id;
    j.steps = r.steps;
    for (int s = 0; s < r.steps; ++s) {
      const double f = r.steps == 1 ? 0.0 : -1.0 + 2.0 * s / (r.steps - 1);
      j.thetas[static_cast<size_t>(s)] = static_cast<float>(wrap180(r.theta + f * r.range));
    }
    const int64_t start = received_ % window48_;
    for (int c = 0; c < mics_; ++c) {
      const float* ring = ring_.data() + static_cast<size_t>(c) * window48_;
      float* dst = j.mics.data() + static_cast<size_t>(c) * window48_;
      std::copy(ring + start, ring + window48_, dst);
      std::copy(ring, ring + start, dst + (window48_ - start));
    }
    j.window_end_clock = now().sample;
    work_->submit(now().sample + deadline_);
  }

  // One candidate's 16 kHz beam of the job's window: a cleared beamformer over the whole window,
  // then decimated whole (no converter state to clear: libsoxr's clearing allocates).
  void beamform(Job& j, int s) {
    std::array<const float*, beamforming::kMaxMics> ptrs{};
    bf_.reset();
    bf_.steer(j.thetas[static_cast<size_t>(s)]);
    for (int b = 0; b < blocks_; ++b) {
      for (int c = 0; c < mics_; ++c)
        ptrs[static_cast<size_t>(c)] = j.mics.data() + static_cast<size_t>(c) * window48_ + static_cast<size_t>(b) * rt::kBlockFrames;
      bf_.process({ptrs.data(), static_cast<size_t>(mics_)}, {beam48_.data() + static_cast<size_t>(b) * rt::kBlockFrames, rt::kBlockFrames});
    }
    decimator_.process(beam48_, {j.beams.data() + static_cast<size_t>(s) * window16_, static_cast<size_t>(window16_)});
  }

  // On the host's deferred-work thread (offline: in process()). Allocates nothing. The centre
  // candidate is beamformed and checked first: a window without speech costs one beam.
  void evaluate(Job& j) {
    const int centre_index = j.steps / 2;
    beamform(j, centre_index);
    const std::span<const float> centre{j.beams.data() + static_cast<size_t>(centre_index) * window16_, static_cast<size_t>(window16_)};
    j.assessed = false;
    if (quality::check_window_levels(centre, checks_) != quality::WindowVerdict::Assess) {
      silent_->add();
      return;
    }
    // The detector is not reset between windows (WebRTC's reset allocates): its noise model
    // carries on from the previous centre beams, which overlap this one.
    const size_t f = frame_.size();
    int frames = 0, speech = 0;
    for (size_t at = 0; at + f <= centre.size(); at += f, ++frames) {
      std::copy_n(centre.begin() + static_cast<std::ptrdiff_t>(at), f, frame_.begin());
      speech += vad_.process(frame_) ? 1 : 0;
    }
    if (frames == 0 || static_cast<double>(speech) < min_speech_share_ * frames) {
      low_speech_->add();
      return;
    }
    j.assessed = true;
    for (int s = 0; s < j.steps; ++s) {
      if (s != centre_index) beamform(j, s);
      const std::span<const float> beam{j.beams.data() + static_cast<size_t>(s) * window16_, static_cast<size_t>(window16_)};
      bool ok = false;
      try {
        const auto q = estimator_->estimate(beam);
        j.stoi[static_cast<size_t>(s)] = static_cast<float>(q.stoi);
        j.sdr[static_cast<size_t>(s)] = static_cast<float>(q.si_sdr_db);
        ok = std::isfinite(q.stoi) && std::isfinite(q.si_sdr_db);
      } catch (...) {
      }
      j.ok[static_cast<size_t>(s)] = ok;
    }
  }

  void answer(const Job& j) {
    if (!j.assessed) {
      reply_empty(j.id);
      return;
    }
    msg::BruteQualities a;
    a.id = j.id;
    for (int s = 0; s < j.steps; ++s) {
      if (!j.ok[static_cast<size_t>(s)]) {
        failed_->add();
        continue;
      }
      a.thetas.push_back(j.thetas[static_cast<size_t>(s)]);
      a.stoi.push_back(j.stoi[static_cast<size_t>(s)]);
      a.si_sdr.push_back(j.sdr[static_cast<size_t>(s)]);
      evaluated_->add();
    }
    a.header.stamp = msg::sample_clock_to_time(j.window_end_clock);
    answer_pub_->publish(a);
    answered_->add();
  }

  double window_s_ = 3.0;
  std::string method_ = "mvdr";
  double cov_smooth_ = 0.95;
  int max_steps_ = 15;
  double min_speech_share_ = 0.5;
  std::string vad_likelihood_ = "low";
  std::string model_ = "models/qe-small.safetensors";
  double deadline_s_ = 0.015;
  quality::WindowCheckParams checks_;

  rt::AudioInput* in_ = nullptr;
  rt::Publisher<msg::BruteQualities>* answer_pub_ = nullptr;
  rt::Counter *answered_ = nullptr, *empty_ = nullptr, *early_ = nullptr, *busy_ = nullptr, *bad_ = nullptr,
              *low_speech_ = nullptr, *silent_ = nullptr, *failed_ = nullptr, *late_ = nullptr, *evaluated_ = nullptr;

  int mics_ = 0, blocks_ = 0;
  int64_t window48_ = 0, window16_ = 0, deadline_ = 720, received_ = 0;
  beamforming::Beamformer bf_;
  dsp::FirDecimator decimator_;
  vad::VoiceActivityDetector vad_;
  std::unique_ptr<sqa::QualityEstimator> estimator_;
  std::unique_ptr<rt::DeferredWork> work_;
  std::vector<float> ring_, beam48_, frame_;
  std::vector<Job> jobs_;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::OnlineSqaBrute, "onlinesqa_brute")
