#pragma once
// The four beamformer agents (beamformphase, beamformphasemix, beamformmvdr, beamformmvdrmix)
// are one adapter around masa::beamforming::Beamformer, differing in the per-bin rule and in
// whether an interference estimate is produced. Each variant's .cpp registers one name.
//
// Audio: `mics` (48 kHz, one channel per mic of the set's array) → `out` (48 kHz target) and,
// for the mix variants, `interference`; both delayed by exactly one block (1024 samples).
// 16 kHz stream: /jackaudio (mono) or /jackaudiostereo ([target, interference] interleaved),
// message_frames frames per message, through libsoxr configured in configure().
// Steering: /theta (degrees) is kept in an atomic and applied at the start of the next
// process(), so a block is always beamformed with one steering and nothing races.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "masa/beamforming/beamformer.hpp"
#include "masa/core/angles.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

inline constexpr int kStreamRate = 16000;

class BeamformAgent : public rt::Agent {
 public:
  BeamformAgent(beamforming::Method method, bool mix) : method_(method), mix_(mix) {}

  void declare(rt::Declaration& d) override {
    const bool phase = method_ == beamforming::Method::PhaseMask;
    const std::string rule = phase ? "phase-based frequency masking (a bin is kept when the steered mic phases agree)"
                                   : "MVDR with a recursively smoothed covariance, 50-6000 Hz by default";
    d.doc(std::string(mix_ ? "Beamformer with interference estimate: " : "Beamformer: ") + rule +
          ", steered at θ from /theta. 48 kHz output port(s) and a 16 kHz stream on " +
          (mix_ ? "/jackaudiostereo ([target, interference] interleaved)." : "/jackaudio (mono)."));
    d.latency_doc("one block (1024 samples) of weighted overlap-add: the 48 kHz ports are the input delayed by exactly "
                  "1024 samples; the declared latency adds the resampler's largest hold-back of the 16 kHz stream "
                  "(stream sample j is 48 kHz output sample 3j)");
    in_ = &d.audio_input("mics", {rt::kSampleRate, 0, "one channel per mic of the set's array (channel c = mic c, mic0 = "
                                                      "phase reference), 2 to 16 mics"});
    out_ = &d.audio_output("out", {rt::kSampleRate, 1, "target estimate, the steered direction, delayed by 1024 samples"});
    if (mix_) {
      interf_ = &d.audio_output("interference", {rt::kSampleRate, 1,
                                                  phase ? "cumulative interference: the reference bins the mask rejected "
                                                          "(default: reference − target, so out + interference = reference)"
                                                        : "reference mic − target, delayed by 1024 samples"});
    }
    pub_ = &d.publisher<msg::JackAudio>(
        mix_ ? "/jackaudiostereo" : "/jackaudio",
        mix_ ? "16 kHz [target, interference] interleaved, message_frames frame pairs per message; stamp = sample clock"
             : "16 kHz target, message_frames samples per message; stamp = sample clock");
    d.subscribe<msg::Float32>("/theta", "steering azimuth θ in degrees; applied at the next block boundary",
                              [this](const msg::Float32& m, const rt::MessageInfo&) { on_theta(m.data); });

    d.param("initial_doa", &initial_doa_, "steering before any /theta arrives").unit("deg").range(-360.0, 360.0);
    if (phase) {
      d.param("min_phase", &phase_.min_phase_deg, "a bin is kept when the mean pairwise steered phase difference is below this")
          .unit("deg")
          .range(0.1, 180.0);
      d.param("mag_mult", &phase_.mag_mult, "gain of rejected bins").range(0.0, 1.0);
      d.param("mag_threshold", &phase_.mag_threshold, "bins whose mean magnitude / 2048 is at or below this are rejected")
          .range(0.0, 1.0);
      if (mix_) {
        d.param("interference_rule", &interference_rule_,
                "complement: reference − target (the two outputs sum to the reference); rejected: the reference bins "
                "the mask rejected, as the reference code")
            .choices({"complement", "rejected"});
      }
    } else {
      d.param("cov_smooth", &mvdr_.cov_smooth, "covariance smoothing factor per block").range(0.0, 0.999999);
      d.param("diag_loading", &mvdr_.diag_loading, "diagonal loading, relative to the mean mic power").range(1e-9, 10.0);
      d.param("freq_min", &mvdr_.freq_min, "lowest beamformed frequency").unit("Hz").range(0.0, 24000.0);
      d.param("freq_max", &mvdr_.freq_max, "highest beamformed frequency").unit("Hz").range(0.0, 24000.0);
      d.param("mag_threshold", &mvdr_.mag_threshold, "bins whose mean magnitude / 2048 is at or below this are not beamformed")
          .range(0.0, 1.0);
      d.param("reject_gain", &mvdr_.reject_gain, "gain of the reference in bins that are not beamformed").range(0.0, 1.0);
    }
    d.param("message_frames", &message_frames_, "16 kHz frames per stream message (a stereo message holds twice as many values)").range(16, 2048);

    bad_theta_ = &d.warning("bad_theta", "ignored a /theta value that is NaN, infinite or beyond ±360°; the steering is unchanged");
    bad_input_ = &d.warning("nonfinite_input", "NaN/Inf input samples were replaced by 0");
    short_block_ = &d.warning("short_block", "an input block had fewer than 1024 frames; it was padded with zeros");
    steered_ = &d.counter("steering_updates", "/theta values applied");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    if (ctx.array == nullptr) {
      throw rt::ConfigError("needs the set's microphone array (add `array:` to the set): the steering comes from its geometry");
    }
    const ArrayGeometry& array = *ctx.array;
    if (in_->channels() != array.mic_count()) {
      throw rt::ConfigError("input 'mics' has " + std::to_string(in_->channels()) + " channel(s) but array '" + array.name +
                            "' has " + std::to_string(array.mic_count()) + " mics; connect one channel per mic");
    }
    beamforming::BeamformerParams p;
    p.method = method_;
    p.interference = mix_;
    p.interference_rule = interference_rule_ == "rejected" ? beamforming::InterferenceRule::RejectedBins
                                                           : beamforming::InterferenceRule::Complement;
    p.hop = rt::kBlockFrames;
    p.sample_rate = rt::kSampleRate;
    p.initial_doa_deg = wrap180(initial_doa_);
    p.phase = phase_;
    p.mvdr = mvdr_;
    try {
      bf_.configure(array, p);
    } catch (const std::invalid_argument& e) {
      throw rt::ConfigError(e.what());
    }
    const int ch = mix_ ? 2 : 1;
    resampler_.configure({static_cast<double>(rt::kSampleRate), static_cast<double>(kStreamRate), ch,
                          static_cast<size_t>(rt::kBlockFrames)});
    const size_t ch_s = static_cast<size_t>(ch);
    input_copy_.assign(static_cast<size_t>(array.mic_count()) * rt::kBlockFrames, 0.0f);
    interleaved_.assign(ch_s * rt::kBlockFrames, 0.0f);
    resampled_.assign(ch_s * resampler_.max_output_frames(), 0.0f);
    pending_.assign(ch_s * (static_cast<size_t>(message_frames_) + resampler_.max_output_frames()), 0.0f);
    pending_frames_ = 0;
    latency_ = rt::kBlockFrames + resampler_lag(ch);
    theta_.store(std::numeric_limits<double>::quiet_NaN());
  }

