#include "masa/scene_signals/signal_provider.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <memory>
#include <stdexcept>
#include <string>

#include "masa/dsp/resampler.hpp"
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
      // Speed factor f: f·duration of speech is played back in duration (f > 1: faster, higher).
      double f = 1.0;
      if (options.speed_perturbation > 0.0) {
        std::mt19937_64 rng(r.seed ^ 0x7370656564ull);
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        f = 1.0 + options.speed_perturbation * (2.0 * u - 1.0);
      }
      const double duration = r.duration_s * f;
      speech::SpeechCorpus::Stream st;
      if (r.speech_subset == "all") {
        st = (*corpus)->make_stream(r.voice, duration, r.sample_rate, r.seed, r.min_pause_s * f, r.max_pause_s * f);
      } else {
        const auto subset = r.speech_subset == "train" ? speech::PromptSubset::train : speech::PromptSubset::validation;
        st = (*corpus)->make_stream(r.voice, duration, r.sample_rate, r.seed, subset, r.min_pause_s * f, r.max_pause_s * f);
      }
      if (f != 1.0) {
        // Read at rate·f, written at rate: f times faster.
        st.samples = dsp::resample(st.samples, r.sample_rate * f, static_cast<double>(r.sample_rate));
        st.samples.resize(static_cast<size_t>(std::llround(r.duration_s * r.sample_rate)), 0.0f);
        for (auto& [a, b] : st.activity) {
          a = std::min(a / f, r.duration_s);
          b = std::min(b / f, r.duration_s);
        }
        st.activity.erase(std::remove_if(st.activity.begin(), st.activity.end(), [](const auto& i) { return i.second <= i.first; }),
                          st.activity.end());
      }
      return {std::move(st.samples), std::move(st.activity)};
    }
    const auto c = urban::parse_class(r.cls);
    if (!c) throw std::runtime_error("unknown class '" + r.cls + "' (urban classes: " + urban::class_names() + ")");
    urban::SynthOptions so;
    so.honk_s = r.honk_s;
    urban::UrbanSignal u = urban::synthesize(*c, r.duration_s, r.sample_rate, r.seed, so);
    return {std::move(u.samples), std::move(u.activity)};
  };
}

}  // namespace masa::scene_signals
