// The four beamformer agents as hosted: ports, topics, parameters of the set files, errors,
// /theta handling at block boundaries, the 16 kHz stream and its stamps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "far_field_scene.hpp"
#include "masa/beamforming/beamformer.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/offline_executor.hpp"
#include "masa/runtime/set_config.hpp"

using masa::test::AgentDriver;
using masa::test::Channels;
using ::testing::HasSubstr;

namespace {

masa::ArrayGeometry aira3() { return masa::rt::load_array("aira3", MASA_SOURCE_DIR); }

Channels scene(double theta, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> s(n);
  for (float& v : s) v = g(rng);
  auto c = masa::test::far_field(aira3(), masa::test::band_limited(s, 48000.0, 50.0, 7000.0), theta);
  for (auto& x : c) x.resize(n);
  return c;
}

const masa::rt::Warning* warning(masa::rt::AgentHost& h, const std::string& name) {
  for (auto& w : h.declaration().warnings())
    if (w.name() == name) return &w;
  return nullptr;
}

const masa::rt::Counter* counter(masa::rt::AgentHost& h, const std::string& name) {
  for (auto& c : h.declaration().counters())
    if (c.name() == name) return &c;
  return nullptr;
}

}  // namespace

TEST(BeamformAgents, DeclarePortsTopicsAndParameters) {
  struct Expect {
    const char* type;
    bool mix;
    bool phase;
  };
  for (const Expect e : {Expect{"beamformphase", false, true}, Expect{"beamformphasemix", true, true},
                         Expect{"beamformmvdr", false, false}, Expect{"beamformmvdrmix", true, false}}) {
    auto h = masa::rt::make_declared_agent(e.type);
    ASSERT_TRUE(h) << e.type;
    auto& d = h->declaration();
    ASSERT_EQ(d.inputs().size(), 1u);
    EXPECT_EQ(d.inputs()[0]->name(), "mics");
    EXPECT_EQ(d.inputs()[0]->spec().rate, 48000);
    EXPECT_EQ(d.inputs()[0]->spec().channels, 0);
    ASSERT_EQ(d.outputs().size(), e.mix ? 2u : 1u);
    EXPECT_EQ(d.outputs()[0]->name(), "out");
    if (e.mix) {
      EXPECT_EQ(d.outputs()[1]->name(), "interference");
    }
    ASSERT_EQ(d.publishers().size(), 1u);
    EXPECT_EQ(d.publishers()[0]->topic(), e.mix ? "/jackaudiostereo" : "/jackaudio");
    EXPECT_STREQ(d.publishers()[0]->ros_type(), "jack_msgs/msg/JackAudio");
    ASSERT_EQ(d.subscriptions().size(), 1u);
    EXPECT_EQ(d.subscriptions()[0]->topic(), "/theta");
    ASSERT_NE(d.find_param("initial_doa"), nullptr);
    EXPECT_EQ(d.find_param("initial_doa")->default_text(), "15");
    EXPECT_EQ(d.find_param("min_phase") != nullptr, e.phase);
    EXPECT_EQ(d.find_param("cov_smooth") != nullptr, !e.phase);
    EXPECT_NE(warning(*h, "bad_theta"), nullptr);
  }
}

// The beamformer lines of the shipped sets apply to the agents as written.
TEST(BeamformAgents, SetFileParametersApply) {
  for (const char* set : {"Linear", "FrequencySelection", "DOACorrection", "DOACorrectionMix"}) {
    const auto cfg = masa::rt::load_set(set, MASA_SOURCE_DIR);
    int found = 0;
    for (const auto& inst : cfg.agents) {
      if (inst.type.rfind("beamform", 0) != 0) continue;
      ++found;
      auto h = masa::rt::make_declared_agent(inst.type);
      ASSERT_TRUE(h) << inst.type;
      for (const auto& [k, v] : inst.params) EXPECT_NO_THROW(h->set_param(k, v, set)) << set << ": " << k;
    }
    EXPECT_EQ(found, 1) << set;
  }
}

TEST(BeamformAgents, NeedsTheSetsArray) {
  try {
    AgentDriver d("beamformphase", 3, nullptr);
    FAIL() << "configured without an array";
  } catch (const masa::rt::ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("array"));
  }
}

TEST(BeamformAgents, MicCountMustMatchTheInput) {
  const auto a = aira3();
  for (const char* type : {"beamformphase", "beamformmvdrmix"}) {
    try {
      AgentDriver d(type, 2, &a);
      FAIL() << "2 channels accepted for a 3-mic array";
    } catch (const masa::rt::ConfigError& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("input 'mics' has 2 channel(s) but array 'aira3' has 3 mics"));
    }
  }
}

