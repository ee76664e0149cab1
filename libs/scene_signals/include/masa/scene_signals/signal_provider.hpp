#pragma once
// The simulator's SignalProvider backed by the project's sound sources: speech prompts from the
// speech corpus (every installed voice; see masa/speech_corpus) and the urban-sound synthesizers.
// The speech corpus is opened on the first speech request and then reused.
#include <filesystem>

#include "masa/sim/scene.hpp"

namespace masa::scene_signals {

struct SignalOptions {
  std::filesystem::path sounds_root;  // empty = the corpus default (/usr/share/asterisk/sounds)
  std::filesystem::path cache_dir;    // empty = the corpus default ($XDG_CACHE_HOME/masa)
  // Training augmentation: each speech signal is played faster or slower by a factor drawn
  // uniformly from [1 − p, 1 + p] (from the request's seed), which moves its pitch and formants
  // with its tempo, as a talker of another size and pace would. 0 = off.
  double speed_perturbation = 0.0;
};

// Not thread-safe: give each thread its own provider.
sim::SignalProvider make_signal_provider(const SignalOptions& options);

}  // namespace masa::scene_signals
