#include "masa/classification/urban_training_set.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "masa/classification/urban_classifier.hpp"
#include "masa/dsp/real_fft.hpp"

namespace masa::classification {
namespace {

uint64_t mix(uint64_t x) {  // splitmix64 finaliser: independent seeds from structured keys
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
uint64_t key(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0) { return mix(mix(mix(seed ^ mix(a)) ^ b) ^ c); }

double uniform(std::mt19937_64& g, double a, double b) {
  return a + (b - a) * (static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0));
}
double gauss(std::mt19937_64& g) {  // Box-Muller on our own uniforms: same numbers with any standard library
  const double u1 = std::max(1e-300, uniform(g, 0, 1)), u2 = uniform(g, 0, 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.141592653589793 * u2);
}

// Linear convolution of a segment with a room response through one fixed-size FFT.
class FftConvolver {
 public:
  explicit FftConvolver(size_t n) : n_(n), a_(n), b_(n) {}
  size_t size() const { return n_; }
  // out[i] = (x * h)[i] for i < out.size() (x.size() + h.size() - 1 <= n).
  void convolve(std::span<const float> x, std::span<const float> h, std::span<float> out) {
    float* a = a_.time();
    float* b = b_.time();
    std::fill(a, a + n_, 0.0f);
    std::fill(b, b + n_, 0.0f);
    std::copy(x.begin(), x.end(), a);
    std::copy(h.begin(), h.end(), b);
    a_.forward();
    b_.forward();
    std::complex<float>* A = a_.freq();
    const std::complex<float>* B = b_.freq();
    for (size_t k = 0; k <= n_ / 2; ++k) {
      const float re = A[k].real() * B[k].real() - A[k].imag() * B[k].imag();
      const float im = A[k].real() * B[k].imag() + A[k].imag() * B[k].real();
      A[k] = {re, im};
    }
    a_.inverse();
    const float s = 1.0f / static_cast<float>(n_);
    for (size_t i = 0; i < out.size(); ++i) out[i] = a[i] * s;
  }