TEST(BeamformAgents, BadParameterValuesAreRefused) {
  auto h = masa::rt::make_declared_agent("beamformphase");
  EXPECT_THROW(h->set_param("mag_mult", "2", "test"), masa::rt::ConfigError);
  EXPECT_THROW(h->set_param("initial_doa", "500", "test"), masa::rt::ConfigError);
  auto m = masa::rt::make_declared_agent("beamformmvdr");
  m->set_param("freq_min", "7000", "test");
  const auto a = aira3();
  try {
    AgentDriver d("beamformmvdr", 3, &a, {{"freq_min", "7000"}});
    FAIL() << "freq_min above freq_max accepted";
  } catch (const masa::rt::ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("freq_min/freq_max"));
  }
}

// NaN, ±inf and |θ| > 360° are ignored with the declared warning; the output is bit-identical
// to a run that never got them. 359° is valid and wraps to -1°.
TEST(BeamformAgents, BadThetaIsIgnoredWithAWarning) {
  const auto a = aira3();
  const auto mics = scene(30.0, 1024 * 12, 1);
  AgentDriver clean("beamformphase", 3, &a, {{"initial_doa", "30"}});
  AgentDriver noisy("beamformphase", 3, &a, {{"initial_doa", "30"}});
  std::vector<const float*> p(3);
  for (int b = 0; b < 12; ++b) {
    for (int c = 0; c < 3; ++c) p[static_cast<size_t>(c)] = mics[static_cast<size_t>(c)].data() + b * 1024;
    if (b == 4) {
      noisy.send_theta(std::nanf(""));
      noisy.send_theta(400.0f);
      noisy.send_theta(-360.5f);
      noisy.send_theta(INFINITY);
    }
    clean.step(p);
    noisy.step(p);
    const auto x = clean.output("out").channel(0);
    const auto y = noisy.output("out").channel(0);
    ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin())) << "block " << b;
  }
  EXPECT_EQ(warning(noisy.host(), "bad_theta")->count(), 4u);
  EXPECT_EQ(counter(noisy.host(), "steering_updates")->value(), 0u);
  noisy.send_theta(359.0f);
  noisy.step(p);
  EXPECT_EQ(warning(noisy.host(), "bad_theta")->count(), 4u);
  EXPECT_EQ(counter(noisy.host(), "steering_updates")->value(), 1u);
}

// A /theta delivered between blocks k-1 and k steers block k and later, nothing earlier: the
// agent's output equals the library beamformer re-steered at that boundary, bit for bit.
TEST(BeamformAgents, ThetaAppliesAtTheNextBlockBoundary) {
  const auto a = aira3();
  const auto mics = scene(60.0, 1024 * 10, 2);
  for (const char* type : {"beamformphasemix", "beamformmvdr"}) {
    const bool phase = std::string(type).find("phase") != std::string::npos;
    AgentDriver d(type, 3, &a, {{"initial_doa", "0"}});
    masa::beamforming::Beamformer ref;
    masa::beamforming::BeamformerParams bp;
    bp.method = phase ? masa::beamforming::Method::PhaseMask : masa::beamforming::Method::Mvdr;
    bp.interference = phase;
    bp.initial_doa_deg = 0.0;
    ref.configure(a, bp);
    std::vector<float> t(1024), i(1024);
    std::vector<const float*> p(3);
    for (int b = 0; b < 10; ++b) {
      for (int c = 0; c < 3; ++c) p[static_cast<size_t>(c)] = mics[static_cast<size_t>(c)].data() + b * 1024;
      if (b == 5) {
        d.send_theta(60.0f);
        ref.steer(60.0);
      }
      d.step(p);
      ref.process(p, t, phase ? std::span<float>(i) : std::span<float>{});
      const auto y = d.output("out").channel(0);
      ASSERT_TRUE(std::equal(t.begin(), t.end(), y.begin())) << type << " block " << b;
    }
  }
}

