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
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "../enhanced_stream/enhanced_stream.hpp"
#include "masa/enhancement/lstm_mask.hpp"
#include "masa/messages/messages.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class LstmMaskAgentBase : public rt::Agent {
 public:
  static constexpr int kRate = EnhancedStream::kRate;
  static constexpr int64_t kClockPerSample = EnhancedStream::kClockPerSample;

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
    out_.configure(message_frames_, msg::kMaxAudioSamples);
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
  void reset() {
    model_runner_.reset();
    out_.reset();
  }

  void on_audio(const msg::JackAudio& m) {
    const size_t ch = mix_ ? 2 : 1;
    if (m.data.size() % ch != 0) {
      odd_stereo_->raise();
      return;
    }
    const size_t frames = m.data.size() / ch;
    if (frames == 0) return;
    const int64_t before = out_.received();
    out_.note_input(m.header.stamp, frames);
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
    // The model's first `latency` outputs precede the stream: they are not published. Every
    // sample pushed is final, so whole messages go out as soon as they are complete.
    const int64_t skip = std::clamp<int64_t>(latency_ - before, 0, static_cast<int64_t>(frames));
    out_.push(std::span<const float>(enhanced_.data() + skip, frames - static_cast<size_t>(skip)));
    out_.publish_ready(*pub_, std::numeric_limits<int64_t>::max());
  }

  bool mix_;
  std::string model_;
  // Measured on the 24 held-out scenes (docs/results/models.md): at 0.2 neither shipped model
  // lowers the mean STOI of any scene kind; at 0 the mono one does with a speech interferer.
  double dry_ = 0.2;
  int message_frames_ = 1024;
  rt::Publisher<msg::JackAudio>* pub_ = nullptr;
  rt::Warning* bad_input_ = nullptr;
  rt::Warning* odd_stereo_ = nullptr;

  std::unique_ptr<enhancement::LstmMaskWeights> weights_;
  enhancement::LstmMask model_runner_;
  int latency_ = 0;
  std::vector<float> in_target_, in_interf_, enhanced_;
  EnhancedStream out_;
};

}  // namespace masa::agents