  void activate() override {
    bf_.reset();
    resampler_.reset();
    pending_frames_ = 0;
  }

  void process(const rt::Block&) override {
    const double theta = theta_.exchange(std::numeric_limits<double>::quiet_NaN());
    if (!std::isnan(theta)) {
      bf_.steer(theta);
      steered_->add();
    }
    const int M = bf_.mics();
    const int N = rt::kBlockFrames;
    const int frames = in_->frames();
    std::array<const float*, beamforming::kMaxMics> ptrs{};
    bool clean = frames == N;
    for (int c = 0; c < M && clean; ++c) {
      for (float v : in_->channel(c)) {
        if (!std::isfinite(v)) {
          clean = false;
          break;
        }
      }
    }
    if (clean) {
      for (int c = 0; c < M; ++c) ptrs[static_cast<size_t>(c)] = in_->channel(c).data();
    } else {
      if (frames < N) short_block_->raise();
      bool bad = false;
      for (int c = 0; c < M; ++c) {
        float* dst = input_copy_.data() + static_cast<size_t>(c) * N;
        auto x = in_->channel(c);
        const int n = std::min(frames, N);
        for (int i = 0; i < n; ++i) {
          const float v = x[static_cast<size_t>(i)];
          bad = bad || !std::isfinite(v);
          dst[i] = std::isfinite(v) ? v : 0.0f;
        }
        std::fill(dst + n, dst + N, 0.0f);
        ptrs[static_cast<size_t>(c)] = dst;
      }
      if (bad) bad_input_->raise();
    }
    auto out = out_->channel(0).first(static_cast<size_t>(N));
    std::span<float> interf;
    if (mix_) interf = interf_->channel(0).first(static_cast<size_t>(N));
    bf_.process({ptrs.data(), static_cast<size_t>(M)}, out, interf);
    out_->set_frames(N);
    if (mix_) interf_->set_frames(N);
    stream(out, interf);
  }

