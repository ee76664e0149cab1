// jack_read: the JACK→DDS end of the bridge (reference: rosjack READ mode, rosjack_read). The
// first mic, resampled to 16 kHz by the host, goes out on /jackaudio in messages of 1024 samples
// (docs/decisions.md D7), stamped with the 48 kHz sample clock of their first sample (D6).
#include "masa/runtime/registry.hpp"

namespace masa::agents {

class JackRead : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("Sends one mic as 16 kHz JackAudio messages of 1024 samples on /jackaudio (the DDS side of the bridge).");
    in_ = &d.audio_input("in", {16000, 1, "the signal at 16 kHz (the host resamples the 48 kHz mic)"});
    pub_ = &d.publisher<msg::JackAudio>("/jackaudio", "16 kHz mono, 1024 samples per message");
    d.param("chunk", &chunk_, "samples per message").range(16, static_cast<double>(msg::kMaxAudioSamples));
  }

  void configure(const rt::ConfigureContext&) override {
    pending_.data.clear();
    samples_ = 0;
  }

  void process(const rt::Block&) override {
    for (float v : in_->channel(0)) {
      if (pending_.data.empty()) first_ = samples_;
      pending_.data.push_back(v);
      ++samples_;
      if (static_cast<int>(pending_.data.size()) == chunk_) {
        pending_.size = static_cast<uint16_t>(chunk_);
        // 16 kHz sample n is 48 kHz sample 3n.
        pending_.header = rt::TimePoint{first_ * 3}.header();
        pub_->publish(pending_);
        pending_.data.clear();
      }
    }
  }

 private:
  rt::AudioInput* in_ = nullptr;
  rt::Publisher<msg::JackAudio>* pub_ = nullptr;
  int chunk_ = 1024;
  msg::JackAudio pending_;
  int64_t samples_ = 0, first_ = 0;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::JackRead, "jack_read")
