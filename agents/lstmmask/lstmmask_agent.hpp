#pragma once
// Shared adapter of the lstmmask and lstmmaskmix agents: the streaming STFT-mask enhancer
// (libs/enhancement/lstm_mask.hpp) on the beamformer's 16 kHz output. Audio arrives in /jackaudio
// (mono) or /jackaudiostereo ([target, interference] interleaved) messages of any length; the
// model's state is carried from sample to sample, so there are no blocks and no block edges. The
// enhanced sample of input sample p is published once input sample p + latency has arrived
// (latency = n_fft − 1, 32 ms for the shipped models), in message_frames-sample messages on
// /jackaudio_filtered, each stamped with the sample clock of the input audio it came from.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "masa/enhancement/lstm_mask.hpp"
#include "masa/messages/messages.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class LstmMaskAgentBase : public rt::Agent {
 public:
  static constexpr int kRate = 16000;
  static constexpr int64_t kClockPerSample = msg::kSampleClockRate / kRate;  // 3

  explicit LstmMaskAgentBase(bool mix) : mix_(mix) {
    model_ = mix ? "models/lstmmaskmix-small.safetensors" : "models/lstmmask-small.safetensors";
  }

  void declare(rt::Declaration& d) override {
    d.doc(mix_ ? "Streaming STFT-mask enhancement from the target and interference beams (/jackaudiostereo in), "
                 "enhanced target on /jackaudio_filtered (16 kHz)."
               : "Streaming STFT-mask enhancement: /jackaudio in, enhanced speech on /jackaudio_filtered (16 kHz).");
    d.latency_doc("n_fft − 1 samples of the model (511 samples, 32 ms, for the shipped models); no blocks");
    const char* in_topic = mix_ ? "/jackaudiostereo" : "/jackaudio";
    d.subscribe<msg::JackAudio>(in_topic,
                                mix_ ? "16 kHz [target, interference] interleaved" : "16 kHz mono beamformer output",
                                [this](const msg::JackAudio& m, const rt::MessageInfo&) { on_audio(m); });
    pub_ = &d.publisher<msg::JackAudio>("/jackaudio_filtered",
                                        "16 kHz enhanced speech, message_frames samples; stamp = input sample clock");
    d.param("model", &model_,
            mix_ ? "safetensors weight file of architecture lstmmaskmix; relative paths are under the data directory"
                 : "safetensors weight file of architecture lstmmask; relative paths are under the data directory");
    d.param("dry", &dry_, "share of the (delayed) input mixed into the output: dry·input + (1 − dry)·enhanced")
        .range(0.0, 1.0);
    d.param("message_frames", &message_frames_, "samples per /jackaudio_filtered message").range(16, 4096);
    bad_input_ = &d.warning("bad_input", "non-finite input samples were replaced by zeros");
    odd_stereo_ = &d.warning("odd_stereo", "a /jackaudiostereo message had an odd number of values; dropped");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    const std::filesystem::path path = ctx.resolve(model_);
    const char* arch = mix_ ? enhancement::kArchLstmMaskMix : enhancement::kArchLstmMask;
    const char* name = mix_ ? "lstmmaskmix" : "lstmmask";
    if (!std::filesystem::exists(path)) {
      throw rt::ConfigError(std::string(name) + ": weight file " + path.string() +
                            " (parameter model) does not exist. It needs a safetensors file of architecture '" +
                            arch + "': train one with 'masa-train " + name + "' (docs/training.md), or set model to its path.");
    }
    try {
      const auto st = nn::SafeTensors::load(path);
      const std::string& a = st.meta("architecture");
      if (a != arch) {
        throw rt::ConfigError(path.string() + " (parameter model): architecture '" + a + "', this agent needs '" + arch +
                              "'");
      }
      weights_ = std::make_unique<enhancement::LstmMaskWeights>(enhancement::LstmMaskWeights::load(st));
    } catch (const nn::WeightError& e) {
      throw rt::ConfigError(std::string("parameter model: ") + e.what());
    }
    if (weights_->config.sample_rate != kRate) {
      throw rt::ConfigError(path.string() + " (parameter model): sample_rate " +
                            std::to_string(weights_->config.sample_rate) + ", this agent runs at 16000");
    }
    model_runner_.configure(*weights_, msg::kMaxAudioSamples);
    latency_ = weights_->config.latency();
    in_target_.assign(msg::kMaxAudioSamples, 0.0f);
    in_interf_.assign(msg::kMaxAudioSamples, 0.0f);
    enhanced_.assign(msg::kMaxAudioSamples, 0.0f);
    out_fifo_.assign(static_cast<size_t>(message_frames_ + msg::kMaxAudioSamples), 0.0f);
    stamps_.assign(kStampRing, Stamp{});
    if (ctx.info) {
      ctx.info(std::string(name) + ": " + path.string() + " (n_fft " + std::to_string(weights_->config.n_fft) +
               ", hidden " + std::to_string(weights_->config.hidden) + " × " + std::to_string(weights_->config.layers) +
               "), latency " + std::to_string(latency_) + " samples, dry " + std::to_string(dry_));
    }
    reset();
  }

  void activate() override { reset(); }

  int64_t latency_samples() const override { return static_cast<int64_t>(latency_) * kClockPerSample; }

 private:
  struct Stamp {
    int64_t first_sample = -1;  // stream index (16 kHz) of the message's first sample
    int64_t clock = 0;          // its header stamp on the 48 kHz sample clock
  };
  static constexpr size_t kStampRing = 4096;

  void reset() {
    model_runner_.reset();
    received_ = 0;
    produced_ = 0;
    published_ = 0;
    out_count_ = 0;
    stamp_head_ = 0;
    for (auto& s : stamps_) s = Stamp{};
  }

  void on_audio(const msg::JackAudio& m) {
    const size_t ch = mix_ ? 2 : 1;
    if (m.data.size() % ch != 0) {
      odd_stereo_->raise();
      return;
    }
    const size_t frames = m.data.size() / ch;
    if (frames == 0) return;
    stamps_[stamp_head_ % kStampRing] = Stamp{received_, msg::time_to_sample_clock(m.header.stamp)};
    ++stamp_head_;
    bool bad = false;
    for (size_t i = 0; i < frames; ++i) {
      float t = m.data[i * ch];
      float q = mix_ ? m.data[i * ch + 1] : 0.0f;
      if (!std::isfinite(t) || !std::isfinite(q)) {
        bad = true;
        t = std::isfinite(t) ? t : 0.0f;
        q = std::isfinite(q) ? q : 0.0f;
      }
      in_target_[i] = t;
      in_interf_[i] = q;
    }
    if (bad) bad_input_->raise();
    model_runner_.process(std::span<const float>(in_target_.data(), frames),
                          std::span<const float>(in_interf_.data(), mix_ ? frames : 0),
                          std::span<float>(enhanced_.data(), frames), static_cast<float>(dry_));
    // The model's first `latency` outputs precede the stream: they are not published.
    const int64_t skip = std::clamp<int64_t>(latency_ - received_, 0, static_cast<int64_t>(frames));
    received_ += static_cast<int64_t>(frames);
    const auto keep = static_cast<size_t>(static_cast<int64_t>(frames) - skip);
    std::copy_n(enhanced_.data() + skip, keep, out_fifo_.data() + out_count_);
    out_count_ += keep;
    produced_ += static_cast<int64_t>(keep);
    publish_ready();
  }

  void publish_ready() {
    const auto mf = static_cast<size_t>(message_frames_);
    while (out_count_ >= mf) {
      message_.data.assign(std::span<const float>(out_fifo_.data(), mf));
      message_.size = static_cast<uint16_t>(mf);
      message_.header.stamp = msg::sample_clock_to_time(clock_of(published_));
      pub_->publish(message_);
      published_ += static_cast<int64_t>(mf);
      out_count_ -= mf;
      std::copy(out_fifo_.begin() + static_cast<std::ptrdiff_t>(mf),
                out_fifo_.begin() + static_cast<std::ptrdiff_t>(mf + out_count_), out_fifo_.begin());
    }
  }

  // Sample clock of stream sample p, from the stamp of the input message that carried it.
  int64_t clock_of(int64_t p) const {
    const size_t n = std::min(stamp_head_, kStampRing);
    for (size_t k = 1; k <= n; ++k) {
      const Stamp& s = stamps_[(stamp_head_ - k) % kStampRing];
      if (s.first_sample <= p) return s.clock + (p - s.first_sample) * kClockPerSample;
    }
    const Stamp& oldest = stamps_[(stamp_head_ - n) % kStampRing];
    return oldest.clock + (p - oldest.first_sample) * kClockPerSample;
  }

  bool mix_;
  std::string model_;
  double dry_ = 0.0;
  int message_frames_ = 1024;
  rt::Publisher<msg::JackAudio>* pub_ = nullptr;
  rt::Warning* bad_input_ = nullptr;
  rt::Warning* odd_stereo_ = nullptr;

  std::unique_ptr<enhancement::LstmMaskWeights> weights_;
  enhancement::LstmMask model_runner_;
  int latency_ = 0;
  std::vector<float> in_target_, in_interf_, enhanced_, out_fifo_;
  size_t out_count_ = 0;
  int64_t received_ = 0, produced_ = 0, published_ = 0;
  std::vector<Stamp> stamps_;
  size_t stamp_head_ = 0;
  msg::JackAudio message_;
};

}  // namespace masa::agents