  int64_t latency_samples() const override { return latency_; }

 private:
  void on_theta(float value) {
    const double t = value;
    if (!std::isfinite(t) || std::abs(t) > 360.0) {
      bad_theta_->raise();
      return;
    }
    theta_.store(wrap180(t));
  }

  // soxr keeps the stream aligned (16 kHz sample j is 48 kHz sample 3j) but holds samples back
  // while its filter fills: the lag of its newest output behind its newest input varies from
  // block to block. The largest lag over a steady-state run of a twin converter, in 48 kHz
  // samples, is the resampler's share of the latency.
  static int64_t resampler_lag(int channels) {
    dsp::StreamResampler twin;
    twin.configure({static_cast<double>(rt::kSampleRate), static_cast<double>(kStreamRate), channels,
                    static_cast<size_t>(rt::kBlockFrames)});
    std::vector<float> in(static_cast<size_t>(channels) * rt::kBlockFrames, 0.0f);
    std::vector<float> out(static_cast<size_t>(channels) * twin.max_output_frames());
    int64_t produced = 0, lag = 0;
    for (int b = 1; b <= 48; ++b) {
      produced += static_cast<int64_t>(twin.process(in, out));
      if (b > 8) lag = std::max(lag, static_cast<int64_t>(b) * rt::kBlockFrames - produced * (rt::kSampleRate / kStreamRate));
    }
    return lag;
  }

  // 48 → 16 kHz, then whole messages of message_frames frames.
  void stream(std::span<const float> target, std::span<const float> interf) {
    const size_t ch = mix_ ? 2 : 1;
    std::span<const float> in = target;
    if (mix_) {
      for (size_t i = 0; i < target.size(); ++i) {
        interleaved_[2 * i] = target[i];
        interleaved_[2 * i + 1] = interf[i];
      }
      in = {interleaved_.data(), 2 * target.size()};
    }
    const size_t produced = resampler_.process(in, resampled_);
    std::copy_n(resampled_.begin(), produced * ch, pending_.begin() + static_cast<std::ptrdiff_t>(pending_frames_ * ch));
    pending_frames_ += produced;
    const size_t mf = static_cast<size_t>(message_frames_);
    size_t used = 0;
    while (pending_frames_ - used >= mf) {
      message_.data.assign({pending_.data() + used * ch, mf * ch});
      message_.size = static_cast<uint16_t>(mf * ch);
      message_.header = now().header();
      pub_->publish(message_);
      used += mf;
    }
    if (used > 0) {
      std::copy(pending_.begin() + static_cast<std::ptrdiff_t>(used * ch),
                pending_.begin() + static_cast<std::ptrdiff_t>(pending_frames_ * ch), pending_.begin());
      pending_frames_ -= used;
    }
  }

  beamforming::Method method_;
  bool mix_;
  rt::AudioInput* in_ = nullptr;
  rt::AudioOutput* out_ = nullptr;
  rt::AudioOutput* interf_ = nullptr;
  rt::Publisher<msg::JackAudio>* pub_ = nullptr;
  rt::Warning* bad_theta_ = nullptr;
  rt::Warning* bad_input_ = nullptr;
  rt::Warning* short_block_ = nullptr;
  rt::Counter* steered_ = nullptr;

  double initial_doa_ = 15.0;
  beamforming::PhaseMaskParams phase_;
  beamforming::MvdrParams mvdr_;
  std::string interference_rule_ = "complement";
  int message_frames_ = 1024;

  beamforming::Beamformer bf_;
  dsp::StreamResampler resampler_;
  std::atomic<double> theta_{std::numeric_limits<double>::quiet_NaN()};  // pending steering, NaN = none
  std::vector<float> input_copy_, interleaved_, resampled_, pending_;
  size_t pending_frames_ = 0;
  msg::JackAudio message_;
  int64_t latency_ = rt::kBlockFrames;
};

}  // namespace masa::agents
