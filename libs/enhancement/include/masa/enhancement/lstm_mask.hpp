#pragma once
// LstmMask: a small streaming STFT-mask enhancer, our second architecture beside Demucs. A frame
// of n_fft samples (sqrt-Hann window, hop n_fft/2) is taken every hop; its log power spectrum,
// less a running mean of the frame's mean log power (so the model sees the spectrum's shape, not
// the input level), goes through Linear → ReLU → LSTM (unidirectional, state carried) → Linear →
// max_gain·sigmoid, giving a gain in [0, max_gain] per bin that multiplies the target spectrum
// (above 1 where the beamformer's phase mask took too much: it attenuates rejected bins by its
// mag_mult, 0.1 in the shipped sets, so max_gain 10 can undo a rejection); overlap-add of
// the inverse transforms gives the output. With a gain of 1 the output is the input delayed by
// latency() = n_fft − 1 samples (sqrt-Hann² at half overlap sums to one; a sample is final once
// the frame after the one that first holds it is complete), so there are no block edges and
// streaming in any chunking equals the whole-signal pass.
//
// The Mix variant (inputs = 2) also reads the beamformer's interference estimate: its log
// spectrum (normalised by the target's running mean, so their level difference stays visible)
// is concatenated to the target's. With gains = 1 the gain applies to the target beam only; with
// gains = 2 the model gives a second gain per bin for the interference estimate and the output is
// g_t·T + g_i·I. With the phase-mask beamformer's complement rule T + I is mic 0's spectrum, so
// such a model can give back what the phase test took from the target (its reverberation, bins
// where noise spoilt the test) as well as take away what the beam let through.
//
// Weights (LstmMaskWeights) are immutable and shareable; an LstmMask holds one stream's state:
// configure() allocates, reset() restarts the stream, process() allocates nothing.
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "masa/dsp/real_fft.hpp"
#include "masa/nn/layers.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::enhancement {

inline constexpr const char* kArchLstmMask = "lstmmask";
inline constexpr const char* kArchLstmMaskMix = "lstmmaskmix";

struct LstmMaskConfig {
  int n_fft = 512;  // frame (samples); hop = n_fft / 2
  int hidden = 192;
  int layers = 2;
  int inputs = 1;  // 1: target beam; 2: target and interference beams (lstmmaskmix)
  int gains = 1;   // 1: a gain on the target; 2 (inputs = 2 only): gains on target and interference
  int sample_rate = 16000;
  double mean_time_s = 1.0;  // time constant of the running mean of the log power
  double max_gain = 10.0;          // gains lie in [0, max_gain]
  double initial_gain = 0.95;      // gain of every bin at initialisation (the output bias)

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
  int hop() const { return n_fft / 2; }
  int bins() const { return n_fft / 2 + 1; }
  int latency() const { return n_fft - 1; }
  // Per-frame factor of the running mean: exp(−hop / (rate · mean_time_s)).
  double mean_decay() const;
  const char* arch() const { return inputs == 2 ? kArchLstmMaskMix : kArchLstmMask; }
  // The output bias that gives initial_gain: logit(initial_gain / max_gain).
  double initial_bias() const;

  std::map<std::string, std::string> to_metadata() const;
  // Throws nn::WeightError naming the missing or bad key.
  static LstmMaskConfig from_metadata(const nn::SafeTensors& st);
};

// Tensor names (PyTorch's): input.weight/bias (hidden × inputs·bins), lstm.weight_ih_l{k}…,
// output.weight/bias (gains·bins × hidden; the target's gains first).
struct LstmMaskWeights {
  LstmMaskConfig config;
  nn::Linear input;
  nn::Lstm lstm;
  nn::Linear output;
  // Reads the hyper-parameters from the metadata (architecture lstmmask or lstmmaskmix) and
  // checks every tensor's name and shape.
  static LstmMaskWeights load(const nn::SafeTensors& st);
};

// Deterministic PyTorch-style initialisation (uniform ±1/√fan_in), the output bias set to
// initial_bias(): for tests and as the trainer's starting point.
std::map<std::string, nn::Tensor> lstm_mask_random_state(const LstmMaskConfig& c, uint64_t seed);

// The log-power features of one frame's spectrum (the trainer computes the same): log(|X|² + floor).
inline constexpr float kLstmMaskLogFloor = 1e-10f;

class LstmMask {
 public:
  LstmMask();
  ~LstmMask();
  LstmMask(LstmMask&&) noexcept;
  LstmMask& operator=(LstmMask&&) noexcept;
  // max_chunk: the most samples one process() call will get.
  void configure(const LstmMaskWeights& w, int max_chunk);
  void reset();
  // target (and, for inputs = 2, interference) → out, n samples each (n ≤ max_chunk, any n):
  // out[i] is the enhanced input sample i − latency() of the stream (zeros before the stream's
  // start). dry ∈ [0, 1] mixes the delayed target beam back in: gain' = dry + (1 − dry)·gain
  // (with gains = 2 the interference's gain becomes (1 − dry)·gain).
  void process(std::span<const float> target, std::span<const float> interference, std::span<float> out,
               float dry = 0.0f);
  const LstmMaskConfig& config() const;

 private:
  void run_frame(float dry);
  const LstmMaskWeights* w_ = nullptr;
  std::unique_ptr<dsp::RealFft> fft_;
  nn::Gemm gemm_;
  nn::LstmState lstm_;
  std::vector<float> window_, frame_t_, frame_i_, features_, hidden_in_, hidden_out_, gains_, ola_, ready_;
  std::vector<std::complex<float>> spec_t_, spec_i_;
  int fill_ = 0;          // samples of the current hop gathered
  int ready_count_ = 0;   // output samples waiting in ready_
  int ready_pos_ = 0;
  double mean_ = 0.0;
  double decay_ = 0.0;  // config().mean_decay(), computed once in configure()
  bool started_ = false;
  int64_t frames_ = 0;
};

}  // namespace masa::enhancement
