#pragma once
// A class' "dominant frequencies" (docs/decisions.md D4): the prominent peaks of its long-term average
// power spectrum inside soundloc's analysis band. These are what freqselect tells soundloc to
// notch out.
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "masa/dsp/real_fft.hpp"

namespace masa::classification {

// Welch average of |X|^2 over Hann frames (50 % overlap). configure() allocates, add() does not.
class PowerSpectrumAverager {
 public:
  PowerSpectrumAverager();
  ~PowerSpectrumAverager();
  PowerSpectrumAverager(const PowerSpectrumAverager&) = delete;
  PowerSpectrumAverager& operator=(const PowerSpectrumAverager&) = delete;
  void configure(int n_fft, int sample_rate);
  // Adds every full frame of x (frames start every n_fft/2 samples).
  void add(std::span<const float> x);
  size_t frames() const { return frames_; }
  double bin_hz() const { return static_cast<double>(rate_) / n_fft_; }
  // Mean power per bin (n_fft/2 + 1 values); zeros before anything was added.
  std::vector<double> mean() const;

 private:
  int n_fft_ = 0, rate_ = 0;
  size_t frames_ = 0;
  std::vector<double> sum_;
  std::vector<float> window_;
  std::unique_ptr<dsp::RealFft> fft_;
};

struct PeakParams {
  // soundloc's GCC band (1-4 kHz) widened by its notch half-width (2 bins of 46.875 Hz), since
  // a notch around a peak just outside still reaches into the band.
  double f_lo = 953.125;
  double f_hi = 4046.875;
  double prominence_db = 10.0;  // above the local median level
  double floor_halfwidth_hz = 250.0;  // the median is taken over +- this
  double within_db = 25.0;      // no weaker than the band's strongest peak by more than this
  double min_separation_hz = 50.0;  // about one soundloc notch (+-2 bins = +-46.9 Hz)
  size_t max_peaks = 16;
};

struct SpectralPeak {
  double hz = 0.0;
  double level_db = 0.0;       // re the band's strongest peak
  double prominence_db = 0.0;  // above the local median
};

// power: n_fft/2 + 1 mean powers, bin k at k * bin_hz. Peaks sorted by frequency; the
// frequency is refined by a parabola through the peak bin's dB and its neighbours.
std::vector<SpectralPeak> spectrum_to_peaks(std::span<const double> power, double bin_hz, const PeakParams& p = {});

}  // namespace masa::classification