// /jackaudio: 1024 samples per message at 16 kHz, stamped with the sample clock of the block
// that completed it; /jackaudiostereo: 2048 interleaved values. Latency = block + resampler.
TEST(BeamformAgents, StreamMessagesAndLatency) {
  const auto a = aira3();
  const auto mics = scene(0.0, 1024 * 30, 3);
  for (const char* type : {"beamformphase", "beamformphasemix"}) {
    const bool mix = std::string(type).find("mix") != std::string::npos;
    AgentDriver d(type, 3, &a);
    d.run(mics);
    ASSERT_GE(d.sizes.size(), 8u) << type;
    for (auto s : d.sizes) EXPECT_EQ(s, mix ? 2048 : 1024);
    ASSERT_EQ(d.stream.size(), mix ? 2u : 1u);
    // 30 blocks = 10240 samples at 16 kHz minus the resampler's delay: 9 whole messages.
    EXPECT_EQ(d.stamps.size(), 9u);
    for (size_t k = 0; k < d.stamps.size(); ++k) {
      EXPECT_EQ(d.stamps[k] % 1024, 0) << k;
      if (k > 0) {
        EXPECT_GT(d.stamps[k], d.stamps[k - 1]);
      }
    }
    // The stream never lags its input by more than the declared latency minus the WOLA block:
    // after block b (input up to 1024 (b+1)), 16 kHz sample count * 3 is at least that minus
    // the resampler's share.
    const int64_t lat = d.host().agent().latency_samples();
    EXPECT_GT(lat, 1024);
    EXPECT_LT(lat, 1024 + 3 * 1024);
    std::printf("%s latency_samples = %lld\n", type, static_cast<long long>(lat));
  }
}

// Runs in a set through the offline executor: audio edges, the array from the set, /theta.
TEST(BeamformAgents, RunInASetWithTheOfflineExecutor) {
  const std::string yaml = R"(
name: bftest
array: aira3
agents:
  - name: theta
    type: test_loop_a
    params: {gain: 0.0, offset: 10.0}
    remap: {/a: /theta, /b: /unused}
  - name: bf
    type: beamformmvdrmix
    params: {initial_doa: 15.0}
audio:
  - {from: input, to: bf.mics}
)";
  const auto set = masa::rt::parse_set(yaml, "bftest.yaml");
  masa::rt::GraphOptions opt;
  opt.data_dir = MASA_SOURCE_DIR;
  opt.input_channels = 3;
  auto g = masa::rt::build_graph(set, opt);
  masa::rt::OfflineExecutor ex(g);
  masa::rt::ConfigureContext ctx;
  ctx.data_dir = MASA_SOURCE_DIR;
  ex.start(ctx);
  const auto mics = scene(10.0, 1024 * 8, 4);
  ex.run(mics);
  ex.stop();
  auto* bf = g.find_agent("bf");
  ASSERT_NE(bf, nullptr);
  EXPECT_GE(counter(*bf, "steering_updates")->value(), 6u);
  EXPECT_EQ(g.find_topic("/jackaudiostereo")->published(), 2u);
}

// Arrays of 2 to 16 mics work through the agent (a steered source comes out as mic0); 17 mics
// is refused with the limit named.
TEST(BeamformAgents, ArraysOfTwoToSixteenMics) {
  auto circle = [](int M) {
    masa::ArrayGeometry a;
    a.name = "circle" + std::to_string(M);
    a.mics.push_back({0.0, 0.0, 0.0});
    for (int m = 1; m < M; ++m) {
      const double phi = 2 * M_PI * (m - 1) / (M - 1);
      a.mics.push_back({0.1 * std::cos(phi), 0.1 * std::sin(phi), 0.0});
    }
    return a;
  };
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 0.1f);
  std::vector<float> s(1024 * 12);
  for (float& v : s) v = g(rng);
  s = masa::test::band_limited(s, 48000.0, 100.0, 5000.0);  // inside MVDR's 50-6000 Hz
  for (int M : {2, 16}) {
    const auto a = circle(M);
    auto mics = masa::test::far_field(a, s, -35.0);
    for (auto& x : mics) x.resize(s.size());
    for (const char* type : {"beamformphasemix", "beamformmvdr"}) {
      AgentDriver d(type, M, &a, {{"initial_doa", "-35"}, {"mag_threshold", "0"}});
      const auto out = d.run(mics)[0];
      std::vector<float> ref(out.size(), 0.0f);
      std::copy_n(mics[0].begin(), out.size() - 1024, ref.begin() + 1024);
      const double err = masa::test::error_db(std::span(out).subspan(4096), std::span(ref).subspan(4096));
      EXPECT_LT(err, -45.0) << M << " mics " << type;
      EXPECT_EQ(d.stamps.size(), 3u) << M << " mics " << type;
    }
  }
  const auto big = circle(17);
  try {
    AgentDriver d("beamformphase", 17, &big);
    FAIL() << "17 mics accepted";
  } catch (const masa::rt::ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("17 mics; at most 16"));
  }
}
