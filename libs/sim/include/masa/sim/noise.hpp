#pragma once
// Noise fields: white and pink noise, and spherically isotropic (diffuse) noise whose
// inter-mic coherence is the theoretical sin(k d) / (k d) (Habets & Gannot 2007: independent
// signals mixed per STFT bin by a factor of the coherence matrix).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "masa/sim/room.hpp"

namespace masa::sim {

// Zero-mean Gaussian white noise of unit variance.
std::vector<float> white_noise(size_t n, uint64_t seed);
// Pink (1/f power) Gaussian noise of unit variance, flat below 20 Hz, no DC.
std::vector<float> pink_noise(size_t n, int sample_rate, uint64_t seed);

// Spherically isotropic coherence between two points d metres apart at frequency f.
double diffuse_coherence(double frequency_hz, double distance_m, double speed_of_sound);

// Gives independent equal-power channels (one per mic, all the same length) the coherence of a
// spherically isotropic field at the mic positions; the power per channel is kept.
std::vector<std::vector<float>> impose_diffuse_coherence(const std::vector<std::vector<float>>& independent,
                                                         std::span<const Vec3> mics, double speed_of_sound,
                                                         int sample_rate, size_t frame = 2048);

// Coherence of two signals as estimated by Welch's method (Hann frames of `frame`, half
// overlap): the real part of the normalised cross-spectrum per bin, bin k at k * fs / frame.
std::vector<double> estimate_coherence(std::span<const float> a, std::span<const float> b, size_t frame = 1024);

}  // namespace masa::sim
