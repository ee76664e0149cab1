#pragma once
// Causal (and non-causal) Demucs speech enhancement after facebookresearch/denoiser, and MASA's
// DemucsMix (two encoders, one LSTM over the concatenated bottlenecks, speech and noise decoders).
// See docs/models.md §4 and §5. Weights are immutable (DemucsWeights / DemucsMixWeights, shareable);
// a Demucs / DemucsMix object holds one stream's buffers, sized by configure() for a maximum
// block length; process() then runs the offline forward pass on one block without allocating.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "masa/nn/layers.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::enhancement {

struct DemucsConfig {
  int chin = 1;
  int chout = 1;
  int hidden = 48;      // H: channels of the first level
  int depth = 5;        // L: encoder (= decoder) levels
  int kernel_size = 8;  // K
  int stride = 4;       // S
  int resample = 4;     // R: 1, 2 or 4
  double growth = 2.0;
  int max_hidden = 10000;
  bool causal = true;     // false: bidirectional LSTM + Linear
  bool normalize = true;  // divide by floor + std, multiply the output by std
  bool glu = true;        // 1×1 convs output 2C channels + GLU (else C + ReLU)
  double rescale = 0.1;   // initial weight rescaling (only used by demucs_random_state)
  double floor = 1e-3;
  int sample_rate = 16000;
  int lstm_layers = 2;  // the denoiser's BLSTM has 2; DemucsMix's lstm_depth

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
  std::vector<int> channels() const;  // h_i, i = 0..depth−1 (allocates: not for process())
  int bottleneck() const { return channels().back(); }  // D
  // Smallest length ≥ length that the strided convs consume exactly (docs/models.md §4.4).
  int valid_length(int length) const;
  int total_stride() const;  // S^L / R

  // Metadata of our safetensors files (all values are strings) and back. from_metadata throws
  // nn::WeightError naming the missing or bad key.
  std::map<std::string, std::string> to_metadata() const;
  static DemucsConfig from_metadata(const nn::SafeTensors& st);
};

inline constexpr const char* kArchDemucs = "demucs";
inline constexpr const char* kArchDemucsMix = "demucsmix";

// One encoder + decoder stack with the denoiser's key layout under `enc` / `dec` prefixes.
struct DemucsStack {
  struct Encoder {
    nn::Conv1d conv, conv1x1;
  };
  struct Decoder {
    nn::Conv1d conv1x1;
    nn::ConvTranspose1d convt;
    bool relu = true;
  };
  std::vector<Encoder> encoder;  // level i
  std::vector<Decoder> decoder;  // level i (the file's decoder.{L−1−i})
  static DemucsStack load(const nn::SafeTensors& st, const DemucsConfig& c, const std::string& enc,
                          const std::string& dec);
};

struct DemucsBottleneck {
  nn::Lstm lstm;
  bool has_linear = false;  // non-causal: Linear(2D → D) after the BiLSTM
  nn::Linear linear;
  static DemucsBottleneck load(const nn::SafeTensors& st, const DemucsConfig& c, const std::string& prefix, int dim);
};

struct DemucsWeights {
  DemucsConfig config;
  DemucsStack stack;
  DemucsBottleneck lstm;
  // Reads the hyper-parameters from the metadata (architecture must be "demucs") and checks every
  // tensor's name and shape.
  static DemucsWeights load(const nn::SafeTensors& st);
  static DemucsWeights load(const nn::SafeTensors& st, const DemucsConfig& config);
};

struct DemucsMixWeights {
  DemucsConfig config;
  DemucsStack target, interference;  // encoder/decoder, encoder_int/decoder_int
  DemucsBottleneck lstm;             // lstm_can: width 2D
  static DemucsMixWeights load(const nn::SafeTensors& st);
  static DemucsMixWeights load(const nn::SafeTensors& st, const DemucsConfig& config);
};

// The state_dict keys and shapes of a Demucs (arch "demucs") or DemucsMix ("demucsmix") with
// PyTorch's default initialisation followed by the denoiser's rescaling; deterministic in seed.
std::map<std::string, nn::Tensor> demucs_random_state(const DemucsConfig& c, const std::string& arch, uint64_t seed);
// Expected shape of every tensor, for checks and the converter.
std::map<std::string, std::vector<int64_t>> demucs_expected_shapes(const DemucsConfig& c, const std::string& arch);

namespace detail {
// Buffers and the per-stack forward pass shared by Demucs and DemucsMix.
class StackRunner {
 public:
  void configure(const DemucsStack& s, const DemucsConfig& c, int max_length, nn::Gemm& gemm);
  // Normalises (if configured) and pads `in` (chin × length frames), upsamples, encodes; returns
  // the bottleneck (D × frames) and sets its frame count. std_ is the normaliser.
  const float* encode(const DemucsStack& s, const DemucsConfig& c, const float* in, int length, int& frames,
                      const nn::Gemm& gemm);
  // Decodes x (D × frames) with this stack's skips into out (chout × length), std restored.
  void decode(const DemucsStack& s, const DemucsConfig& c, const float* x, int frames, float* out,
              const nn::Gemm& gemm);

 private:
  int length_ = 0, padded_ = 0;
  double std_ = 1.0;
  std::vector<float> input_, up_a_, up_b_;
  std::vector<std::vector<float>> skips_;
  std::vector<int> skip_frames_;
  std::vector<float> tmp_a_, tmp_b_, tmp_c_;
};
}  // namespace detail

class Demucs {
 public:
  // max_length: the longest block process() will see (samples per channel).
  void configure(const DemucsWeights& w, int max_length);
  // in: chin × n interleaved, out: chout × n, n ≤ max_length. Offline pass over this block alone
  // (no state carried between calls, as MASA's agent runs it). No allocation.
  void process(std::span<const float> in, std::span<float> out);
  const DemucsWeights& weights() const { return *w_; }

 private:
  const DemucsWeights* w_ = nullptr;
  int max_length_ = 0;
  nn::Gemm gemm_;
  nn::LstmState lstm_;
  detail::StackRunner stack_;
  std::vector<float> lstm_out_, linear_out_;
};

class DemucsMix {
 public:
  void configure(const DemucsMixWeights& w, int max_length);
  // target m and interference q (mono, n samples each) → speech, and noise unless `noise` is
  // empty (then the noise decoder is skipped: it only matters for training).
  void process(std::span<const float> target, std::span<const float> interference, std::span<float> speech,
               std::span<float> noise);

 private:
  const DemucsMixWeights* w_ = nullptr;
  int max_length_ = 0;
  int bottleneck_ = 0;  // D, kept so process() need not rebuild the channel list
  nn::Gemm gemm_;
  nn::LstmState lstm_;
  detail::StackRunner target_, interf_;
  std::vector<float> concat_, lstm_out_, linear_out_, split_a_, split_b_;
};

}  // namespace masa::enhancement
