#include "training_example.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>

#include "masa/dsp/resampler.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/sim/trajectory.hpp"

namespace masa::training {

uint64_t derive_seed(uint64_t seed, uint64_t stream, uint64_t index) {
  // splitmix64 over the three words: cheap, and nearby inputs give unrelated outputs.
  auto mix = [](uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(mix(seed) ^ stream) ^ index);
}

double activity_share(const std::vector<sim::Interval>& activity, double t0, double t1) {
  if (t1 <= t0) return 0.0;
  double covered = 0.0;
  for (const auto& [a, b] : activity) covered += std::max(0.0, std::min(b, t1) - std::max(a, t0));
  return std::min(1.0, covered / (t1 - t0));
}

namespace {

const sim::RenderedSource& target_of(const sim::RenderedScene& scene) {
  for (const auto& s : scene.sources)
    if (s.spec.role == "target") return s;
  throw sim::SceneError("the random scene has no target source");
}

// Streams the mixture through the beamformer block by block, re-steering every block along
// the target's trajectory, and removes the beamformer's one-block delay.
void beamform(const sim::RenderedScene& scene, const ArrayGeometry& array, const beamforming::BeamformerParams& p,
              const std::vector<sim::AzimuthKnot>& truth, double error_deg, std::vector<float>& target,
              std::vector<float>& interference) {
  beamform_mixture(scene.mixture, scene.channels, array, p, truth, error_deg, target, interference);
}

}  // namespace

void beamform_mixture(std::span<const float> mixture, int channels, const ArrayGeometry& array,
                      const beamforming::BeamformerParams& p, const std::vector<sim::AzimuthKnot>& truth,
                      double error_deg, std::vector<float>& target, std::vector<float>& interference) {
  beamforming::Beamformer bf;
  bf.configure(array, p);
  const size_t hop = static_cast<size_t>(p.hop), ch = static_cast<size_t>(channels);
  const size_t frames = mixture.size() / ch;
  const size_t blocks = (frames + hop - 1) / hop + 1;  // one more to flush the delay
  std::vector<std::vector<float>> mics(ch, std::vector<float>(hop));
  std::vector<const float*> ptrs(ch);
  std::vector<float> t_block(hop), i_block(p.interference ? hop : 0);
  std::vector<float> t_out, i_out;
  t_out.reserve(blocks * hop);
  for (size_t b = 0; b < blocks; ++b) {
    for (size_t c = 0; c < ch; ++c) {
      for (size_t n = 0; n < hop; ++n) {
        const size_t f = b * hop + n;
        mics[c][n] = f < frames ? mixture[f * ch + c] : 0.0f;
      }
      ptrs[c] = mics[c].data();
    }
    const double t_mid = (static_cast<double>(b * hop) + 0.5 * static_cast<double>(hop)) / p.sample_rate;
    bf.steer(sim::azimuth_at(truth, t_mid) + error_deg);
    bf.process(ptrs, t_block, i_block);
    t_out.insert(t_out.end(), t_block.begin(), t_block.end());
    if (p.interference) i_out.insert(i_out.end(), i_block.begin(), i_block.end());
  }
  auto align = [&](std::vector<float>& v) {
    v.erase(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(hop));
    v.resize(frames);
  };
  align(t_out);
  target = std::move(t_out);
  if (p.interference) {
    align(i_out);
    interference = std::move(i_out);
  }
}

std::vector<float> to_model_rate(const std::vector<float>& x, int rate) {
  return dsp::resample(x, static_cast<double>(rate), static_cast<double>(kModelRate));
}

TrainingExample make_training_example(const ExampleOptions& o, uint64_t seed, const sim::SignalProvider& provider) {
  if (o.arrays.empty()) throw sim::SceneError("no array to simulate");
  std::mt19937_64 rng(derive_seed(seed, 0x7472616e, 0));  // this example's own draws
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const ArrayGeometry& array = o.arrays[rng() % o.arrays.size()];
  const beamforming::Method method = o.methods.at(rng() % o.methods.size());
  double error = uniform(o.min_steering_error_deg, std::max(o.min_steering_error_deg, o.max_steering_error_deg));
  if (rng() & 1) error = -error;

  sim::RandomSceneOptions so = o.scene;
  so.array = array;
  const sim::SceneSpec spec = sim::random_scene(so, seed);
  const sim::RenderedScene scene = sim::render_scene(spec, provider);
  const sim::RenderedSource& target = target_of(scene);

  beamforming::BeamformerParams p;
  p.method = method;
  p.interference = o.interference;
  p.sample_rate = scene.sample_rate;
  std::vector<float> t48, i48;
  beamform(scene, array, p, target.azimuth, error, t48, i48);

  TrainingExample ex;
  ex.seed = seed;
  ex.voice = target.spec.voice;
  ex.array = array.name;
  ex.method = method == beamforming::Method::Mvdr ? "mvdr" : "phase";
  ex.steering_error_deg = error;
  for (const auto& s : scene.sources) {
    if (s.spec.role == "target") continue;
    if (s.spec.cls == "speech") ++ex.speech_interferers;
    else ex.urban = true;
  }
  ex.target_beam = to_model_rate(t48, scene.sample_rate);
  if (o.interference) ex.interference_beam = to_model_rate(i48, scene.sample_rate);
  ex.clean = to_model_rate(target.image, scene.sample_rate);
  std::vector<float> mic0(scene.frames);
  for (size_t f = 0; f < scene.frames; ++f) mic0[f] = scene.mixture[f * static_cast<size_t>(scene.channels)];
  ex.reference_mic = to_model_rate(mic0, scene.sample_rate);
  ex.activity = target.activity;
  const size_t n = std::min({ex.target_beam.size(), ex.clean.size(), ex.reference_mic.size()});
  ex.target_beam.resize(n);
  ex.clean.resize(n);
  ex.reference_mic.resize(n);
  if (o.interference) ex.interference_beam.resize(n);
  for (double e : o.extra_steering_errors_deg) {
    SteeredBeam b;
    b.steering_error_deg = e;
    beamform(scene, array, p, target.azimuth, e, t48, i48);
    b.target = to_model_rate(t48, scene.sample_rate);
    b.target.resize(n);
    if (o.interference) {
      b.interference = to_model_rate(i48, scene.sample_rate);
      b.interference.resize(n);
    }
    ex.extra_beams.push_back(std::move(b));
  }
  return ex;
}

std::vector<std::string> validation_voices(const std::vector<std::string>& training) {
  const speech::SpeechCorpus corpus;
  std::vector<std::string> out;
  for (const auto& v : training) {
    const auto p = corpus.prompts(v);
    if (std::count_if(p.begin(), p.end(), [](const auto& i) { return i.validation; }) >= 5) out.push_back(v);
  }
  const auto installed = corpus.voices();
  if (std::find(installed.begin(), installed.end(), speech::kValidationVoice) != installed.end())
    out.push_back(speech::kValidationVoice);
  if (out.empty()) throw std::invalid_argument("voices: none has validation prompts");
  return out;
}

}  // namespace masa::training
