#pragma once
// GCC-PHAT per mic pair, band-limited, with a frequency mask and a sub-sample lag per pair.
//
// Frame: by default the last `frame_blocks` = 4 blocks (L = 4N samples, hop = one block) under
// a Hann window. The reference instead zero-pads one block to L = 2N under a rectangular window
// (window = Rectangular here): its leakage (-13 dB sidelobes, falling 6 dB/octave) spreads a
// strong tone over the whole band, so notching ±2 bins (±47 Hz) around the tone's frequency
// cannot remove it. Hann over 4N has a ±23 Hz main lobe, so a ±47 Hz notch also takes its first
// two sidelobes; what is left is below -45 dB.
// Only bins inside [freq_min, freq_max] that the mask keeps enter the cross-spectrum; each kept
// bin is whitened (PHAT: G / |G|). The inverse transform is the cross-correlation; its peak is searched over the physical lags |lag| <= d·fs/c of the pair
// (symmetric), then refined by a parabola through the peak and its two neighbours.
//
// The peak height is normalised by the number of bins that entered: 1 means every bin agrees
// on the lag, whatever the band or the mask (so masking does not lower the reachable peak).
#include <complex>
#include <memory>
#include <span>
#include <vector>

#include "masa/dsp/real_fft.hpp"
#include "masa/localization/mic_pairs.hpp"

namespace masa::localization {

enum class AnalysisWindow { Hann, Rectangular };

struct GccParams {
  int block_frames = 1024;     // N
  AnalysisWindow window = AnalysisWindow::Hann;
  int frame_blocks = 4;        // Hann: frame = FFT length = frame_blocks·N (>= 2); Rectangular: 2N
  double sample_rate = 48000.0;
  // Hz, analysis band. Wide, because a GCC-PHAT peak is about 1/bandwidth wide: with 1–4 kHz
  // it spans most of a 0.18 m pair's ±25-sample lag range, so a second talker or a strong
  // reflection pulls the peak (measured on the randomized benchmark, docs/results/soundloc.md).
  // 8 kHz is where the wideband speech recordings end.
  double freq_min = 500.0;
  double freq_max = 8000.0;
  // PHAT-β: each bin weighted G / |G|^β. 1 = PHAT (every bin counts alike); below 1 strong bins
  // count more (less whitening of noise-dominated bins). The peak stays normalised to [-1, 1] by
  // the sum of the weights |G|^(1-β).
  double phat_beta = 1.0;
};

struct PairLag {
  double lag = 0.0;   // samples, t_a - t_b (mic a hears it later by this much)
  double peak = 0.0;  // normalised GCC-PHAT peak, [-1, 1]
};

class GccPhat {
 public:
  GccPhat() = default;
  GccPhat(const GccPhat&) = delete;
  GccPhat& operator=(const GccPhat&) = delete;

  // Allocates buffers and FFT plans (FFTW_ESTIMATE: the same plan every run, so offline runs
  // stay bit-identical). Throws std::invalid_argument on bad parameters.
  void configure(const GccParams& params, int channels, std::vector<MicPair> pairs);

  // Rebuilds the mask: every bin within ±range_bins·fs/(2N) Hz of a listed frequency is ignored
  // (bins of the reference's 2N-point FFT, 23.4 Hz at 48 kHz, whatever the frame length).
  // Entries that are NaN, negative or above Nyquist are skipped; returns how many were.
  // Allocation-free.
  int set_mask(std::span<const float> frequencies_hz, int range_bins);
  void clear_mask();
  // Forgets the previous block (the start of a stream).
  void reset();

  // Spectra of one block (channels[c] holds `frames` <= N samples) and band energy, masked.
  // Allocation-free.
  void analyse_spectra(std::span<const float* const> channels, int frames);
  // Cross-correlation and lag of every pair from the spectra of analyse_spectra().
  void spectra_to_lags();

  // Mean power per sample, over channels, of the masked analysis band of the last block.
  double band_power() const { return band_power_; }
  std::span<const PairLag> lags() const { return lags_; }
  std::span<const MicPair> pairs() const { return pairs_; }
  int fft_size() const { return fft_size_; }
  int band_first_bin() const { return kmin_; }
  int band_last_bin() const { return kmax_; }
  int active_bins() const { return active_count_; }  // band bins the mask keeps
  double bin_hz() const { return params_.sample_rate / fft_size_; }
  // The normalised cross-correlation of pair p at integer lag (for tests and plots).
  double correlation(int p, int lag) const;

 private:
  GccParams params_;
  int channels_ = 0;
  int fft_size_ = 0;
  int kmin_ = 0, kmax_ = 0;  // band bins, inclusive
  std::vector<MicPair> pairs_;
  std::vector<PairLag> lags_;
  std::vector<unsigned char> active_;                  // per band bin
  int active_count_ = 0;
  std::vector<std::vector<std::complex<float>>> band_;  // per channel, per band bin
  std::vector<std::vector<float>> corr_;               // per pair, L values
  std::vector<std::vector<float>> previous_;           // per channel, the frame's earlier blocks
  std::vector<float> window_;                          // L
  std::vector<double> corr_scale_;                     // per pair: 1 / (2 · bins used)
  // L-point FFT: forward takes a frame to its spectrum; inverse takes a pair's whitened cross
  // spectrum (written into freq()) to the cross-correlation (read from time()).
  std::unique_ptr<dsp::RealFft> fft_;
  double band_power_ = 0.0;
};

}  // namespace masa::localization
