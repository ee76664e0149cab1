#pragma once
// Drives a demucs / demucsmix agent directly through its declaration: parameters, configure,
// message delivery, and a sink that keeps what it publishes (preallocated, so it allocates
// nothing while the allocation test counts).
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "masa/enhancement/demucs.hpp"
#include "masa/messages/messages.hpp"
#include "masa/nn/safetensors.hpp"
#include "masa/runtime/registry.hpp"

namespace masa::test {

struct Sink : rt::MessageSink {
  std::vector<msg::JackAudio> got;
  size_t count = 0;
  explicit Sink(size_t capacity) { got.resize(capacity); }
  void publish(int, const void* m) override {
    if (count < got.size()) got[count] = *static_cast<const msg::JackAudio*>(m);
    ++count;
  }
};

inline std::filesystem::path scratch_dir() {
  auto d = std::filesystem::temp_directory_path() / ("masa_demucs_agent_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

inline enhancement::DemucsConfig small_config() {
  enhancement::DemucsConfig c;
  c.hidden = 8;
  c.depth = 4;
  c.resample = 1;
  return c;
}

// Writes random weights of `arch` to DIR/name and returns the path.
inline std::filesystem::path write_model(const std::string& arch, const std::string& name,
                                         enhancement::DemucsConfig c = small_config()) {
  auto meta = c.to_metadata();
  meta["architecture"] = arch;
  const auto p = scratch_dir() / name;
  nn::write_safetensors(p, enhancement::demucs_random_state(c, arch, 99), meta);
  return p;
}

class Harness {
 public:
  Harness(const std::string& type, size_t sink_capacity) : sink(sink_capacity) {
    agent = rt::AgentRegistry::instance().create(type);
    agent->declare(decl);
    for (auto& p : decl.publishers()) p->bind(&sink, 0, p->topic());
  }
  void set(const std::string& name, const std::string& value) {
    auto err = decl.find_param(name)->set_from_text(value);
    if (err) throw std::runtime_error(*err);
  }
  void configure() {
    rt::ConfigureContext ctx;
    ctx.instance_name = "enh";
    ctx.data_dir = scratch_dir();
    agent->configure(ctx);
    agent->activate();
  }
  void deliver(const msg::JackAudio& m) { decl.subscriptions().at(0)->deliver(&m, info); }
  const rt::Warning* warning(const std::string& name) const {
    for (const auto& w : decl.warnings())
      if (w.name() == name) return &w;
    return nullptr;
  }

  std::unique_ptr<rt::Agent> agent;
  rt::Declaration decl;
  Sink sink;
  rt::MessageInfo info;
};

// A /jackaudio message of n samples stamped with the sample clock `clock`.
inline msg::JackAudio audio_message(const float* x, size_t n, int64_t clock) {
  msg::JackAudio m;
  m.data.assign(std::span<const float>(x, n));
  m.size = static_cast<uint16_t>(n);
  m.header.stamp = msg::sample_clock_to_time(clock);
  return m;
}

inline std::vector<float> test_signal(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.05f);
  std::vector<float> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = 0.3f * std::sin(0.01f * static_cast<float>(i)) + g(rng);
  return x;
}

}  // namespace masa::test
