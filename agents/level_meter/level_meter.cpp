// level_meter: RMS and peak of every input channel over a fixed interval, on /masa/levels.
// A quality-of-life agent: it shows that audio arrives and how loud it is.
#include <algorithm>
#include <cmath>

#include "masa/runtime/registry.hpp"

namespace masa::agents {

class LevelMeter : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("RMS and peak level of each input channel, published every interval on /masa/levels.");
    in_ = &d.audio_input("in", {rt::kSampleRate, 0, "any number of channels at 48 kHz (up to 16)"});
    pub_ = &d.publisher<msg::Levels>("/masa/levels", "RMS and peak per channel in dBFS");
    d.param("interval", &interval_s_, "time between two level messages").unit("s").range(0.01, 60.0);
    timer_ = &d.timer("publish", "publishes the levels measured since the last message", interval_s_,
                      [this](rt::TimePoint now) { publish(now); });
    clipped_ = &d.counter("clipped_samples", "samples with |x| >= 1");
  }

  void configure(const rt::ConfigureContext&) override {
    if (in_->channels() > static_cast<int>(msg::kMaxLevelChannels)) {
      throw rt::ConfigError("input has " + std::to_string(in_->channels()) + " channels; at most " +
                            std::to_string(msg::kMaxLevelChannels) + " are supported");
    }
    timer_->set_period(interval_s_);
    reset();
  }

  void process(const rt::Block&) override {
    for (int c = 0; c < in_->channels(); ++c) {
      auto x = in_->channel(c);
      double sum = 0.0;
      float peak = peak_[static_cast<size_t>(c)];
      for (float v : x) {
        sum += static_cast<double>(v) * v;
        peak = std::max(peak, std::abs(v));
        if (std::abs(v) >= 1.0f) clipped_->add();
      }
      sum_sq_[static_cast<size_t>(c)] += sum;
      peak_[static_cast<size_t>(c)] = peak;
    }
    frames_ += in_->frames();
  }

 private:
  static float to_db(double linear) { return static_cast<float>(20.0 * std::log10(std::max(linear, 1e-10))); }

  void publish(rt::TimePoint now) {
    msg::Levels m;
    m.header = now.header();
    for (int c = 0; c < in_->channels(); ++c) {
      const double rms = frames_ > 0 ? std::sqrt(sum_sq_[static_cast<size_t>(c)] / static_cast<double>(frames_)) : 0.0;
      m.rms_db.push_back(to_db(rms));
      m.peak_db.push_back(to_db(peak_[static_cast<size_t>(c)]));
    }
    pub_->publish(m);
    reset();
  }

  void reset() {
    sum_sq_.fill(0.0);
    peak_.fill(0.0f);
    frames_ = 0;
  }

  rt::AudioInput* in_ = nullptr;
  rt::Publisher<msg::Levels>* pub_ = nullptr;
  rt::Timer* timer_ = nullptr;
  rt::Counter* clipped_ = nullptr;
  double interval_s_ = 0.5;
  std::array<double, msg::kMaxLevelChannels> sum_sq_{};
  std::array<float, msg::kMaxLevelChannels> peak_{};
  int64_t frames_ = 0;
};

}  // namespace masa::agents

MASA_REGISTER_AGENT(masa::agents::LevelMeter, "level_meter")
