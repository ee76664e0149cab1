#pragma once
// STOI (Taal et al. 2011) and ESTOI (Jensen & Taal 2016), computed as pystoi 0.4 computes them:
// 10 kHz internal rate (octave_resample), silent frames removed by the clean signal's energy
// (40 dB range), 256-sample Hann frames at hop 128, 512-point FFT, 15 one-third-octave bands
// from 150 Hz, 30-frame segments; STOI clips at beta = -15 dB, ESTOI normalises rows then columns.
#include <span>
#include <stdexcept>

namespace masa::metrics {

struct MetricError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct StoiResult {
  double value = 0.0;
  int frames = 0;     // STFT frames left after silence removal
  int segments = 0;   // 30-frame segments averaged (0 when too short)
  bool too_short = false;  // fewer than 30 frames: value is 1e-5, as pystoi returns
};

// clean and processed must have the same length; sample_rate is a positive integer rate in Hz.
// Throws MetricError on mismatched lengths, a bad rate or non-finite samples.
StoiResult stoi_detail(std::span<const float> clean, std::span<const float> processed, int sample_rate, bool extended);
StoiResult stoi_detail(std::span<const double> clean, std::span<const double> processed, int sample_rate, bool extended);

inline double stoi(std::span<const float> clean, std::span<const float> processed, int sample_rate) {
  return stoi_detail(clean, processed, sample_rate, false).value;
}
inline double estoi(std::span<const float> clean, std::span<const float> processed, int sample_rate) {
  return stoi_detail(clean, processed, sample_rate, true).value;
}

// The bands' FFT bin ranges [first, last) at 10 kHz / 512 points, for inspection and tests.
struct BandBins {
  int first = 0, last = 0;
};
std::span<const BandBins> stoi_band_bins();

}  // namespace masa::metrics
