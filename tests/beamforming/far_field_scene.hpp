#pragma once
// Test signals and measurements for the beamformers, until libs/sim and libs/metrics land:
// anechoic far-field scenes with exact fractional delays, speech (asterisk prompts through
// ffmpeg) or speech-like synthetic talkers, SI-SDR, and a host that drives one agent
// directly (ports, clock, /theta delivery, published messages).
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/runtime/graph.hpp"

namespace masa::test {

using Channels = std::vector<std::vector<float>>;

// The signal as it arrives at every mic of `array` from a far-field source at azimuth_deg
// (elevation 0): mic m gets source(t − arrival_time(m)), delayed in the frequency domain (exact
// for a band-limited signal). `pad` zero samples are added at both ends first so nothing wraps.
Channels far_field(const ArrayGeometry& array, std::span<const float> source, double azimuth_deg, double rate = 48000.0,
                   int pad = 512);

// x with every frequency outside [f_lo, f_hi] removed (FFT brick wall over the whole signal).
std::vector<float> band_limited(std::span<const float> x, double rate, double f_lo, double f_hi);

// The sum of several multichannel signals of equal shape.
Channels mix(std::span<const Channels> parts);

// Decodes asterisk prompts (16 kHz G.722) with ffmpeg, concatenates them with `gap_s` of
// silence, resamples to 48 kHz and scales to `rms`. Throws when the voice or a prompt is missing.
std::vector<float> asterisk_speech(const std::string& language, const std::vector<std::string>& prompts, double rms,
                                   double gap_s = 0.15);

// A speech-like talker at 48 kHz: harmonics of a gliding f0 under three formant peaks,
// syllable-rate amplitude modulation with pauses. Deterministic for a seed.
std::vector<float> synthetic_talker(double seconds, double f0, uint32_t seed, double rms);

// Scale-invariant SDR in dB of estimate against reference (same length, same alignment).
double si_sdr_db(std::span<const float> estimate, std::span<const float> reference);
// 10 log10(|a − b|² / |b|²).
double error_db(std::span<const float> a, std::span<const float> b);
double rms(std::span<const float> x);

// One agent hosted by hand: ports allocated, a sample clock, published messages kept.
class AgentDriver : public rt::Clock, public rt::MessageSink {
 public:
  AgentDriver(const std::string& type, int input_channels, const ArrayGeometry* array,
              const std::vector<std::pair<std::string, std::string>>& params = {});
  rt::AgentHost& host() { return *host_; }
  rt::TimePoint now() const override { return {block_ * 1024}; }
  void publish(int topic_index, const void* message) override;
  // Delivers θ on /theta as the executor would between blocks.
  void send_theta(float theta_deg);
  // One block; input holds input_channels planar channels of 1024 samples.
  void step(std::span<const float* const> input);
  // Runs whole signals; returns the 48 kHz outputs, per output port.
  std::vector<std::vector<float>> run(const Channels& input);
  const rt::AudioOutput& output(const std::string& name);
  // The 16 kHz stream as de-interleaved channels, and the messages' stamps.
  Channels stream;
  std::vector<int64_t> stamps;
  std::vector<uint16_t> sizes;
  int64_t blocks() const { return block_; }

 private:
  std::unique_ptr<rt::AgentHost> host_;
  int64_t block_ = 0;
};

}  // namespace masa::test
