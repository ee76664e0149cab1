#pragma once
// Room impulse responses by the image-source method for shoebox rooms (Allen & Berkley 1979),
// with every image placed at its exact fractional delay by a Hann-windowed sinc.
//
// Amplitude convention: free-field spherical spreading, 1/r with r in metres, so a response
// gives the pressure at the mic relative to the pressure 1 m from the source in free field.
// Each wall reflection multiplies by the pressure reflection coefficient sqrt(1 - alpha).
// Time zero is the emission instant: the direct sound arrives after r / c.
#include <span>
#include <vector>

#include "masa/sim/room.hpp"

namespace masa::sim {

// Which images a response holds: all, or those before / after a path length (split_distance,
// with a raised-cosine cross-over over split_ramp metres so early + late = all). Moving
// sources update the early part often and the late part less often.
enum class ImagePart { all, early, late };

struct ImageSourceOptions {
  int sample_rate = 48000;
  double speed_of_sound = 343.0;
  int max_order = -1;        // most wall reflections per image; -1 = every image within length
  double length_s = 0.0;     // response length; 0 = auto (latest direct path + 1.5 x Sabine RT60)
  bool anechoic = false;     // direct path only (the walls are ignored)
  int sinc_half_width = 20;  // fractional-delay filter: 2 W + 1 taps
  ImagePart part = ImagePart::all;
  double split_distance = 0.0;  // m of path length
  double split_ramp = 2.0;      // m
  // Refuse responses that would need more image sources than this (a cost guard).
  double max_images = 6.0e7;
};

// The responses from one source to each mic, all the same length (rir_length_samples()).
std::vector<std::vector<float>> image_source_rirs(const ShoeboxRoom& room, Vec3 source, std::span<const Vec3> mics,
                                                  const ImageSourceOptions& options);

// The length image_source_rirs() gives for these positions, in samples.
size_t rir_length_samples(const ShoeboxRoom& room, std::span<const Vec3> sources, std::span<const Vec3> mics,
                          const ImageSourceOptions& options);

// Number of image sources (over all mics) a response of this length would sum, roughly.
double estimated_image_count(const ShoeboxRoom& room, size_t length_samples, size_t mic_count,
                             const ImageSourceOptions& options);

}  // namespace masa::sim
