#pragma once
// Where an estimate's content sits relative to its reference. A pipeline's declared latency is a
// clock delay (when a sample is published), not where its content lands in a recorded stream:
// the enhancer keeps sample positions, the beamformer's window shifts them by one hop. Scoring
// therefore measures the content delay by cross-correlation within the plausible range.
#include <cstdint>
#include <span>

namespace masa::metrics {

// The delay d in [0, max_delay] that maximises Σ_n reference[n]·estimate[n + d] (FFT
// cross-correlation over the whole signals). Throws std::invalid_argument for empty inputs or
// a negative max_delay; returns 0 when every correlation is zero.
int64_t estimate_delay(std::span<const float> reference, std::span<const float> estimate, int64_t max_delay);

}  // namespace masa::metrics
