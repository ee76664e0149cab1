// onlinesqa: VAD-gated online speech-quality assessment of the enhanced speech (paper section
// "Online Speech Quality Assessment"; docs/design.md §12.2, docs/quality_estimation.md §4).
//
// /jackaudio_filtered (16 kHz mono) is kept in a ring of one capture window (t_w); every hop
// (t_h) samples, sample-accurately, the last window is checked — non-finite samples, digital
// silence, clipping, and the share of its 10 ms WebRTC VAD frames that were speech — and, when
// it passes, handed to the host's deferred work (rt::DeferredWork) that runs the quality model. The estimates are smoothed as
// the paper writes it, Q_k ← α·Q_new + (1 − α)·Q_{k−1} (the first estimate starts the smoothing),
// and published on /STOI, /SDR and /masa/quality.
//
// Timing. The window completes inside a /jackaudio_filtered callback; its result is published from
// process(), at the end of a block, so every response time is a whole number of host blocks.
// * Offline (the host runs deferred work synchronously): the model runs in the process() call of
//   the first block ending at or after completion + deadline, and its result is published there.
//   Where it is published depends on the sample clock only: same input ⇒ same output. With the
//   default deadline (15 ms < one 21.3 ms block) that is the block in which the window completed.
// * Live (the host runs it on a worker thread): process() never waits. It publishes every result
//   that is ready; one that is not ready by its deadline's block is published when it is, and
//   counted as late. The agent cannot tell which host it has.
// The reference (online_sqa.py) weights the previous value instead, Q ← w·Q_prev + (1 − w)·Q_new
// with w = smooth_weight 0.9; in this file's terms that is α = 1 − w = 0.1, the default of both
// stoi_alpha and sdr_alpha (one reading for both; measured in docs/agents/onlinesqa.md).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "masa/messages/messages.hpp"
#include "masa/quality_estimation/speech_windower.hpp"
#include "masa/quality_estimation/window_checks.hpp"
#include "masa/runtime/registry.hpp"
#include "quality_estimator.hpp"

namespace masa::agents {

class OnlineSqa : public rt::Agent {
 public:
  static constexpr int kRate = 16000;
  static constexpr int64_t kClockPerSample = msg::kSampleClockRate / kRate;  // 3
  static constexpr int kSlots = 4;  // windows in flight at most (one hop each)

