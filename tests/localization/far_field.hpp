#pragma once
// Test signals: far-field sources reaching each mic of an array with its exact fractional
// delay (windowed-sinc interpolation), from the geometry.
#include <cstdint>
#include <functional>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"

namespace masa::test {

// Noise bursts with a speech-like on/off envelope: `on_s` seconds on, `off_s` off (raised-cosine
// edges), white noise of RMS `rms` while on. Seeded, so tests are repeatable.
std::vector<float> bursty_noise(double seconds, double on_s, double off_s, double rms, uint32_t seed, double start_offset_s = 0.0);
std::vector<float> white_noise(double seconds, double rms, uint32_t seed);
// A sum of sines (a car-horn-like tone complex) at the given frequencies.
std::vector<float> tone_complex(double seconds, const std::vector<double>& freqs_hz, double rms);

// Adds the source, arriving from azimuth_deg(t), to every channel of `mix` (planar, one vector
// per mic, all the source's length). Delays are relative to the array centre, plus 64 samples
// so that every tap is causal.
void add_far_field(std::vector<std::vector<float>>& mix, const ArrayGeometry& array, const std::vector<float>& source,
                   const std::function<double(double)>& azimuth_deg, double gain = 1.0);
std::vector<std::vector<float>> far_field(const ArrayGeometry& array, const std::vector<float>& source, double azimuth_deg);
// The same for a point source `distance_m` (horizontal) from the array centre and `height_m`
// above it (spherical wave: exact delays, no level differences), as a talker in a room is.
void add_point_source(std::vector<std::vector<float>>& mix, const ArrayGeometry& array, const std::vector<float>& source,
                      const std::function<double(double)>& azimuth_deg, double distance_m, double gain = 1.0,
                      double height_m = 0.0);
std::vector<std::vector<float>> point_source(const ArrayGeometry& array, const std::vector<float>& source, double azimuth_deg,
                                             double distance_m, double height_m = 0.0);

// Adds independent white noise of RMS `rms` to every channel.
void add_sensor_noise(std::vector<std::vector<float>>& mix, double rms, uint32_t seed);

ArrayGeometry aira3();

}  // namespace masa::test
