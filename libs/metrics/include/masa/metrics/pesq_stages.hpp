#pragma once
// Stages of PESQ (masa/metrics/pesq.hpp) exposed for inspection and tests.
#include <span>
#include <vector>

#include "masa/metrics/pesq.hpp"

namespace masa::metrics::pesq_stages {

// The perceptual model's Bark bands at a rate: 42 bands at 8 kHz, 49 at 16 kHz, over the bins of
// a 32 ms frame (31.25 Hz apart at both rates).
struct BarkTable {
  std::span<const int> bins;             // FFT bins summed into each band, from bin 0 upwards
  std::span<const double> centre_bark;   // band centre (Bark)
  std::span<const double> width_bark;    // band width (Bark): the weight of a band in the frame norm
  std::span<const double> correction;    // power density correction of the band
  std::span<const double> threshold;     // absolute hearing threshold (power) of the band
  double power_scale = 0.0;              // Sp: FFT power to the model's units
  double loudness_scale = 0.0;           // Sl: loudness to sone
  int frame = 0;                         // frame length in samples (hop frame / 2)
};
const BarkTable& bark_table(int rate);  // throws MetricError unless 8000 or 16000

// One frame's Bark power ("pitch power density") from its FFT bin powers |X(k)|^2, k = 0 ..
// frame/2 - 1 (k = 0, the DC bin, is left out).
std::vector<double> bark_power(std::span<const double> bin_power, int rate);

// Loudness density per band (Zwicker's law above the absolute threshold, 0 below it).
std::vector<double> loudness(std::span<const double> bark_power, int rate);

// The time alignment's result: each utterance (a stretch of the reference, in seconds from the
// reference's first sample) and the delay of the degraded signal over it (positive: later).
struct AlignedUtterance {
  double start_s = 0.0, end_s = 0.0;
  long delay_samples = 0;
  double confidence = 0.0;  // share of the delay histogram at its peak
};
std::vector<AlignedUtterance> align(std::span<const float> ref, std::span<const float> deg, int rate, PesqMode mode);

}  // namespace masa::metrics::pesq_stages
