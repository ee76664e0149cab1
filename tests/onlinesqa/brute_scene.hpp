#pragma once
// A plane wave of white noise from one azimuth at the aira3 array (integer arrival delays at
// 48 kHz), and the Brute pair (onlinesqa_brute + doaoptimizer_brute) around it, for the Brute
// tests. The quality model is the test estimator of sqa_harness (SI-SDR = the window's level in
// dB), so the best candidate is the steering whose beam keeps the most energy: the source's.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"
#include "sqa_harness.hpp"

namespace masa::test {

inline std::vector<std::vector<float>> plane_wave_noise(double azimuth_deg, double seconds, unsigned seed = 5) {
  const ArrayGeometry a = rt::load_array("aira3", MASA_SOURCE_DIR);
  const size_t n = static_cast<size_t>(seconds * rt::kSampleRate);
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> s(n + 400);
  for (auto& v : s) v = g(rng);
  std::vector<std::vector<float>> mics(static_cast<size_t>(a.mic_count()), std::vector<float>(n));
  for (int m = 0; m < a.mic_count(); ++m) {
    const auto d = static_cast<long>(std::lround(a.arrival_time(m, azimuth_deg) * rt::kSampleRate));
    for (size_t i = 0; i < n; ++i) mics[static_cast<size_t>(m)][i] = s[static_cast<size_t>(static_cast<long>(i) + 200 - d)];
  }
  return mics;
}

inline std::string brute_pair_yaml(const std::string& model, const std::string& optimizer_params) {
  return "array: aira3\n"
         "agents:\n"
         "  - {name: doaoptimizer_brute, params: {" + optimizer_params + "}}\n"
         "  - {name: onlinesqa_brute, params: {method: phase, min_speech_share: 0.0, model: " + model + "}}\n"
         "audio:\n"
         "  - {from: input, to: onlinesqa_brute.mics}\n"
         "topics:\n"
         "  /masa/brute_request: {latency: 0.0, depth: 100}\n"
         "  /masa/brute_qualities: {latency: 0.0, depth: 100}\n";
}

inline rt::Graph brute_graph(const std::string& yaml) {
  rt::GraphOptions o;
  o.data_dir = MASA_SOURCE_DIR;
  o.input_channels = 3;
  return rt::build_graph(rt::parse_set(yaml, "brute_test.yaml"), o);
}

// /theta values in publication order (preallocated: safe inside an allocation count).
struct ThetaRecorder : rt::OfflineObserver {
  std::vector<float> theta;
  ThetaRecorder() { theta.reserve(4096); }
  void on_published(const rt::TopicQueue& q, const void* m, const rt::TopicQueue::Entry&) override {
    if (q.name() == "/theta" && theta.size() < theta.capacity()) theta.push_back(static_cast<const msg::Float32*>(m)->data);
  }
};

inline uint64_t counter_of(rt::Graph& g, const std::string& agent, const std::string& name) {
  for (const auto& c : g.find_agent(agent)->declaration().counters())
    if (c.name() == name) return c.value();
  return ~uint64_t{0};
}

}  // namespace masa::test