  void declare(rt::Declaration& d) override {
    d.doc("VAD-gated online speech-quality assessment of the enhanced speech: every hop the last capture window is "
          "estimated (STOI and SI-SDR, non-intrusive model, run off the audio path) when enough of it is speech, "
          "exponentially smoothed and published on /STOI, /SDR and /masa/quality.");
    d.latency_doc("a window's estimate is published at the end of the first block ending at or after its completion + "
                  "deadline (offline the model runs there; live it runs on a worker and is published as soon as it is ready)");
    d.subscribe<msg::JackAudio>("/jackaudio_filtered", "16 kHz mono enhanced speech",
                                [this](const msg::JackAudio& m, const rt::MessageInfo&) { on_audio(m); });
    stoi_pub_ = &d.publisher<msg::Float32>("/STOI", "smoothed STOI estimate, [0, 1]");
    sdr_pub_ = &d.publisher<msg::Float32>("/SDR", "smoothed SI-SDR estimate, dB");
    quality_pub_ = &d.publisher<msg::Quality>(
        "/masa/quality", "raw and smoothed STOI and SI-SDR, VAD speech share, response time; stamp = window end");
    d.param("window", &window_s_, "capture window assessed at once (t_w); rounded to whole 16 kHz samples")
        .unit("s")
        .range(0.5, 10.0);
    d.param("hop", &hop_s_, "time between two assessments (t_h); rounded to whole 16 kHz samples").unit("s").range(0.1, 10.0);
    d.param("min_speech_share", &min_speech_share_, "a window is assessed only when this share of its 10 ms VAD frames is speech")
        .range(0.0, 1.0);
    d.param("vad_likelihood", &vad_likelihood_, "WebRTC voice detection likelihood (high calls the most frames speech)")
        .choices({"very_low", "low", "moderate", "high"});
    d.param("stoi_alpha", &stoi_alpha_,
            "smoothing weight of the new STOI value: Q ← α·Q_new + (1 − α)·Q_prev (0.1, as sdr_alpha: the reference's "
            "smooth_weight 0.9 on the old value; the paper's 0.65 steered worse, docs/agents/onlinesqa.md)")
        .range(0.0, 1.0);
    d.param("sdr_alpha", &sdr_alpha_,
            "smoothing weight of the new SI-SDR value (0.1 = the reference's smooth_weight 0.9 on the old value)")
        .range(0.0, 1.0);
    d.param("model", &model_,
            "safetensors weight file of the quality estimator (its architecture metadata picks the estimator: 'qe-s' = "
            "qe-small); relative paths are under the data directory");
    d.param("deadline", &deadline_s_,
            "time after a window's completion by which its estimate is due: offline the worker is awaited at the first "
            "block ending at or after it; live a result later than that is counted as late")
        .unit("s")
        .range(0.0, 1.5);
    d.param("silence_level", &silence_db_, "a window whose RMS is below this level is silence and is not assessed")
        .unit("dBFS")
        .range(-120.0, 0.0);
    d.param("clip_level", &clip_level_, "a sample with |x| at or above this is counted as clipped").range(0.5, 1.0);
    d.param("max_clipped_share", &max_clipped_share_, "a window with a larger share of clipped samples is not assessed")
        .range(0.0, 1.0);
    assessed_ = &d.counter("windows_assessed", "windows handed to the quality model");
    published_ = &d.counter("estimates_published", "estimates published on /STOI, /SDR and /masa/quality");
    low_speech_ = &d.counter("windows_low_speech", "windows skipped: VAD speech share below min_speech_share");
    silent_ = &d.counter("windows_silent", "windows skipped: RMS below silence_level");
    clipped_ = &d.counter("windows_clipped", "windows skipped: more than max_clipped_share of the samples clipped");
    non_finite_ = &d.counter("windows_non_finite", "windows skipped: NaN or infinite samples");
    busy_ = &d.counter("windows_busy", "windows skipped: every worker slot was still in flight");
    failed_ = &d.counter("estimates_failed", "windows the model failed on (exception or non-finite output); nothing published");
    late_ = &d.counter("estimates_late", "live: estimates not ready by their deadline");
    vad_frames_ = &d.counter("vad_frames", "10 ms frames the VAD decided");
    vad_speech_ = &d.counter("vad_speech_frames", "10 ms frames the VAD called speech");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    window_ = static_cast<int>(std::lround(window_s_ * kRate));
    hop_ = static_cast<int>(std::lround(hop_s_ * kRate));
    deadline_ = rt::seconds_to_samples(deadline_s_);
    checks_ = {silence_db_, clip_level_, max_clipped_share_};
    smoother_.configure(stoi_alpha_, sdr_alpha_);
    try {
      vad::VoiceActivityParams vp;
      vp.sample_rate = kRate;
      vp.likelihood = vad::likelihood_from_string(vad_likelihood_);
      windower_.configure(window_, hop_, vp);
    } catch (const std::exception& e) {
      throw rt::ConfigError(std::string("parameter vad_likelihood: ") + e.what());
    }
    const auto path = ctx.resolve(model_);
    try {
      estimator_ = sqa::load_quality_estimator(path);
      estimator_->prepare(window_);
    } catch (const std::exception& e) {
      throw rt::ConfigError(std::string("parameter model: ") + e.what());
    }
    if (ctx.info) {
      ctx.info("onlinesqa: " + estimator_->describe() + " from " + path.string() + "; window " + std::to_string(window_) +
               " samples, hop " + std::to_string(hop_));
    }
    jobs_.assign(kSlots, Job{});
    for (auto& j : jobs_) j.samples.assign(static_cast<size_t>(window_), 0.0f);
    work_ = ctx.make_deferred_work();
    reset();
  }

  void activate() override {
    reset();
    if (estimator_ && work_) work_->start([this](int slot) { estimate(jobs_[static_cast<size_t>(slot)]); }, kSlots);
  }

  void deactivate() override {
    if (work_) work_->stop();
  }

  void process(const rt::Block& block) override {
    while (work_->pending()) {
      const auto p = work_->poll(block.start.sample, block.end().sample);
      if (p.became_late) late_->add();
      if (p.slot < 0) break;
      publish(jobs_[static_cast<size_t>(p.slot)], block.end().sample);
      work_->release();
    }
  }

  int64_t latency_samples() const override { return deadline_; }

 private:
  // One window handed to the deferred work; the agent writes it before submitting, the work
  // writes result and failed, the agent reads them after poll() gives the slot.
  struct Job {
    std::vector<float> samples;
    int64_t window_end_clock = 0;  // sample clock (48 kHz) just after the window's last sample
    int64_t completed_at = 0;      // host clock when the window completed at the agent
    float speech_share = 0.0f;
    sqa::WindowQuality result;
    bool failed = false;
  };

  void reset() {
    windower_.reset();
    vad_seen_ = speech_seen_ = 0;
    smoother_.reset();
  }

