#pragma once
// Built-in signals for tests and calibration (classes "white_noise", "pink_noise", "chirp",
// "tone").
#include <cstddef>
#include <cstdint>
#include <vector>

namespace masa::sim {

// Exponential sweeps from 100 Hz to 10 kHz, one per second, amplitude 0.5, with 10 ms fades.
std::vector<float> chirp_train(size_t n, int sample_rate);
// A sine of amplitude 0.5 with 10 ms fades at both ends.
std::vector<float> tone(size_t n, int sample_rate, double frequency_hz);

}  // namespace masa::sim
