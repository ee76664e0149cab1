#pragma once
// Random scenes for training and sweeps: room, absorption, array placement, angles,
// distances, voices, interferences and SNRs, all drawn from one seed.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "masa/sim/scene.hpp"

namespace masa::sim {

using Range = std::pair<double, double>;  // [min, max], drawn uniformly

struct RandomSceneOptions {
  ArrayGeometry array;  // required
  double duration_s = 10.0;
  int sample_rate = 48000;
  std::vector<std::string> voices{"en", "es", "fr", "it"};  // training voices; ru is for evaluation
  std::string speech_subset = "all";                        // all, train or validation prompts
  std::array<Range, 3> room_size{Range{3.0, 10.0}, Range{3.0, 8.0}, Range{2.4, 4.0}};
  Range rt60{0.15, 0.9};
  double anechoic_probability = 0.05;
  Range array_height{0.8, 1.6};
  double wall_margin = 0.5;  // m between any source or mic and the walls
  Range distance{0.7, 2.5};
  Range height{-0.3, 0.5};
  std::pair<int, int> speech_interferers{0, 2};
  double urban_probability = 0.7;
  std::vector<std::string> urban_classes{"car_horn", "siren", "dog_bark", "gun_shot", "drilling", "engine_idling"};
  Range interferer_level_db{-6.0, 6.0};  // speech interferers, relative to the target
  // Urban sounds (peak-normalised synthesizers, far louder than speech at the same gain).
  Range urban_level_db{-20.0, -6.0};
  double min_separation_deg = 20.0;
  double moving_probability = 0.2;  // the target moves along an arc
  Range moving_sweep_deg{20.0, 90.0};
  double diffuse_probability = 0.5;
  std::vector<std::string> diffuse_types{"white", "pink", "babble"};
  Range diffuse_snr_db{5.0, 30.0};
  Range sensor_snr_db{30.0, 60.0};
};

// Throws SceneError when the options are inconsistent (no voices, empty ranges ...).
SceneSpec random_scene(const RandomSceneOptions& options, uint64_t seed);

}  // namespace masa::sim
