#pragma once
// The resampler pystoi 0.4 uses before STOI (a port of Octave's `resample` filter design run
// through a scipy-style polyphase filter). It differs from libsoxr on purpose: STOI/ESTOI
// values depend on it, so it is reproduced here rather than substituted.
#include <span>
#include <vector>

namespace masa::metrics {

// The anti-aliasing prototype for p/q (already reduced by their gcd): Kaiser-windowed sinc,
// half-length L = ceil((60 - 8) / (28.714 * fc / 10)), fc = 1 / (2 max(p, q)), beta = 5.65326,
// normalised to unit sum. Length 2L + 1 (581 taps for 5/8, 365 for 5/4).
std::vector<double> octave_resample_filter(int p, int q);

// Resamples by p/q (reduced internally by their gcd): zero-stuff by p, convolve with p * h,
// take sample m at m*q + L. Output length ceil(n * p / q). p, q >= 1.
std::vector<double> octave_resample(std::span<const double> x, int p, int q);
std::vector<double> octave_resample(std::span<const float> x, int p, int q);

}  // namespace masa::metrics
