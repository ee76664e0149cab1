// Acceptance runs of the beamformer agents on anechoic far-field scenes (see
// docs/results/beamform.md): identity, two talkers with a steering-error sweep, mix sum-back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "far_field_scene.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/metrics/si_sdr.hpp"
#include "masa/runtime/array_config.hpp"

using masa::test::AgentDriver;
using masa::test::Channels;

namespace {

masa::ArrayGeometry aira3() { return masa::rt::load_array("aira3", MASA_SOURCE_DIR); }

Channels trimmed(Channels c, size_t n) {
  for (auto& x : c) x.resize(n);
  return c;
}

// x delayed by one block and converted to 16 kHz by the same streaming converter the agents
// use, in the same 1024-sample steps: the reference the 16 kHz stream is compared with.
std::vector<float> stream_reference(const std::vector<float>& x) {
  masa::dsp::StreamResampler r;
  r.configure({48000.0, 16000.0, 1, 1024});
  std::vector<float> d(x.size() + 1024, 0.0f);
  std::copy(x.begin(), x.end(), d.begin() + 1024);
  std::vector<float> out(r.max_output_frames()), y;
  for (size_t b = 0; b + 1024 <= x.size(); b += 1024) {
    const size_t n = r.process({d.data() + b, 1024}, out);
    y.insert(y.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return y;
}

struct Talkers {
  std::vector<float> target, interferer;
  std::string what;
};

// Real speech (en female target, it male interferer; setup.sh installs both), or the
// synthetic speech-like talkers.
Talkers talkers(bool speech) {
  Talkers t;
  if (speech) {
    t.target = masa::test::asterisk_speech("en", {"agent-loginok", "call-forwarding", "auth-thankyou", "conf-adminmenu"}, 0.05);
    t.interferer = masa::test::asterisk_speech("it", {"call-waiting", "calling", "cancelled", "conf-adminmenu", "agent-newlocation"}, 0.05);
    t.what = "asterisk speech (en target, it interferer)";
  }
  if (t.target.empty() || t.interferer.empty()) {
    t.target = masa::test::synthetic_talker(6.0, 210.0, 1, 0.05);
    t.interferer = masa::test::synthetic_talker(6.0, 115.0, 2, 0.05);
    t.what = "synthetic talkers (f0 210 / 115 Hz)";
  }
  const size_t n = std::min<size_t>({t.target.size(), t.interferer.size(), 48000 * 6});
  t.target.resize(n / 1024 * 1024);
  t.interferer.resize(n / 1024 * 1024);
  return t;
}

double si_sdr_16k(const std::vector<float>& est, const std::vector<float>& ref, size_t skip) {
  const size_t n = std::min(est.size(), ref.size());
  // libs/metrics' SI-SDR (mean removed); the local helper of far_field_scene agrees to 0.01 dB.
  const double m = masa::metrics::si_sdr(std::span(ref).subspan(skip, n - skip), std::span(est).subspan(skip, n - skip));
  EXPECT_NEAR(m, masa::test::si_sdr_db(std::span(est).subspan(skip, n - skip), std::span(ref).subspan(skip, n - skip)), 0.01);
  return m;
}

}  // namespace

// A single source with the beam steered at it: the 48 kHz output is mic0 delayed by 1024
// samples. Defaults of the set files (min_phase 20°, mag_mult 0.1, mag_threshold 1e-4).
TEST(BeamformAcceptance, Identity) {
  const auto a = aira3();
  for (bool speech : {true, false}) {
    const auto t = talkers(speech);
    for (double theta : {0.0, 30.0, -90.0, 180.0}) {
      const auto mics = trimmed(masa::test::far_field(a, t.target, theta), t.target.size());
      for (const char* type : {"beamformphase", "beamformmvdr"}) {
        for (const char* thr : {"0.0001", "0"}) {
          AgentDriver d(type, 3, &a, {{"initial_doa", std::to_string(theta)}, {"mag_threshold", thr}});
          const auto out = d.run(mics)[0];
          std::vector<float> ref(out.size(), 0.0f);
          std::copy_n(mics[0].begin(), out.size() - 1024, ref.begin() + 1024);
          const double err = masa::test::error_db(std::span(out).subspan(2048), std::span(ref).subspan(2048));
          std::printf("IDENTITY %s | %s | theta %g | mag_threshold %s | error %.1f dB\n", t.what.c_str(), type, theta, thr, err);
          // Phase: -60 dB once quiet bins are not gated (the set files' mag_threshold 1e-4 cuts
          // every bin below about -74 dBFS to mag_mult by design: about -35 dB on speech at
          // -26 dBFS). MVDR: gates everything outside 50-6000 Hz to 1 %, so speech with energy
          // above 6 kHz cannot pass through whole (the band-limited identity is a unit test).
          if (std::string(type) == "beamformphase") {
            EXPECT_LT(err, std::string(thr) == "0" ? -60.0 : -30.0) << t.what << " theta " << theta << " thr " << thr;
          } else {
            EXPECT_LT(err, -20.0) << t.what << " theta " << theta << " thr " << thr;
          }
        }
      }
    }
  }
}

// Two talkers, target 0°, interferer 90°, equal level at mic0. SI-SDR of the 16 kHz stream
// against the target's mic0 signal through the same delay and converter, versus the raw mic0
// mixture through that same path; steering error swept 0..30° both ways.
TEST(BeamformAcceptance, TwoTalkersAndSteeringError) {
  const auto a = aira3();
  for (bool speech : {true, false}) {
    const auto t = talkers(speech);
    const size_t n = t.target.size();
    const Channels parts[2] = {trimmed(masa::test::far_field(a, t.target, 0.0), n),
                               trimmed(masa::test::far_field(a, t.interferer, 90.0), n)};
    const auto mics = masa::test::mix(parts);
    const auto ref = stream_reference(parts[0][0]);
    const auto raw = stream_reference(mics[0]);
    const size_t skip = 16000 / 4;  // the first 0.25 s: MVDR's covariance is still empty
    const double base = si_sdr_16k(raw, ref, skip);
    std::printf("TALKERS %s | raw mic0 SI-SDR %.2f dB\n", t.what.c_str(), base);
    // The last entry is not a default: MVDR with 100x the diagonal loading, to show how
    // loading trades peak gain for tolerance to steering error (not asserted).
    struct Variant {
      const char* type;
      const char* loading;
    };
    for (const Variant v : {Variant{"beamformphase", nullptr}, Variant{"beamformmvdr", nullptr}, Variant{"beamformmvdr", "0.1"}}) {
      const std::string label = std::string(v.type) + (v.loading ? std::string(" diag_loading ") + v.loading : "");
      for (int sign : {+1, -1}) {
        double prev = 1e9;
        for (int err = 0; err <= 30; err += 5) {
          const double steer = sign * err;
          std::vector<std::pair<std::string, std::string>> params = {{"initial_doa", std::to_string(steer)}};
          if (v.loading) params.emplace_back("diag_loading", v.loading);
          AgentDriver d(v.type, 3, &a, params);
          d.run(mics);
          const double s = si_sdr_16k(d.stream[0], ref, skip);
          const double gain = s - base;
          std::printf("CURVE %s | %s | steering %+g | SI-SDR %.2f dB | gain %.2f dB\n", t.what.c_str(), label.c_str(), steer, s, gain);
          if (v.loading == nullptr) {
            if (err == 0) {
              EXPECT_GE(gain, 6.0) << label << " " << t.what;
            }
            EXPECT_LE(gain, prev + 0.5) << label << " steering " << steer << " " << t.what;
          }
          prev = gain;
        }
      }
    }
  }
}

// Mix variants: target + interference = mic0 delayed, at 48 kHz and on the 16 kHz stream.
TEST(BeamformAcceptance, MixSumsBackToTheReference) {
  const auto a = aira3();
  const auto t = talkers(true);
  const size_t n = t.target.size();
  const Channels parts[2] = {trimmed(masa::test::far_field(a, t.target, 0.0), n),
                             trimmed(masa::test::far_field(a, t.interferer, 90.0), n)};
  const auto mics = masa::test::mix(parts);
  const auto raw16 = stream_reference(mics[0]);
  for (const char* type : {"beamformphasemix", "beamformmvdrmix"}) {
    AgentDriver d(type, 3, &a, {{"initial_doa", "0"}});
    const auto outs = d.run(mics);
    std::vector<float> sum(outs[0].size()), ref(outs[0].size(), 0.0f);
    for (size_t i = 0; i < sum.size(); ++i) sum[i] = outs[0][i] + outs[1][i];
    std::copy_n(mics[0].begin(), sum.size() - 1024, ref.begin() + 1024);
    const double e48 = masa::test::error_db(sum, ref);
    ASSERT_EQ(d.stream.size(), 2u);
    std::vector<float> sum16(d.stream[0].size());
    for (size_t i = 0; i < sum16.size(); ++i) sum16[i] = d.stream[0][i] + d.stream[1][i];
    const double e16 = masa::test::error_db(sum16, std::span(raw16).first(sum16.size()));
    std::printf("SUMBACK %s | %s | 48 kHz %.1f dB | 16 kHz %.1f dB\n", t.what.c_str(), type, e48, e16);
    EXPECT_LT(e48, -40.0) << type;
    EXPECT_LT(e16, -40.0) << type;
  }
}
