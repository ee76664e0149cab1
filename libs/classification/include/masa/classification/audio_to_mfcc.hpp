#pragma once
// MFCCs the way librosa.feature.mfcc computes them with its defaults, so that a model trained
// on either side means the same thing:
//   * STFT: periodic Hann window of n_fft, frames every hop samples, centred (the signal is
//     zero-padded by n_fft/2 at both ends, librosa >= 0.10's pad_mode "constant"), so a
//     signal of n samples has 1 + n / hop frames; power spectrum |X|^2.
//   * mel filterbank: librosa.filters.mel defaults — Slaney's mel scale (linear below 1 kHz,
//     logarithmic above; htk=False), n_mels triangles between fmin and fmax, each scaled by
//     2 / (its width in Hz) (norm='slaney'). At n_fft 1024 / 48 kHz the narrowest of 128
//     triangles is 63 Hz wide, so each still covers at least one 46.9 Hz bin.
//   * dB: power_to_db(ref=1, amin=1e-10, top_db=80): 10 log10(max(amin, S)), then floored at
//     (max over the whole spectrogram - top_db).
//   * DCT type II, orthonormal, over the mel axis; the first n_mfcc coefficients.
// The output is flattened coefficient-major, like numpy's flatten() of librosa's
// (n_mfcc, frames) array: out[c * frames + t].
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "masa/dsp/real_fft.hpp"

namespace masa::classification {

struct MfccParams {
  int sample_rate = 48000;
  int n_fft = 1024;
  int hop = 1968;      // floor(0.041 s * 48 kHz), the reference's hop
  int n_mels = 128;    // librosa's default
  int n_mfcc = 12;
  double fmin = 0.0;
  double fmax = 0.0;   // 0 = sample_rate / 2
  double top_db = 80.0;  // <= 0 disables the floor
};

// Throws std::invalid_argument naming the field when a parameter is out of range.
void validate(const MfccParams& p);

// Slaney's mel scale (librosa.hz_to_mel / mel_to_hz with htk=False).
double hz_to_mel_slaney(double hz);
double mel_to_hz_slaney(double mel);

// One triangle of the filterbank: weights for bins first_bin .. first_bin + weights.size() - 1.
struct MelBand {
  int first_bin = 0;
  std::vector<float> weights;
};
// librosa.filters.mel(sr, n_fft, n_mels, fmin, fmax) with norm='slaney', as sparse rows.
std::vector<MelBand> mel_filterbank(const MfccParams& p);

class AudioToMfcc {
 public:
  AudioToMfcc();
  ~AudioToMfcc();
  AudioToMfcc(const AudioToMfcc&) = delete;
  AudioToMfcc& operator=(const AudioToMfcc&) = delete;

  // Plans the FFT and sizes every buffer for signals of exactly `signal_samples` samples.
  // Throws std::invalid_argument for bad parameters.
  void configure(const MfccParams& p, size_t signal_samples);

  size_t frames() const { return frames_; }
  size_t feature_count() const { return frames_ * static_cast<size_t>(p_.n_mfcc); }
  const MfccParams& params() const { return p_; }
  const std::vector<MelBand>& filterbank() const { return bank_; }

  // x: signal_samples samples; out: feature_count() values. Allocates nothing.
  void compute(std::span<const float> x, std::span<float> out);

 private:
  MfccParams p_;
  size_t signal_samples_ = 0;
  size_t frames_ = 0;
  std::vector<MelBand> bank_;
  std::vector<float> window_;
  std::vector<double> dct_;      // n_mfcc x n_mels, orthonormal DCT-II rows
  std::vector<double> mel_db_;   // frames x n_mels
  std::vector<float> power_;     // n_fft/2 + 1
  std::unique_ptr<dsp::RealFft> fft_;
};

}  // namespace masa::classification
