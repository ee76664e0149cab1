// jack_write: the DDS→JACK end of the bridge (reference: rosjack WRITE mode). JackAudio
// messages (16 kHz by default, mono or interleaved) are upsampled to 48 kHz as they arrive and
// go through a jitter buffer (about 1 s by default, start-up fill target, underrun/overrun
// counters; docs/decisions.md D5) to the 48 kHz output, which the host exposes as a JACK port.
#include <algorithm>
#include <cmath>

#include "masa/dsp/resampler.hpp"
#include "masa/stream_buffers/jitter_buffer.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class JackWrite : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("Plays 16 kHz JackAudio messages on a 48 kHz output through a jitter buffer (the JACK side of the bridge).");
    d.latency_doc("the jitter buffer's fill target plus the 16→48 kHz filter delay");
    out_ = &d.audio_output("output", {rt::kSampleRate, 1, "the received audio at 48 kHz"});
    d.subscribe<msg::JackAudio>("/jackaudio_filtered", "audio to play",
                                [this](const msg::JackAudio& m, const rt::MessageInfo&) { on_audio(m); });
    d.param("rate", &rate_, "sample rate of the messages").unit("Hz").range(8000, 48000);
    d.param("channels", &channels_, "interleaved channels in a message (2 for /jackaudiostereo)").range(1, 2);
    d.param("channel", &channel_, "which interleaved channel to play").range(0, 1);
    d.param("buffer", &buffer_s_, "jitter buffer capacity").unit("s").range(0.01, 10.0);
    d.param("target", &target_s_, "fill reached before output (re)starts; 0 = half the capacity").unit("s").range(0.0, 10.0);
    underruns_ = &d.counter("underruns", "output periods that found the buffer empty (silence inserted, refill)");
    overruns_ = &d.counter("overruns", "pushes that found the buffer full (oldest audio dropped)");
    dropped_ = &d.counter("dropped_samples", "48 kHz samples dropped by overruns");
    silence_ = &d.counter("silence_samples", "48 kHz samples of silence inserted (start-up and underruns)");
    received_ = &d.counter("messages", "JackAudio messages received");
    bad_ = &d.warning("bad_message", "a JackAudio message had an odd length for its channel count; it was skipped");
  }

  void configure(const rt::ConfigureContext&) override {
    if (channel_ >= channels_) throw rt::ConfigError("channel " + std::to_string(channel_) + " does not exist with channels = " + std::to_string(channels_));
    const double target = target_s_ > 0 ? target_s_ : buffer_s_ / 2;
    if (target > buffer_s_) throw rt::ConfigError("target (" + std::to_string(target) + " s) exceeds buffer (" + std::to_string(buffer_s_) + " s)");
    jb_.configure({static_cast<size_t>(std::lround(buffer_s_ * rt::kSampleRate)), static_cast<size_t>(std::lround(target * rt::kSampleRate))});
    const size_t max_in = msg::kMaxAudioSamples;
    if (rate_ != rt::kSampleRate) {
      up_.configure({rate_, static_cast<double>(rt::kSampleRate), 1, max_in});
      up_out_.resize(up_.max_output_frames());
    }
    mono_.resize(max_in);
  }

  int64_t latency_samples() const override {
    return static_cast<int64_t>(jb_.params().target) + (rate_ != rt::kSampleRate ? std::lround(up_.delay_output_frames()) : 0);
  }

  void process(const rt::Block& b) override {
    jb_.pull(out_->channel(0).subspan(0, static_cast<size_t>(b.frames)));
    out_->set_frames(b.frames);
    sync_counters();
  }

 private:
  void on_audio(const msg::JackAudio& m) {
    received_->add();
    const size_t n = m.data.size();
    const auto ch = static_cast<size_t>(channels_);
    if (n % ch != 0) {
      bad_->raise();
      return;
    }
    const size_t frames = n / ch;
    for (size_t i = 0; i < frames; ++i) mono_[i] = m.data[i * ch + static_cast<size_t>(channel_)];
    if (rate_ == rt::kSampleRate) {
      jb_.push({mono_.data(), frames});
    } else {
      const size_t got = up_.process({mono_.data(), frames}, up_out_);
      jb_.push({up_out_.data(), got});
    }
  }

  void sync_counters() {
    // Counters only go up: add what the buffer counted since the last period.
    auto bump = [](rt::Counter* c, uint64_t v) {
      if (v > c->value()) c->add(v - c->value());
    };
    bump(underruns_, jb_.underruns());
    bump(overruns_, jb_.overruns());
    bump(dropped_, jb_.dropped_samples());
    bump(silence_, jb_.silence_samples());
  }

  rt::AudioOutput* out_ = nullptr;
  double rate_ = 16000.0;
  int channels_ = 1, channel_ = 0;
  double buffer_s_ = 1.0, target_s_ = 0.0;
  buffers::JitterBuffer jb_;
  dsp::StreamResampler up_;
  std::vector<float> up_out_, mono_;
  rt::Counter *underruns_ = nullptr, *overruns_ = nullptr, *dropped_ = nullptr, *silence_ = nullptr, *received_ = nullptr;
  rt::Warning* bad_ = nullptr;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::JackWrite, "jack_write")
