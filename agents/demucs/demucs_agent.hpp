#pragma once
// Shared adapter of the demucs and demucsmix agents (docs/models.md §5.2). 16 kHz audio arrives in
// /jackaudio messages (mono) or /jackaudiostereo ([target, interference] interleaved); it is cut
// into blocks of input_length seconds, and each full block is enhanced right inside the message
// callback (the offline executor is single-threaded, and the model allocates nothing):
//  - streaming (default): the model runs as a stream (DemucsStream), its state carried from block
//    to block, so no block edge exists and input_length sets latency and cost only; output is
//    the input delayed by one block plus the model's own latency;
//  - streaming false: one independent offline pass per block, as the reference runs it (the
//    paper's t_i sweep); output is the input delayed by exactly one block.
// Output goes out on /jackaudio_filtered in message_frames-sample messages, each stamped with the
// sample clock of the input audio it came from.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "../enhanced_stream/enhanced_stream.hpp"
#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/demucs_stream.hpp"
#include "masa/messages/messages.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class DemucsAgentBase : public rt::Agent {
 public:
  static constexpr int kRate = EnhancedStream::kRate;
  static constexpr int64_t kClockPerSample = EnhancedStream::kClockPerSample;

  explicit DemucsAgentBase(bool mix) : mix_(mix) {}

  void declare(rt::Declaration& d) override {
    d.doc(mix_ ? "DemucsMix speech enhancement: target and interference estimates from /jackaudiostereo in, "
                 "enhanced target on /jackaudio_filtered (16 kHz)."
               : "Causal Demucs speech enhancement: /jackaudio in, enhanced speech on /jackaudio_filtered (16 kHz).");
    d.latency_doc("streaming: one input block (input_length s) plus the model's look-ahead (595 samples, 37 ms, for "
                  "demucs-small); streaming false: exactly one block");
    const char* in_topic = mix_ ? "/jackaudiostereo" : "/jackaudio";
    d.subscribe<msg::JackAudio>(in_topic,
                                mix_ ? "16 kHz [target, interference] interleaved" : "16 kHz mono beamformer output",
                                [this](const msg::JackAudio& m, const rt::MessageInfo&) { on_audio(m); });
    pub_ = &d.publisher<msg::JackAudio>("/jackaudio_filtered",
                                        "16 kHz enhanced speech, message_frames samples; stamp = input sample clock");
    d.param("input_length", &input_length_, "length of the block the model enhances at once (t_i)")
        .unit("s")
        .range(0.064, 1.024);
    d.param("model", &model_,
            mix_ ? "safetensors weight file of a DemucsMix (architecture demucsmix); relative paths are under the "
                   "data directory"
                 : "safetensors weight file of a Demucs (architecture demucs); relative paths are under the data "
                   "directory");
    d.param("streaming", &streaming_,
            "carry the model's state across blocks (no block edges; input_length sets latency only); false: "
            "each block is an independent offline pass, as the reference runs it");
    d.param("norm_time", &norm_time_, "streaming: time constant of the running level the model input is divided by")
        .unit("s")
        .range(0.1, 60.0);
    d.param("dry", &dry_, "share of the (delayed) input mixed into the output: dry·input + (1 − dry)·enhanced")
        .range(0.0, 1.0);
    d.param("message_frames", &message_frames_, "samples per /jackaudio_filtered message").range(16, 4096);
    bad_input_ = &d.warning("bad_input", "non-finite input samples were replaced by zeros");
    odd_stereo_ = &d.warning("odd_stereo", "a /jackaudiostereo message had an odd number of values; dropped");
    blocks_ = &d.counter("blocks", "blocks enhanced");
  }

  void configure(const rt::ConfigureContext& ctx) override {
    const std::filesystem::path path = ctx.resolve(model_);
    const char* arch = mix_ ? enhancement::kArchDemucsMix : enhancement::kArchDemucs;
    if (!std::filesystem::exists(path)) {
      throw rt::ConfigError(
          std::string(mix_ ? "demucsmix" : "demucs") + ": weight file " + path.string() +
          " (parameter model) does not exist. It needs a safetensors file of architecture '" + arch +
          "' at 16 kHz: train one (masa-train, the training issue) or convert an official denoiser checkpoint with "
          "'masa convert-demucs dns48.th " + model_ + "' (see docs/models.md), or set model to its path.");
    }
    try {
      const auto st = nn::SafeTensors::load(path);
      const std::string& a = st.meta("architecture");
      if (a != arch) {
        throw rt::ConfigError(path.string() + " (parameter model): architecture '" + a + "', this agent needs '" +
                              arch + "'");
      }
      if (mix_) {
        mix_weights_ = std::make_unique<enhancement::DemucsMixWeights>(enhancement::DemucsMixWeights::load(st));
      } else {
        weights_ = std::make_unique<enhancement::DemucsWeights>(enhancement::DemucsWeights::load(st));
      }
    } catch (const nn::WeightError& e) {
      throw rt::ConfigError(std::string("parameter model: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw rt::ConfigError(path.string() + " (parameter model): " + e.what());
    }
    const auto& cfg = mix_ ? mix_weights_->config : weights_->config;
    if (cfg.sample_rate != kRate) {
      throw rt::ConfigError(path.string() + " (parameter model): sample_rate " + std::to_string(cfg.sample_rate) +
                            ", this agent runs at 16000");
    }
    if (!mix_ && (cfg.chin != 1 || cfg.chout != 1)) {
      throw rt::ConfigError(path.string() + " (parameter model): the agent needs a mono model (chin = chout = 1)");
    }
    block_ = static_cast<int>(std::lround(input_length_ * kRate));
    try {
      if (streaming_ && mix_) {
        mix_stream_.configure(*mix_weights_, block_, norm_time_);
      } else if (streaming_) {
        stream_.configure(*weights_, block_, norm_time_);
      } else if (mix_) {
        mix_model_.configure(*mix_weights_, block_);
      } else {
        model_runner_.configure(*weights_, block_);
      }
    } catch (const std::invalid_argument& e) {
      throw rt::ConfigError(path.string() + " (parameter model, streaming true): " + e.what() +
                            "; set streaming: false to run it in independent blocks");
    }
    stream_latency_ = !streaming_ ? 0 : (mix_ ? mix_stream_.latency() : stream_.latency());
    in_target_.assign(static_cast<size_t>(block_), 0.0f);
    in_interf_.assign(static_cast<size_t>(block_), 0.0f);
    enhanced_.assign(static_cast<size_t>(block_), 0.0f);
    // Output FIFO: what waits for its due time (under one block and one message) plus whatever
    // blocks one input message completes (a message holds at most kMaxAudioSamples frames).
    out_.configure(message_frames_, static_cast<size_t>(2 * block_ + msg::kMaxAudioSamples));
    if (ctx.info) {
      ctx.info(std::string(mix_ ? "demucsmix" : "demucs") + ": " + path.string() + " (H=" + std::to_string(cfg.hidden) +
               ", depth " + std::to_string(cfg.depth) + ", resample " + std::to_string(cfg.resample) + "), blocks of " +
               std::to_string(block_) + " samples" +
               (streaming_ ? ", streaming (model latency " + std::to_string(stream_latency_) + " samples)"
                           : ", independent blocks"));
    }
    reset();
  }

  void activate() override { reset(); }

  int64_t latency_samples() const override {
    return static_cast<int64_t>(block_ + stream_latency_) * kClockPerSample;
  }

 private:
  void reset() {
    filled_ = 0;
    blocks_done_ = 0;
    running_var_ = 0.0;
    fed_ = 0;
    out_.reset();
    if (streaming_ && mix_) mix_stream_.reset();
    if (streaming_ && !mix_) stream_.reset();
  }

  void on_audio(const msg::JackAudio& m) {
    const size_t values = m.data.size();
    const size_t ch = mix_ ? 2 : 1;
    if (values % ch != 0) {
      odd_stereo_->raise();
      return;
    }
    const size_t frames = values / ch;
    if (frames == 0) return;
    out_.note_input(m.header.stamp, frames);
    const float* d = m.data.data();
    bool bad = false;
    for (size_t i = 0; i < frames; ++i) {
      float t = d[i * ch];
      float q = mix_ ? d[i * ch + 1] : 0.0f;
      if (!std::isfinite(t) || !std::isfinite(q)) {
        bad = true;
        t = std::isfinite(t) ? t : 0.0f;
        q = std::isfinite(q) ? q : 0.0f;
      }
      in_target_[static_cast<size_t>(filled_)] = t;
      in_interf_[static_cast<size_t>(filled_)] = q;
      ++filled_;
      if (filled_ == block_) enhance_block();
    }
    if (bad) bad_input_->raise();
    // Blocks: output sample j is due once input sample j + block has arrived (one block of delay).
    // Streaming: every sample pushed is final.
    out_.publish_ready(*pub_, streaming_ ? std::numeric_limits<int64_t>::max() : out_.received() - block_);
  }

  void enhance_block() {
    if (streaming_) {
      stream_block();
    } else {
      enhance_independent_block();
    }
    filled_ = 0;
    blocks_->add();
  }

  // The stream normalises by its own running level; its first `latency` outputs precede the
  // stream's start and are not published.
  void stream_block() {
    const auto dry = static_cast<float>(dry_);
    if (mix_) {
      mix_stream_.process(in_target_, in_interf_, enhanced_, dry);
    } else {
      stream_.process(in_target_, enhanced_, dry);
    }
    const int64_t skip = std::clamp<int64_t>(stream_latency_ - fed_, 0, block_);
    fed_ += block_;
    out_.push(std::span<const float>(enhanced_.data() + skip, static_cast<size_t>(block_ - skip)));
  }

  // The reference's outer normalisation: a running mean over blocks of the block power
  // (var ← v/n + (1 − 1/n)·var) divides the target block by floor + √var; the output is
  // multiplied back by the same factor. The model then applies its own per-block std.
  void enhance_independent_block() {
    double v = 0.0;
    for (float x : in_target_) v += static_cast<double>(x) * x;
    v /= block_;
    ++blocks_done_;
    const double n = static_cast<double>(blocks_done_);
    running_var_ = v / n + (1.0 - 1.0 / n) * running_var_;
    const float scale = static_cast<float>(kFloor + std::sqrt(running_var_));
    for (auto& x : in_target_) x /= scale;
    if (mix_) {
      mix_model_.process(in_target_, in_interf_, enhanced_, {});
    } else {
      model_runner_.process(in_target_, enhanced_);
    }
    const auto dry = static_cast<float>(dry_);
    for (int i = 0; i < block_; ++i) {
      const auto k = static_cast<size_t>(i);
      enhanced_[k] = (dry * in_target_[k] + (1.0f - dry) * enhanced_[k]) * scale;
    }
    out_.push(enhanced_);
  }

  static constexpr double kFloor = 1e-3;

  bool mix_;
  double input_length_ = 0.512;
  bool streaming_ = true;
  double norm_time_ = enhancement::kDefaultNormTimeS;
  double dry_ = 0.0;
  std::string model_ = "models/demucs-small.safetensors";
  int message_frames_ = 1024;
  rt::Publisher<msg::JackAudio>* pub_ = nullptr;
  rt::Warning* bad_input_ = nullptr;
  rt::Warning* odd_stereo_ = nullptr;
  rt::Counter* blocks_ = nullptr;

  std::unique_ptr<enhancement::DemucsWeights> weights_;
  std::unique_ptr<enhancement::DemucsMixWeights> mix_weights_;
  enhancement::Demucs model_runner_;
  enhancement::DemucsMix mix_model_;
  enhancement::DemucsStream stream_;
  enhancement::DemucsMixStream mix_stream_;
  int stream_latency_ = 0;
  int64_t fed_ = 0;  // samples given to the stream

  int block_ = 8192;
  std::vector<float> in_target_, in_interf_, enhanced_;
  int filled_ = 0;
  int64_t blocks_done_ = 0;
  double running_var_ = 0.0;
  EnhancedStream out_;

 protected:
  void set_default_model(std::string m) { model_ = std::move(m); }
};

}  // namespace masa::agents