  void on_audio(const msg::JackAudio& m) {
    const int64_t clock0 = msg::time_to_sample_clock(m.header.stamp);
    windower_.push(m.data.span(), [&](size_t i) { window_complete(clock0 + static_cast<int64_t>(i + 1) * kClockPerSample); });
    // The windower counts the VAD's frames; the declared counters follow.
    vad_frames_->add(windower_.frames_decided() - vad_seen_);
    vad_speech_->add(windower_.speech_frames() - speech_seen_);
    vad_seen_ = windower_.frames_decided();
    speech_seen_ = windower_.speech_frames();
  }

  void window_complete(int64_t window_end_clock) {
    switch (quality::check_window_levels(windower_.ring(), checks_)) {
      case quality::WindowVerdict::NonFinite: non_finite_->add(); return;
      case quality::WindowVerdict::Silent: silent_->add(); return;
      case quality::WindowVerdict::Clipped: clipped_->add(); return;
      case quality::WindowVerdict::Assess: break;
    }
    const float share = windower_.speech_share();
    if (share < min_speech_share_) {
      low_speech_->add();
      return;
    }
    const int slot = work_->free_slot();
    if (slot < 0) {
      busy_->add();
      return;
    }
    Job* job = &jobs_[static_cast<size_t>(slot)];
    windower_.copy_window(job->samples);
    job->window_end_clock = window_end_clock;
    job->completed_at = now().sample;
    job->speech_share = share;
    work_->submit(job->completed_at + deadline_);
    assessed_->add();
  }

  // On the host's deferred-work thread (offline: in process()).
  void estimate(Job& job) {
    try {
      job.result = estimator_->estimate(job.samples);
      job.failed = !std::isfinite(job.result.stoi) || !std::isfinite(job.result.si_sdr_db);
    } catch (...) {
      job.failed = true;
    }
  }

  void publish(const Job& job, int64_t publish_clock) {
    if (job.failed) {
      failed_->add();
      return;
    }
    const double stoi = job.result.stoi, sdr = job.result.si_sdr_db;
    smoother_.update(stoi, sdr);
    const double stoi_q = smoother_.stoi(), sdr_q = smoother_.sdr();
    stoi_pub_->publish(msg::Float32{static_cast<float>(stoi_q)});
    sdr_pub_->publish(msg::Float32{static_cast<float>(sdr_q)});
    msg::Quality q;
    q.stoi = static_cast<float>(stoi);
    q.stoi_smoothed = static_cast<float>(stoi_q);
    q.si_sdr = static_cast<float>(sdr);
    q.si_sdr_smoothed = static_cast<float>(sdr_q);
    q.speech_share = job.speech_share;
    q.window_seconds = static_cast<float>(window_) / kRate;
    q.response_time = static_cast<float>(static_cast<double>(publish_clock - job.completed_at) / msg::kSampleClockRate);
    q.header.stamp = msg::sample_clock_to_time(job.window_end_clock);
    quality_pub_->publish(q);
    published_->add();
  }

  // Parameters (paper / reference values).
  double window_s_ = 3.0;
  double hop_s_ = 1.5;
  double min_speech_share_ = 0.75;
  std::string vad_likelihood_ = "low";
  double stoi_alpha_ = 0.1;
  double sdr_alpha_ = 0.1;
  std::string model_ = "models/qe-small.safetensors";
  double deadline_s_ = 0.015;
  double silence_db_ = -60.0;
  double clip_level_ = 0.99;
  double max_clipped_share_ = 0.001;

  rt::Publisher<msg::Float32>* stoi_pub_ = nullptr;
  rt::Publisher<msg::Float32>* sdr_pub_ = nullptr;
  rt::Publisher<msg::Quality>* quality_pub_ = nullptr;
  rt::Counter *assessed_ = nullptr, *published_ = nullptr, *low_speech_ = nullptr, *silent_ = nullptr,
              *clipped_ = nullptr, *non_finite_ = nullptr, *busy_ = nullptr, *failed_ = nullptr, *late_ = nullptr,
              *vad_frames_ = nullptr, *vad_speech_ = nullptr;

  int window_ = 48000, hop_ = 24000;
  int64_t deadline_ = 720;
  quality::SpeechWindower windower_;
  uint64_t vad_seen_ = 0, speech_seen_ = 0;
  std::unique_ptr<sqa::QualityEstimator> estimator_;
  std::vector<Job> jobs_;
  std::unique_ptr<rt::DeferredWork> work_;
  quality::WindowCheckParams checks_;
  quality::QualitySmoother smoother_;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::OnlineSqa, "onlinesqa")
