#pragma once
// Demucs and DemucsMix run as streams: the state of every layer is carried from one call to the
// next (the strided convolutions' unconsumed input, the transposed convolutions' overlap-add
// tails, the skip connections not yet used by the decoder, the LSTM's h and c, the resamplers'
// history), so the output does not depend on how the input is cut into chunks and no block edge
// exists. Chunk size sets latency and cost only. See docs/models.md §5.3.
//
// Normalisation: the offline pass divides each block by its own standard deviation, which a stream
// cannot know. The stream divides each sample by floor + σ(t), σ² an exponential running mean
// of x² (time constant norm_time_s, bias-corrected at the start), and multiplies each output by the
// σ of the input sample it belongs to. With normalize off in the config, the stream equals the
// offline pass over the whole signal (tested), delayed by latency() samples.
#include <cstdint>
#include <span>
#include <vector>

#include "masa/enhancement/demucs.hpp"
#include "masa/enhancement/sinc_resampler.hpp"
#include "masa/nn/layers.hpp"

namespace masa::enhancement {

inline constexpr double kDefaultNormTimeS = 2.0;  // the training segments' length

// Samples from an input sample to the stream's output of it, for a config (mono, causal).
int demucs_stream_latency(const DemucsConfig& c);

namespace detail {
// One encoder/decoder stack as a stream (normalisation excluded).
class StackStream {
 public:
  // max_chunk: the most 16 kHz samples one call brings.
  void configure(const DemucsStack& s, const DemucsConfig& c, int max_chunk);
  void reset();
  // x (n samples, already normalised) → the bottleneck frames this chunk completes (D × frames).
  const float* encode(const DemucsStack& s, const DemucsConfig& c, const float* x, int n, int& frames);
  // Bottleneck frames (D × frames) → the samples they complete, written to out; returns how many.
  int decode(const DemucsStack& s, const DemucsConfig& c, const float* x, int frames, float* out);
  int max_bottleneck_frames() const { return max_top_; }
  // Forgets the skips waiting for the decoder (DemucsMix's interference stack, whose decoder
  // only matters in training, never runs).
  void drop_skips();

 private:
  struct Level {
    nn::Conv1dStream conv;
    nn::ConvTranspose1dStream convt;
    std::vector<float> skip;  // encoder output not yet consumed by the decoder (hi × frames)
    int skip_frames = 0, skip_capacity = 0;
  };
  std::vector<Level> levels_;
  std::vector<Upsample2Stream> up_;
  std::vector<Downsample2Stream> down_;
  nn::Gemm gemm_;
  std::vector<float> a_, b_, c_;  // scratch, each big enough for any level's chunk
  int max_top_ = 0;
};

// Running normaliser and output alignment shared by both streams.
class StreamNormaliser {
 public:
  void configure(const DemucsConfig& c, int max_chunk, int latency, double norm_time_s);
  void reset();
  // in → out scaled by 1/(floor + σ); remembers σ of each sample.
  void normalise(const float* in, int n, float* out);
  // Multiplies the next n produced samples by the σ of their input samples.
  void restore(float* y, int n);

 private:
  bool on_ = true;
  double floor_ = 1e-3, decay_ = 0.0, ema_ = 0.0, weight_ = 0.0;
  std::vector<float> sigma_;  // ring: σ of input sample j at j % size
  int64_t in_ = 0, out_ = 0;
};

// The produced samples wait here until the output, latency samples behind the input.
class StreamDelay {
 public:
  void configure(int latency, int max_chunk);
  void reset();
  void push(const float* y, int n);
  void pop(float* out, int n);  // throws std::logic_error if the latency was too small

 private:
  std::vector<float> fifo_;
  int count_ = 0, latency_ = 0;
};
}  // namespace detail

class DemucsStream {
 public:
  // max_chunk: the most samples one process() call will get. The config must be mono and causal.
  void configure(const DemucsWeights& w, int max_chunk, double norm_time_s = kDefaultNormTimeS);
  void reset();
  int latency() const { return latency_; }
  // in → out (n ≤ max_chunk samples each, any n): out[i] is the enhanced input sample i − latency()
  // of the stream (zeros before its start). dry ∈ [0, 1] mixes the delayed input back in:
  // dry·input + (1 − dry)·enhanced. No allocation.
  void process(std::span<const float> in, std::span<float> out, float dry = 0.0f);

 private:
  const DemucsWeights* w_ = nullptr;
  int max_chunk_ = 0, latency_ = 0;
  detail::StackStream stack_;
  detail::StreamNormaliser norm_;
  detail::StreamDelay delay_, dry_delay_;
  nn::LstmState lstm_;
  std::vector<float> scaled_, lstm_out_, produced_, delayed_;
};

class DemucsMixStream {
 public:
  void configure(const DemucsMixWeights& w, int max_chunk, double norm_time_s = kDefaultNormTimeS);
  void reset();
  int latency() const { return latency_; }
  // target m and interference q → speech, as DemucsStream::process (the noise decoder is not run).
  void process(std::span<const float> target, std::span<const float> interference, std::span<float> speech,
               float dry = 0.0f);

 private:
  const DemucsMixWeights* w_ = nullptr;
  int max_chunk_ = 0, latency_ = 0, bottleneck_ = 0;
  detail::StackStream target_, interf_;
  detail::StreamNormaliser norm_target_, norm_interf_;
  detail::StreamDelay delay_, dry_delay_;
  nn::LstmState lstm_;
  std::vector<float> scaled_t_, scaled_i_, concat_, lstm_out_, split_, produced_, delayed_;
};

}  // namespace masa::enhancement
