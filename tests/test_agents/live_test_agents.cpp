// Test agents for the live and DDS runtimes: a DOA/θ source and a sink that counts what it
// receives (the counters show in the host's statistics).
#include <algorithm>
#include <cmath>

#include "live_test_agents.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::test {

// Publishes /theta_est (two DOAs) and /theta every `period` seconds, with known values: the k-th
// message carries doas {k, -45}, confs {3, 1}, theta 0.5·k.
class DoaSource : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("test: publishes known /theta_est and /theta values on a timer");
    doa_ = &d.publisher<msg::DOA>("/theta_est", "doas {k, -45}, confs {3, 1}");
    theta_ = &d.publisher<msg::Float32>("/theta", "0.5 k");
    d.param("period", &period_, "time between messages").unit("s").range(0.001, 10.0);
    timer_ = &d.timer("tick", "publishes one of each", period_, [this](rt::TimePoint now) { tick(now); });
  }
  void configure(const rt::ConfigureContext&) override { timer_->set_period(period_); }

 private:
  void tick(rt::TimePoint now) {
    msg::DOA m;
    m.doas = {static_cast<float>(k_), -45.0f};
    m.confs = {3.0f, 1.0f};
    m.size = 2;
    m.header = now.header();
    doa_->publish(m);
    theta_->publish(msg::Float32{0.5f * static_cast<float>(k_)});
    ++k_;
  }
  rt::Publisher<msg::DOA>* doa_ = nullptr;
  rt::Publisher<msg::Float32>* theta_ = nullptr;
  rt::Timer* timer_ = nullptr;
  double period_ = 0.05;
  int k_ = 0;
};

// Counts /theta_est, /theta and /doafrequencies messages; keeps the last values in counters
// (scaled to integers) so a test can read them from the statistics.
class DoaSink : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("test: counts /theta_est, /theta and /doafrequencies");
    doa_n_ = &d.counter("theta_est_received", "DOA messages received");
    theta_n_ = &d.counter("theta_received", "Float32 messages received");
    freq_n_ = &d.counter("doafrequencies_received", "Frequencies messages received");
    freq_sum_ = &d.counter("doafrequencies_sum_hz", "sum of all received frequencies (Hz, rounded)");
    d.subscribe<msg::DOA>("/theta_est", "counted", [this](const msg::DOA&, const rt::MessageInfo&) { doa_n_->add(); });
    d.subscribe<msg::Float32>("/theta", "counted", [this](const msg::Float32&, const rt::MessageInfo&) { theta_n_->add(); });
    d.subscribe<msg::Frequencies>("/doafrequencies", "counted", [this](const msg::Frequencies& f, const rt::MessageInfo&) {
      freq_n_->add();
      double s = 0;
      for (float w : f.w) s += w;
      freq_sum_->add(static_cast<uint64_t>(std::lround(s)));
    });
  }

 private:
  rt::Counter *doa_n_ = nullptr, *theta_n_ = nullptr, *freq_n_ = nullptr, *freq_sum_ = nullptr;
};

// Copies its input to its output and counts blocks and blocks with sound: lets a live test see
// that JACK audio reaches an agent and comes back out.
class BlockProbe : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override {
    d.doc("test: counts blocks and non-zero input blocks");
    in_ = &d.audio_input("in", {rt::kSampleRate, 0, "any"});
    out_ = &d.audio_output("out", {rt::kSampleRate, 0, "copy of the input"});
    blocks_ = &d.counter("blocks", "process() calls");
    nonzero_ = &d.counter("nonzero_blocks", "blocks whose first channel is not all zero");
  }
  void process(const rt::Block&) override {
    blocks_->add();
    bool nz = false;
    for (float v : in_->channel(0)) nz = nz || v != 0.0f;
    if (nz) nonzero_->add();
    for (int c = 0; c < in_->channels(); ++c) {
      auto x = in_->channel(c);
      std::copy(x.begin(), x.end(), out_->channel(c).begin());
    }
    out_->set_frames(in_->frames());
  }

 private:
  rt::AudioInput* in_ = nullptr;
  rt::AudioOutput* out_ = nullptr;
  rt::Counter *blocks_ = nullptr, *nonzero_ = nullptr;
};

void DoaRecorder::declare(rt::Declaration& d) {
  d.doc("test: records the first DOA of every /theta_est message");
  d.subscribe<msg::DOA>("/theta_est", "recorded", [this](const msg::DOA& m, const rt::MessageInfo&) {
    if (m.doas.empty()) return;
    // The most confident DOA.
    size_t best = 0;
    for (size_t i = 1; i < m.doas.size() && i < m.confs.size(); ++i)
      if (m.confs[i] > m.confs[best]) best = i;
    first_doa.push_back(m.doas[best]);
    stamp.push_back(msg::time_to_sample_clock(m.header.stamp));
  });
}

}  // namespace masa::test

MASA_REGISTER_AGENT(masa::test::DoaRecorder, "test_doa_recorder")
MASA_REGISTER_AGENT(masa::test::DoaSource, "test_doa_source")
MASA_REGISTER_AGENT(masa::test::DoaSink, "test_doa_sink")
MASA_REGISTER_AGENT(masa::test::BlockProbe, "test_block_probe")
