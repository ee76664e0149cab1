#pragma once
// One training or evaluation example made from a simulated scene: the scene is rendered at
// 48 kHz, beamformed towards the target (optionally with a steering error) exactly as the
// beamform agents do it, and brought to the enhancers' 16 kHz. Everything is drawn from the seed.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/beamforming/beamformer.hpp"
#include "masa/sim/random_scene.hpp"
#include "masa/sim/scene.hpp"

namespace masa::training {

inline constexpr int kModelRate = 16000;

struct ExampleOptions {
  sim::RandomSceneOptions scene;     // its array is replaced by one of `arrays`
  std::vector<ArrayGeometry> arrays;  // drawn uniformly per example
  // |steering error| drawn uniformly in [min, max] degrees, with a random sign.
  double min_steering_error_deg = 0.0;
  double max_steering_error_deg = 0.0;
  std::vector<beamforming::Method> methods{beamforming::Method::PhaseMask};  // drawn uniformly
  bool interference = false;  // also compute the interference beam (demucsmix)
  // More beams of the same scene at these steering errors (degrees, signed), in extra_beams.
  std::vector<double> extra_steering_errors_deg;
};

struct SteeredBeam {
  double steering_error_deg = 0;
  std::vector<float> target, interference;  // 16 kHz, aligned with the example's clean
};

struct TrainingExample {
  uint64_t seed = 0;
  std::string voice;              // the target's voice
  std::string array;              // the array's name
  std::string method;             // phase or mvdr
  double steering_error_deg = 0;  // steering minus the true DOA
  int speech_interferers = 0;
  bool urban = false;
  // All at 16 kHz, time-aligned, the same length.
  std::vector<float> target_beam;        // the beamformer's target estimate (the enhancer input)
  std::vector<float> interference_beam;  // its interference estimate (empty unless asked)
  std::vector<float> clean;              // the target's reverberant image at the reference mic
  std::vector<float> reference_mic;      // the mixture at the reference mic
  std::vector<sim::Interval> activity;   // where the target talks (s)
  std::vector<SteeredBeam> extra_beams;  // one per ExampleOptions::extra_steering_errors_deg
};

// Throws sim::SceneError (or what the provider throws) when the scene cannot be made.
TrainingExample make_training_example(const ExampleOptions& options, uint64_t seed,
                                      const sim::SignalProvider& provider);

// Streams an interleaved 48 kHz mixture through the beamformer block by block, re-steered each
// block at the truth (array-frame azimuth knots) plus error_deg; the one-block delay is removed,
// so the outputs line up with the input (same length).
void beamform_mixture(std::span<const float> mixture, int channels, const ArrayGeometry& array,
                      const beamforming::BeamformerParams& params, const std::vector<sim::AzimuthKnot>& truth,
                      double error_deg, std::vector<float>& target, std::vector<float>& interference);

// Whole-signal conversion to the models' 16 kHz.
std::vector<float> to_model_rate(const std::vector<float>& x, int rate);

// Fraction of [t0, t1] covered by the intervals.
double activity_share(const std::vector<sim::Interval>& activity, double t0, double t1);

// The voices validation scenes draw from: the training voices with at least 5 prompts in their
// validation split (some klettres/ktuberling folders hold a dozen words, none of them in it),
// and the held-out validation talker (its whole voice), when installed.
std::vector<std::string> validation_voices(const std::vector<std::string>& training);

// A 64-bit mix of (seed, stream, index): independent streams of seeds from one user seed.
uint64_t derive_seed(uint64_t seed, uint64_t stream, uint64_t index);

}  // namespace masa::training
