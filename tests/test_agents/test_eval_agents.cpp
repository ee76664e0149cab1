// Test agent for `masa eval`: stands in for a whole enhancement set. It publishes channel 0 of
// the input, decimated 3:1 (exact for content below 8 kHz), on /jackaudio_filtered delayed by
// `delay` 48 kHz samples (its declared latency), and a θ on /theta that is `theta` before
// `switch_at` seconds and `theta_after` from then on.
#include <array>
#include <vector>

#include "masa/runtime/registry.hpp"

namespace masa::test {

class EvalEcho : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("test: echoes mic 0 at 16 kHz on /jackaudio_filtered (delayed) and a fixed θ on /theta");
    d.latency_doc("`delay` samples at 48 kHz");
    in_ = &d.audio_input("mics", {rt::kSampleRate, 0, "mics at 48 kHz; channel 0 is used"});
    audio_ = &d.publisher<msg::JackAudio>("/jackaudio_filtered", "mic 0, decimated to 16 kHz, delayed");
    theta_ = &d.publisher<msg::Float32>("/theta", "theta, then theta_after from switch_at on");
    d.param("delay", &delay_, "output delay (multiple of 3)").unit("samples").range(0, 480000);
    d.param("theta", &theta_before_, "published azimuth").unit("deg").range(-180, 180);
    d.param("theta_after", &theta_after_, "azimuth from switch_at on").unit("deg").range(-180, 180);
    d.param("switch_at", &switch_at_, "time of the switch").unit("s").range(0, 1e6);
    d.param("declare_latency", &declare_latency_, "report `delay` as latency (false: a lying agent, for tests of alignment)");
  }
  void configure(const rt::ConfigureContext&) override {
    if (delay_ % 3 != 0) throw rt::ConfigError("test_eval_echo: delay must be a multiple of 3");
    zeros_left_ = delay_ / 3;
    n48_ = 0;
    fill_ = 0;
  }
  int64_t latency_samples() const override { return declare_latency_ ? delay_ : 0; }

  void process(const rt::Block& b) override {
    const auto x = in_->channel(0);
    for (int i = 0; i < in_->frames(); ++i, ++n48_) {
      if (n48_ % 3 != 0) continue;
      // The delay is zeros in front of the decimated stream.
      while (zeros_left_ > 0) {
        push(0.0f, b);
        --zeros_left_;
      }
      push(x[static_cast<size_t>(i)], b);
    }
    msg::Float32 t;
    t.data = static_cast<float>(b.start.seconds() >= switch_at_ ? theta_after_ : theta_before_);
    theta_->publish(t);
  }

 private:
  void push(float v, const rt::Block& b) {
    buf_[static_cast<size_t>(fill_++)] = v;
    if (fill_ == kChunk) {
      msg::JackAudio m;
      m.data.assign(std::span<const float>(buf_.data(), kChunk));
      m.size = kChunk;
      m.header = b.start.header();
      audio_->publish(m);
      fill_ = 0;
    }
  }

  static constexpr int kChunk = 1024;
  rt::AudioInput* in_ = nullptr;
  rt::Publisher<msg::JackAudio>* audio_ = nullptr;
  rt::Publisher<msg::Float32>* theta_ = nullptr;
  int delay_ = 0;
  bool declare_latency_ = true;
  double theta_before_ = 0, theta_after_ = 0, switch_at_ = 1e6;
  int64_t zeros_left_ = 0, n48_ = 0;
  int fill_ = 0;
  std::array<float, kChunk> buf_{};
};

}  // namespace masa::test

MASA_REGISTER_AGENT(masa::test::EvalEcho, "test_eval_echo")
