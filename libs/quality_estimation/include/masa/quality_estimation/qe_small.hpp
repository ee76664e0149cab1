#pragma once
// QE-S, the small non-intrusive quality estimator (docs/quality_estimation.md §1):
// 16 kHz speech window → level normalisation → log-mel (64 bands) → Conv1d(64→96, k5) → Conv1d(96→96,
// k5, stride 2) → bidirectional GRU (2×64) → one attention pooling per metric → one MLP head per
// metric → STOI and SI-SDR. Weights (QeSmallWeights, immutable, shareable) are separate from one
// stream's buffers (QeSmall). The libtorch twin in training/qe_torch uses the same filterbank and
// tensor names, and a parity test pins the two together.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "masa/nn/layers.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::quality {

inline constexpr const char* kArchQeSmall = "qe-s";
inline constexpr int kQeSampleRate = 16000;
inline constexpr int kQeFft = 512;
inline constexpr int kQeBins = kQeFft / 2 + 1;  // 257
inline constexpr int kQeWindow = 400;           // Hann, periodic, centred in the FFT frame
inline constexpr int kQeHop = 160;
inline constexpr int kQeMels = 64;
inline constexpr int kQeConvChannels = 96;
inline constexpr int kQeKernel = 5;
inline constexpr int kQeGruHidden = 64;  // per direction
inline constexpr int kQeAttention = 64;
inline constexpr int kQeHeadHidden = 64;
// Shortest input: one full analysis window (and reflect padding needs more than n_fft/2 samples).
inline constexpr int kQeMinSamples = kQeWindow;
inline constexpr double kQeLogFloor = 1e-6;

// Frames of the log-mel for `samples` input samples (torch.stft with center=true): 1 + samples/hop.
inline int qe_mel_frames(int samples) { return 1 + samples / kQeHop; }

struct QualityEstimate {
  double stoi = 0;       // in (0, 1)
  double si_sdr_db = 0;  // dB
};

// The 64 × 257 mel filterbank (row-major: band b, FFT bin k at [b·257 + k]) with torchaudio's
// melscale_fbanks(n_freqs=257, f_min=0, f_max=8000, n_mels=64, sample_rate=16000, norm=None,
// mel_scale="htk") semantics: HTK mel scale, triangles on bin frequencies k·8000/256, peak 1,
// no area normalisation. The engine and the libtorch twin both build their filters from this.
std::vector<float> qe_mel_filterbank();

// Every tensor of a QE-S file with its shape (torch state_dict names).
std::map<std::string, std::vector<int64_t>> qe_small_expected_shapes();

// Random weights shaped like a freshly constructed torch model (Conv1d/Linear: U(±1/√fan_in) for
// weight and bias; GRU: U(±1/√hidden)); feature_mean 0, feature_std 1. Deterministic in seed.
std::map<std::string, nn::Tensor> qe_small_random_state(uint64_t seed);

// Metadata a QE-S file carries (architecture, sample_rate, n_fft, win, hop, n_mels).
std::map<std::string, std::string> qe_small_metadata();

struct QeSmallWeights {
  std::vector<float> feature_mean, feature_std;  // per mel band
  nn::Conv1d conv1, conv2;
  nn::Gru gru_forward, gru_reverse;
  nn::AttentionPooling att_stoi, att_sisdr;
  nn::Linear head_stoi_hidden, head_stoi_out, head_sisdr_hidden, head_sisdr_out;

  // Checks metadata architecture == "qe-s" and sample_rate == "16000", then every tensor's name
  // and shape; nn::WeightError names the file and the tensor or key. feature_std must be > 0.
  static QeSmallWeights load(const nn::SafeTensors& st);
  static QeSmallWeights load(const std::filesystem::path& path);
};

// One stream's buffers and FFT plan. Not thread-safe (one object per thread); configure() plans
// FFTW, which is itself not thread-safe, so configure objects from one thread at a time.
class QeSmall {
 public:
  QeSmall();
  ~QeSmall();
  QeSmall(const QeSmall&) = delete;
  QeSmall& operator=(const QeSmall&) = delete;

  // Allocates every buffer for inputs of up to max_samples (>= kQeMinSamples). Keeps a reference
  // to w, which must outlive this object.
  void configure(const QeSmallWeights& w, int max_samples);

  // x: 16 kHz samples, kQeMinSamples <= x.size() <= max_samples (else std::invalid_argument naming
  // the length). Each call is independent (no state carried). No allocation.
  // A non-finite sample (NaN or ±Inf) makes both fields quiet NaN (no exception): the caller on the
  // real-time path checks std::isnan rather than catching, and a NaN cannot turn into a plausible
  // score through the ReLUs further down.
  QualityEstimate process(std::span<const float> x);

  // The normalised log-mel features of the last process() call: frames × 64, frame-major
  // (frame t's bands contiguous), i.e. (ln(mel + 1e-6) − feature_mean) / feature_std. For tests.
  std::span<const float> features() const;
  int max_samples() const { return max_samples_; }

 private:
  void log_mel(std::span<const float> x, int frames);

  const QeSmallWeights* w_ = nullptr;
  int max_samples_ = 0, frames_ = 0;
  std::vector<float> window_;            // kQeWindow
  std::vector<int> band_first_;          // sparse filterbank: first non-zero bin per band
  std::vector<int> band_offset_;         // start of each band's weights in band_weights_
  std::vector<float> band_weights_;
  std::vector<float> padded_;            // normalised, reflect-padded input
  std::vector<float> power_;             // kQeBins
  std::vector<float> mel_;               // kQeMels × (frames + 4): two zero frames of conv padding each side
  std::vector<float> conv1_out_;         // kQeConvChannels × (frames + 4), padded the same way
  std::vector<float> conv2_out_;         // kQeConvChannels × frames2
  std::vector<float> gru_out_;           // 2·kQeGruHidden × frames2
  std::vector<float> pooled_, hidden_;   // 128, 64
  struct Fft;                            // the frame FFT (libs/dsp RealFft) and its zero padding
  std::unique_ptr<Fft> fft_;
  nn::Gemm gemm_;
  nn::GruState gru_forward_, gru_reverse_;
  nn::AttentionPoolingState att_stoi_, att_sisdr_;
};

}  // namespace masa::quality
