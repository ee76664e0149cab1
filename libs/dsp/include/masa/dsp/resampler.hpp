#pragma once
// Sample-rate conversion through libsoxr (high quality, linear phase).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace masa::dsp {

struct ResamplerParams {
  double input_rate = 48000.0;
  double output_rate = 16000.0;
  int channels = 1;
  size_t max_input_frames = 1024;  // largest block process() will be given
};

// Streaming converter: configure() allocates, process() does not.
class StreamResampler {
 public:
  StreamResampler() = default;
  ~StreamResampler();
  StreamResampler(const StreamResampler&) = delete;
  StreamResampler& operator=(const StreamResampler&) = delete;
  StreamResampler(StreamResampler&& other) noexcept;
  StreamResampler& operator=(StreamResampler&& other) noexcept;

  void configure(const ResamplerParams& params);
  void reset();
  // Converts interleaved input frames; writes at most out.size()/channels frames and returns
  // how many it wrote. out must hold max_output_frames() frames.
  size_t process(std::span<const float> in, std::span<float> out);
  // After the last input: writes what the filter still holds (at most out.size()/channels
  // frames; call until it returns 0). Allocation-free as process().
  size_t flush(std::span<float> out);
  size_t max_output_frames() const { return max_output_frames_; }
  // Group delay of the filter in output samples (what a consumer must skip to align).
  double delay_output_frames() const;
  const ResamplerParams& params() const { return params_; }

 private:
  void* soxr_ = nullptr;  // soxr_t
  ResamplerParams params_;
  size_t max_output_frames_ = 0;
  int64_t input_total_ = 0;
  int64_t output_total_ = 0;
  std::vector<float> held_;  // input frames soxr did not take yet (interleaved)
  size_t held_frames_ = 0;
};

// Whole-signal conversion of one channel, with the filter delay removed and the length
// scaled exactly (round(n * out/in)).
std::vector<float> resample(std::span<const float> in, double input_rate, double output_rate);

}  // namespace masa::dsp
