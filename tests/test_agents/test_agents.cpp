#include "test_agents.hpp"

#include <algorithm>
#include <cmath>

namespace masa::test {

void Passthrough::declare(rt::Declaration& d) {
  d.doc("test: copies input to output");
  in = &d.audio_input("in", {rt::kSampleRate, 0, "anything at 48 kHz"});
  out = &d.audio_output("out", {rt::kSampleRate, 0, "the same"});
}

void Passthrough::process(const rt::Block&) {
  for (int c = 0; c < in->channels(); ++c) std::copy_n(in->channel(c).data(), in->frames(), out->channel(c).data());
  out->set_frames(in->frames());
}

void Tone::declare(rt::Declaration& d) {
  d.doc("test: sine source");
  out = &d.audio_output("out", {rt::kSampleRate, 1, "sine"});
  d.param("frequency", &frequency, "tone frequency").unit("Hz").range(1, 20000);
}

void Tone::process(const rt::Block& b) {
  auto x = out->channel(0);
  for (int i = 0; i < b.frames; ++i, ++n) x[static_cast<size_t>(i)] = static_cast<float>(amplitude * std::sin(2 * M_PI * frequency * static_cast<double>(n) / rt::kSampleRate));
  out->set_frames(b.frames);
}

void Sink16k::declare(rt::Declaration& d) {
  d.doc("test: records 16 kHz audio");
  in = &d.audio_input("in", {16000, 1, "mono 16 kHz"});
}

void Sink16k::process(const rt::Block&) {
  auto x = in->channel(0);
  received.insert(received.end(), x.begin(), x.end());
}

void LoopA::declare(rt::Declaration& d) {
  d.doc("test: feedback loop, side A");
  pub = &d.publisher<msg::Float32>("/a", "x = gain * b + offset");
  d.subscribe<msg::Float32>("/b", "the other side's value", [this](const msg::Float32& m, const rt::MessageInfo& info) {
    last_b = m.data;
    received_at.push_back(info.delivered.sample);
  });
  d.param("gain", &gain, "loop gain").range(-10, 10);
  d.param("offset", &offset, "constant input").range(-10, 10);
}

void LoopA::process(const rt::Block&) {
  msg::Float32 m;
  m.data = static_cast<float>(gain * last_b + offset);
  published.push_back(m.data);
  pub->publish(m);
}

void LoopB::declare(rt::Declaration& d) {
  d.doc("test: feedback loop, side B");
  pub = &d.publisher<msg::Float32>("/b", "echo of /a");
  d.subscribe<msg::Float32>("/a", "side A's value", [this](const msg::Float32& m, const rt::MessageInfo&) { pub->publish(m); });
}

void TimerProbe::declare(rt::Declaration& d) {
  d.doc("test: records timer firings");
  d.param("period", &period, "timer period").unit("s").range(0.001, 100);
  timer = &d.timer("tick", "records now()", period, [this](rt::TimePoint t) { fired.push_back(t.sample); });
}

void TimerProbe::configure(const rt::ConfigureContext&) { timer->set_period(period); }

}  // namespace masa::test

MASA_REGISTER_AGENT(masa::test::Passthrough, "test_passthrough")
MASA_REGISTER_AGENT(masa::test::Tone, "test_tone")
MASA_REGISTER_AGENT(masa::test::Sink16k, "test_sink16k")
MASA_REGISTER_AGENT(masa::test::LoopA, "test_loop_a")
MASA_REGISTER_AGENT(masa::test::LoopB, "test_loop_b")
MASA_REGISTER_AGENT(masa::test::TimerProbe, "test_timer")
