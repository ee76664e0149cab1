#pragma once
// Weighted overlap-add framing of docs/design.md §10.1: frames of L = 2N samples with a 50 % hop of N, a
// square-root periodic Hann window for analysis and for synthesis (their product sums to one
// at 50 % hop, so identity processing is exact), L-point real FFTs (libs/dsp RealFft).
// Output block b is the frame-b spectrum's contribution plus the tail of frame b-1: the
// algorithmic delay is exactly N samples.
#include <complex>
#include <memory>
#include <span>
#include <vector>

#include "masa/dsp/real_fft.hpp"

namespace masa::beamforming {

// sqrt(0.5 - 0.5 cos(2πn/L)), n = 0..L-1.
std::vector<float> sqrt_hann(int length);

// Multichannel analysis: push N new samples per channel, get L/2+1 bins per channel.
//
// Optional per-channel window shifts (time-aligned analysis): channel c's window is moved by
// shift[c] samples along its own signal and the frame is placed circularly, so bin k equals
// exp(-j2πk·shift/L) times the spectrum of the shifted frame (the circular shift theorem). When
// shift[c] ≈ the source's arrival delay at mic c, every mic's window covers the same stretch of
// the source and the magnitudes agree; the steering phases are unchanged. A negative shift reads
// up to max_shift older samples (kept as history); a positive one would need future samples,
// so the window is cut where they are missing (the window is small there).
class WolaAnalysis {
 public:
  WolaAnalysis() = default;
  WolaAnalysis(const WolaAnalysis&) = delete;
  WolaAnalysis& operator=(const WolaAnalysis&) = delete;

  void configure(int channels, int hop, int max_shift = 0);
  void reset();
  // Window shifts in samples, clamped to ±max_shift; applies from the next push(). No allocation.
  void set_shifts(std::span<const int> shifts);
  // Appends hop samples to every channel and transforms the windowed [previous | current]
  // frame. No allocation.
  void push(std::span<const float* const> channels);
  std::span<const std::complex<float>> spectrum(int channel) const {
    return {spectra_.data() + static_cast<size_t>(channel) * static_cast<size_t>(bins_), static_cast<size_t>(bins_)};
  }
  // Every channel's bins, channel-major (channel c starts at c * bins()).
  std::span<const std::complex<float>> spectra() const { return spectra_; }
  int bins() const { return bins_; }
  int hop() const { return hop_; }
  int fft_size() const { return 2 * hop_; }

 private:
  int channels_ = 0, hop_ = 0, bins_ = 0, max_shift_ = 0;
  std::vector<float> history_;  // per channel: max_shift + hop older samples, then the current hop
  std::vector<int> shifts_;
  std::vector<float> window_;
  std::vector<std::complex<float>> spectra_;  // channels × bins
  std::unique_ptr<dsp::RealFft> fft_;         // L points: the frame in time(), its bins in freq()
};

// One output stream: give it L/2+1 bins per hop, get hop samples.
class WolaSynthesis {
 public:
  WolaSynthesis() = default;
  WolaSynthesis(const WolaSynthesis&) = delete;
  WolaSynthesis& operator=(const WolaSynthesis&) = delete;

  void configure(int hop);
  void reset();
  // The caller fills spectrum() (unnormalised, as WolaAnalysis gives it), then calls emit().
  std::span<std::complex<float>> spectrum() {
    return fft_ ? std::span<std::complex<float>>(fft_->freq(), static_cast<size_t>(bins_)) : std::span<std::complex<float>>();
  }
  // Inverse transform, synthesis window, overlap-add; writes hop samples. No allocation.
  void emit(std::span<float> out);

 private:
  int hop_ = 0, bins_ = 0;
  std::vector<float> window_;  // includes the 1/L of the inverse FFT
  std::vector<float> tail_;
  std::unique_ptr<dsp::RealFft> fft_;  // L points: the spectrum in freq(), the frame in time()
};

}  // namespace masa::beamforming
