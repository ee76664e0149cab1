#include "masa/scene_signals/signal_provider.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

namespace masa::scene_signals {

sim::SignalProvider make_signal_provider(const SignalOptions& options) {
  auto corpus = std::make_shared<std::unique_ptr<speech::SpeechCorpus>>();
  return [options, corpus](const sim::SignalRequest& r) -> sim::SourceSignal {
    if (r.cls == "speech") {
      if (!*corpus) {
        speech::CorpusOptions co;
        if (!options.sounds_root.empty()) co.sounds_root = options.sounds_root;
        co.cache_dir = options.cache_dir;
        *corpus = std::make_unique<speech::SpeechCorpus>(co);
      }
      const auto installed = (*corpus)->voices();
      if (std::find(installed.begin(), installed.end(), r.voice) == installed.end()) {
        throw speech::CorpusError("voice '" + r.voice + "' is not installed: apt install " +
                                  speech::package_for_voice(r.voice));
      }
      speech::SpeechCorpus::Stream st;
      if (r.speech_subset == "all") {
        st = (*corpus)->make_stream(r.voice, r.duration_s, r.sample_rate, r.seed, r.min_pause_s, r.max_pause_s);
      } else {
        const auto subset = r.speech_subset == "train" ? speech::PromptSubset::train : speech::PromptSubset::validation;
        st = (*corpus)->make_stream(r.voice, r.duration_s, r.sample_rate, r.seed, subset, r.min_pause_s, r.max_pause_s);
      }
      return {std::move(st.samples), std::move(st.activity)};
    }
    const auto c = urban::parse_class(r.cls);
    if (!c) throw std::runtime_error("unknown class '" + r.cls + "' (urban classes: " + urban::class_names() + ")");
    urban::UrbanSignal u = urban::synthesize(*c, r.duration_s, r.sample_rate, r.seed);
    return {std::move(u.samples), std::move(u.activity)};
  };
}

}  // namespace masa::scene_signals