 private:
  size_t n_;
  dsp::RealFft a_, b_;  // a_'s inverse turns the product back into time
};

// Direct path (unit impulse) plus a Gaussian-noise tail decaying by 60 dB over rt60, starting
// after an initial gap, scaled to the direct-to-reverberant ratio.
std::vector<float> make_rir(double rt60, double drr_db, int rate, std::mt19937_64& g) {
  const size_t len = static_cast<size_t>(std::max(0.05, rt60) * rate);
  std::vector<float> h(len, 0.0f);
  h[0] = 1.0f;
  const size_t gap = static_cast<size_t>(uniform(g, 0.002, 0.012) * rate);
  double e = 0.0;
  std::vector<double> tail(len, 0.0);
  for (size_t i = gap; i < len; ++i) {
    const double t = static_cast<double>(i) / rate;
    tail[i] = gauss(g) * std::exp(-6.907755 * t / rt60);  // ln(1000): amplitude -60 dB at rt60
    e += tail[i] * tail[i];
  }
  const double gain = e > 0 ? std::sqrt(std::pow(10.0, -drr_db / 10.0) / e) : 0.0;
  for (size_t i = gap; i < len; ++i) h[i] = static_cast<float>(tail[i] * gain);
  return h;
}

double mean_square(std::span<const float> x) {
  double s = 0.0;
  for (float v : x) s += static_cast<double>(v) * v;
  return x.empty() ? 0.0 : s / static_cast<double>(x.size());
}

struct ClassSpec {
  urban::UrbanClass cls;
  double min_overlap_s;  // of the sound's activity inside the un-faded part of the window
};

}  // namespace

const char* to_string(SetRole r) {
  switch (r) {
    case SetRole::train: return "train";
    case SetRole::validation: return "validation";
    case SetRole::heldout: return "heldout";
  }
  return "?";
}

void for_each_dry_clip(urban::UrbanClass cls, int clips, double duration_s, int sample_rate, uint64_t seed,
                       const std::function<void(std::span<const float>)>& on_clip) {
  for (int i = 0; i < clips; ++i) {
    // The same keys as the training set's clips (role train), so this measures the training data.
    auto s = urban::synthesize(cls, duration_s, sample_rate, key(seed, 0xC11F ^ (static_cast<uint64_t>(SetRole::train) + 1), static_cast<uint64_t>(cls), static_cast<uint64_t>(i)));
    on_clip(s.samples);
  }
}

void generate_training_set(const TrainingSetParams& p, const speech::SpeechCorpus& corpus,
                           const std::function<void(std::span<const float>, const ExampleInfo&)>& on_example) {
  if (p.per_class < 1) throw std::invalid_argument("training set: per_class must be >= 1");
  const int fs = p.sample_rate;
  const size_t W = static_cast<size_t>(p.window_samples);
  const size_t P = static_cast<size_t>(std::lround(p.preroll_s * fs));
  const size_t seg = P + W;
  const double W_s = static_cast<double>(W) / fs, P_s = static_cast<double>(P) / fs;
  const double fade_s = FeatureParams{}.fade_s;
  size_t nfft = 1;
  while (nfft < seg + static_cast<size_t>(p.rt60_max_s * fs) + 1) nfft *= 2;
  FftConvolver conv(nfft);
  const uint64_t role_key = static_cast<uint64_t>(p.role) + 1;

  // Speech: one long stream per voice, cut at random offsets.
  std::vector<std::string> voices = p.role == SetRole::heldout ? corpus.evaluation_voices() : corpus.training_voices();
  if (voices.empty()) throw std::runtime_error(std::string("training set: no ") + (p.role == SetRole::heldout ? "evaluation" : "training") + " voice installed");
  // Training and validation have four talkers only, so each voice is also rendered at other
  // rates and played back at fs: pitch and tempo scaled by 1/factor, a stand-in for other
  // talkers (vocal tracts, speaking rates). The held-out voice is left as it is.
  std::vector<speech::SpeechCorpus::Stream> streams;
  std::vector<std::string> stream_voice;
  for (size_t v = 0; v < voices.size(); ++v) {
    const uint64_t s = key(p.seed, 0x5BEEC4, role_key, v);
    if (p.role == SetRole::heldout) {
      streams.push_back(corpus.make_stream(voices[v], p.speech_stream_s, fs, s));
      stream_voice.push_back(voices[v]);
      continue;
    }
    for (size_t f = 0; f < p.speech_rate_factors.size(); ++f) {
      const double factor = p.speech_rate_factors[f];
      const int rate = static_cast<int>(std::lround(fs * factor));
      streams.push_back(corpus.make_training_stream(voices[v], p.speech_stream_s / factor, rate, s + f,
                                                    p.role == SetRole::train ? speech::PromptSubset::train : speech::PromptSubset::validation));
      // At fs the activity times stretch by 1/factor.
      for (auto& [a, b] : streams.back().activity) {
        a *= factor;
        b *= factor;
      }
      stream_voice.push_back(voices[v] + (factor == 1.0 ? "" : "@" + std::to_string(factor).substr(0, 4)));
    }
  }

  std::vector<float> src(seg), wet(seg), bg(seg), mixture(seg), noise(seg);
  const std::vector<ClassSpec> urban_classes = {{urban::UrbanClass::car_horn, 0.3},
                                                {urban::UrbanClass::siren, 0.5},
                                                {urban::UrbanClass::dog_bark, 0.15},
                                                {urban::UrbanClass::gun_shot, 0.05},
                                                {urban::UrbanClass::drilling, 0.4}};
  const int n_classes = static_cast<int>(kUrbanClassNames.size());
  constexpr int kWindowsPerClip = 2;
  std::map<uint64_t, urban::UrbanSignal> clip_cache;  // the current clip per class

  for (int label = 0; label < n_classes; ++label) {
    const int count = label == 5 && p.role != SetRole::heldout ? p.per_class * std::max(1, p.other_factor) : p.per_class;
    for (int i = 0; i < count; ++i) {
      std::mt19937_64 g(key(p.seed, role_key, static_cast<uint64_t>(label), static_cast<uint64_t>(i)));
      ExampleInfo info;
      info.label = label;
      std::fill(mixture.begin(), mixture.end(), 0.0f);
      const double rt60 = uniform(g, p.rt60_min_s, p.rt60_max_s);
      info.rt60_s = rt60;
      bool with_speech = false, with_fg = false;
      std::string fg_name;
      std::fill(wet.begin(), wet.end(), 0.0f);

      auto render = [&](const std::vector<float>& dry, size_t start, std::vector<float>& out) {
        // dry[start .. start + seg) through a fresh room response
        for (size_t k = 0; k < seg; ++k) src[k] = start + k < dry.size() ? dry[start + k] : 0.0f;
        const auto h = make_rir(rt60, uniform(g, p.drr_min_db, p.drr_max_db), fs, g);
        conv.convolve(src, h, out);
      };

      if (label < 5) {  // an urban sound
        const ClassSpec cs = urban_classes[static_cast<size_t>(label)];
        const int clip = i / kWindowsPerClip;
        const uint64_t ck = key(p.seed, 0xC11F ^ role_key, static_cast<uint64_t>(cs.cls), static_cast<uint64_t>(clip));
        auto it = clip_cache.find(static_cast<uint64_t>(label));
        if (it == clip_cache.end() || it->second.samples.empty() || i % kWindowsPerClip == 0) {
          clip_cache[static_cast<uint64_t>(label)] = urban::synthesize(cs.cls, 6.0, fs, ck);
          it = clip_cache.find(static_cast<uint64_t>(label));
        }
        const auto& sig = it->second;
        const double dur = static_cast<double>(sig.samples.size()) / fs;
        // A window whose un-faded middle holds enough of the sound.
        double best_start = P_s, best_overlap = -1;
        for (int tries = 0; tries < 40 && best_overlap < cs.min_overlap_s; ++tries) {
          const double t0 = uniform(g, P_s, dur - W_s);
          const double a = t0 + fade_s, b = t0 + W_s - fade_s;
          double ov = 0;
          for (const auto& [s0, s1] : sig.activity) ov += std::max(0.0, std::min(b, s1) - std::max(a, s0));
          if (ov > best_overlap) {
            best_overlap = ov;
            best_start = t0;
          }
        }
        const size_t start = static_cast<size_t>(std::lround((best_start - P_s) * fs));
        render(sig.samples, start, wet);
        with_fg = true;
        fg_name = urban::to_string(cs.cls);
        with_speech = uniform(g, 0, 1) < p.speech_share;
      } else {  // other
        const double r = uniform(g, 0, 1);
        if (r < 0.55) {  // the talker alone is the commonest case in use
          with_speech = true;
          info.kind = "speech";
        } else if (r < 0.75) {
          with_speech = true;
          with_fg = true;
          fg_name = "engine_idling";
        } else if (r < 0.90) {
          with_fg = true;
          fg_name = "engine_idling";
        } else {
          info.kind = "noise";
        }
        if (with_fg) {
          const auto sig = urban::synthesize(urban::UrbanClass::engine_idling, 3.0, fs, key(p.seed, 0xE61E ^ role_key, static_cast<uint64_t>(i)));
          render(sig.samples, 0, wet);
        }
      }

      std::fill(bg.begin(), bg.end(), 0.0f);
      if (with_speech) {
        const size_t v = static_cast<size_t>(g() % streams.size());
        const auto& st = streams[v];
        info.voice = stream_voice[v];
        // An offset whose window holds speech (the stream has pauses).
        size_t start = 0;
        for (int tries = 0; tries < 20; ++tries) {
          start = static_cast<size_t>(uniform(g, 0, static_cast<double>(st.samples.size() - seg - 1)));
          const double a = static_cast<double>(start) / fs + P_s + fade_s, b = a + W_s - 2 * fade_s;
          double ov = 0;
          for (const auto& [s0, s1] : st.activity) ov += std::max(0.0, std::min(b, s1) - std::max(a, s0));
          if (ov > 0.5) break;
        }
        render(st.samples, start, bg);
      }

      // Levels over the window (the last W samples).
      auto win = [&](std::vector<float>& v) { return std::span<const float>(v.data() + P, W); };
      const double fg_ms = with_fg ? mean_square(win(wet)) : 0.0;
      const double sp_ms = with_speech ? mean_square(win(bg)) : 0.0;
      double fg_gain = 1.0, sp_gain = 1.0;
      if (with_fg && with_speech && fg_ms > 0 && sp_ms > 0) {
        info.sir_db = uniform(g, p.sir_min_db, p.sir_max_db);
        if (label == 5) info.sir_db = uniform(g, -10.0, 10.0);  // engine behind or over the talker
        fg_gain = std::sqrt(sp_ms / fg_ms * std::pow(10.0, info.sir_db / 10.0));
      }
      for (size_t k = 0; k < seg; ++k) mixture[k] = fg_gain * wet[k] + sp_gain * bg[k];
      double sig_ms = mean_square(win(mixture));
      // Sensor noise: white, or pink-ish (one-pole low-passed white).
      const bool pink = uniform(g, 0, 1) < 0.5;
      double lp = 0.0;
      for (size_t k = 0; k < seg; ++k) {
        const double w = gauss(g);
        lp = pink ? 0.97 * lp + 0.03 * w * 8.0 : w;
        noise[k] = static_cast<float>(lp);
      }
      const double n_ms = mean_square(win(noise));
      const double noise_gain =
          sig_ms > 0 ? std::sqrt(sig_ms / n_ms * std::pow(10.0, -uniform(g, p.snr_min_db, p.snr_max_db) / 10.0)) : 1.0;
      for (size_t k = 0; k < seg; ++k) mixture[k] += static_cast<float>(noise_gain * noise[k]);
      sig_ms = mean_square(win(mixture));
      info.level_db = uniform(g, p.level_min_db, p.level_max_db);
      double gain = std::sqrt(std::pow(10.0, info.level_db / 10.0) / sig_ms);
      float peak = 0.0f;
      for (size_t k = P; k < seg; ++k) peak = std::max(peak, std::abs(mixture[k]));
      if (peak * gain > 0.99) {  // keep it unclipped; the level drops instead
        gain = 0.99 / peak;
        info.level_db = 10.0 * std::log10(sig_ms * gain * gain);
      }
      for (size_t k = P; k < seg; ++k) mixture[k] = static_cast<float>(mixture[k] * gain);
      if (info.kind.empty()) info.kind = fg_name + (with_speech ? "+speech" : "");
      on_example(std::span<const float>(mixture.data() + P, W), info);
    }
  }
}

}  // namespace masa::classification
