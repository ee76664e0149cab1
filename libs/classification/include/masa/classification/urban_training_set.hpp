#pragma once
// Seeded training / validation / held-out examples for the urban-sound classifier: the
// synthesizers of libs/urban_sounds and speech of libs/speech_corpus, each convolved with its
// own synthetic room response (direct path plus an exponentially decaying noise tail of a
// random RT60 — the image-source simulator was not finished when this was written), mixed at
// a random interference-to-speech ratio, with sensor noise, at a random level.
//
// Labels follow kUrbanClassNames: car_horn, siren, dog_bark, gun_shot, drilling, other. "other"
// is speech alone, engine idling (background) with or without speech, or noise alone.
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

namespace masa::classification {

enum class SetRole { train, validation, heldout };
const char* to_string(SetRole);

struct TrainingSetParams {
  int per_class = 300;          // examples per class
  // Train/validation draw this many times per_class "other" examples: a false urban detection
  // on plain speech masks the talker's own frequencies, the costlier mistake, so the SVM sees
  // speech more often. The held-out set stays balanced.
  int other_factor = 2;
  uint64_t seed = 1;
  SetRole role = SetRole::train;  // train/validation: en/es/fr/it prompts of that split; heldout: ru
  int sample_rate = 48000;
  int window_samples = 93 * 1024;
  double preroll_s = 0.6;       // rendered before the window so reverberation tails are present
  double rt60_min_s = 0.15, rt60_max_s = 0.9;
  double drr_min_db = -3.0, drr_max_db = 12.0;   // direct-to-reverberant ratio
  double sir_min_db = -5.0, sir_max_db = 20.0;   // urban sound re speech, RMS over the window
  double speech_share = 0.75;   // urban examples with a speech background
  double level_min_db = -40.0, level_max_db = -12.0;  // window RMS, dBFS
  double snr_min_db = 15.0, snr_max_db = 50.0;  // sensor noise re the window's signal
  double speech_stream_s = 100.0;  // per voice, cut at random offsets
  // Training/validation voices are also rendered at these rates and played at sample_rate
  // (pitch and tempo x 1/factor) for talker variety; not applied to the held-out voice.
  std::vector<double> speech_rate_factors{0.85, 1.0, 1.18};
};

struct ExampleInfo {
  int label = 0;
  std::string kind;  // e.g. "car_horn+speech", "speech", "engine_idling", "noise"
  std::string voice;
  double rt60_s = 0, sir_db = 0, level_db = 0;
};

// Calls on_example(window, info) per_class times for each of the six classes, in a fixed order.
// The window is only valid during the call. Deterministic for given params.
void generate_training_set(const TrainingSetParams& p, const speech::SpeechCorpus& corpus,
                           const std::function<void(std::span<const float>, const ExampleInfo&)>& on_example);

// The dry urban signals of a set (one per clip the set draws from), for measuring each class'
// spectrum: calls on_clip(cls, samples) for `clips` seeded clips of `duration_s` per class.
void for_each_dry_clip(urban::UrbanClass cls, int clips, double duration_s, int sample_rate, uint64_t seed,
                       const std::function<void(std::span<const float>)>& on_clip);

}  // namespace masa::classification
