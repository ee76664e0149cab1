#pragma once
// The simulator's SignalProvider backed by the project's sound sources: speech prompts from the
// installed asterisk voices (en, es, fr, it for training, ru for evaluation) and the urban-sound
// synthesizers. The speech corpus is opened on the first speech request and then reused.
#include <filesystem>

#include "masa/sim/scene.hpp"

namespace masa::scene_signals {

struct SignalOptions {
  std::filesystem::path sounds_root;  // empty = the corpus default (/usr/share/asterisk/sounds)
  std::filesystem::path cache_dir;    // empty = the corpus default ($XDG_CACHE_HOME/masa)
};

// Not thread-safe: give each thread its own provider.
sim::SignalProvider make_signal_provider(const SignalOptions& options);

}  // namespace masa::scene_signals
