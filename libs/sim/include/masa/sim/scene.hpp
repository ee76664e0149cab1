#pragma once
// A scene as plain data, and its rendering: the mixture at every mic, the dry signal and the
// reverberant image at the reference mic of every source, and the truth (geometry, RT60
// asked and measured, azimuth over time, activity).
//
// Geometry. The array (docs/design.md §2.1 frame) has its centre (the centroid of its mics) at
// `array_position` in room coordinates and is turned by `array_yaw_deg` about the vertical. A
// source is placed from that centre: azimuth θ (degrees, counter-clockwise), horizontal distance
// r and height h above the centre: p = (r cos θ, r sin θ, h). Distances, delays and the 1/r
// levels are exact (near field included); nothing assumes a far field.
//
// Levels. A source's dry signal is its signal times 10^(level_db / 20): the pressure 1 m from
// the source in free field. Its image at a mic is the dry signal convolved with the response
// (1/r spreading, so a source 2 m away arrives 6 dB below its dry level). When the mixture
// would pass the output ceiling every signal (mixture, dry, images, noise) is scaled by one
// output gain, so image = response * dry holds exactly in the files.
//
// Signals come from a SignalProvider (speech, urban sounds: implemented outside this pure
// library) or from the built-in test classes white_noise, pink_noise, chirp and tone.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/sim/decay.hpp"
#include "masa/sim/room.hpp"
#include "masa/sim/rt60_fit.hpp"
#include "masa/sim/trajectory.hpp"

namespace masa::sim {

using Interval = std::pair<double, double>;  // [t0, t1] seconds

// Classes a provider must supply, classes built in, and the voices of class "speech".
const std::vector<std::string>& urban_classes();  // car_horn, siren, dog_bark, gun_shot, drilling, engine_idling
const std::vector<std::string>& test_classes();   // white_noise, pink_noise, chirp, tone
const std::vector<std::string>& speech_voices();  // en, es, fr, it, ru (the asterisk voices)
// A voice name the speech corpus can provide: one of speech_voices(), or klettres-LANG /
// ktuberling-LANG (LANG: letters, digits, '_', '@'). Whether it is installed is the provider's
// business.
bool is_speech_voice(std::string_view voice);
// "en, es, fr, it, ru, klettres-LANG, ktuberling-LANG" for messages.
std::string speech_voice_names();
bool is_known_class(std::string_view cls);        // speech, an urban or a test class

// Bumped whenever the same spec and seed would render differently, so caches of rendered
// scenes (masa demo's) know theirs is stale. 2: sources and the array placed from the array's
// centre (was mic0).
inline constexpr int kSceneRenderVersion = 2;

struct SignalRequest {
  std::string cls;    // "speech" or an urban class
  std::string voice;  // speech only
  double duration_s = 0.0;
  int sample_rate = 48000;
  uint64_t seed = 0;
  double min_pause_s = 0.2, max_pause_s = 0.8;  // speech only
  std::string speech_subset = "all";            // speech only: all, train or validation prompts
  std::optional<std::pair<double, double>> honk_s;  // car_horn only: honk lengths (s); empty = the class's own
};
struct SourceSignal {
  std::vector<float> samples;      // exactly round(duration_s * sample_rate) samples
  std::vector<Interval> activity;  // where the signal is active
};
using SignalProvider = std::function<SourceSignal(const SignalRequest&)>;

struct SourceSpec {
  std::string id;                   // unique; letters, digits, '_' and '-' (used in file names)
  std::string role = "interferer";  // "target" or "interferer"
  std::string cls = "speech";
  std::string voice;                             // speech only
  std::vector<AzimuthKnot> azimuth{{0.0, 0.0}};  // one knot = static; more = moving on the circle
  double distance = 1.0;                         // m, horizontal, from the array centre
  double height = 0.0;                           // m, above the array centre
  double level_db = 0.0;
  double min_pause_s = 0.2, max_pause_s = 0.8;
  double start_s = 0.0;          // the source is silent before start_s ...
  double end_s = -1.0;           // ... and from end_s on (-1 = until the end)
  std::optional<uint64_t> seed;  // signal seed; default derived from the scene seed and index
  std::optional<std::pair<double, double>> honk_s;  // car_horn only: every honk lasts [min, max] s
};

struct RoomSpec {
  std::array<double, 3> size{6.0, 5.0, 3.0};
  std::optional<WallArray> absorption;             // per wall; or ...
  std::optional<double> rt60;                      // ... a target reverberation time (one of the two)
  WallArray absorption_weights{1, 1, 1, 1, 1, 1};  // relative absorptivity for the rt60 fit
  int max_order = -1;
  bool anechoic = false;
};

struct DiffuseNoiseSpec {
  std::string type = "none";  // none, white, pink, babble
  double snr_db = 20.0;
  int babble_talkers = 8;                  // per mic channel, before the coherence is imposed
  std::vector<std::string> babble_voices;  // empty = the voices of the scene's speech sources
};

struct RenderOptions {
  int sinc_half_width = 20;
  // A moving source's response is cross-faded between positions: the direct sound and the
  // early reflections (up to moving_early_s after the direct sound) every moving_hop samples,
  // the late tail every moving_late_hop samples.
  size_t moving_hop = 1024;       // 21.3 ms at 48 kHz
  size_t moving_late_hop = 8192;  // 171 ms
  double moving_early_s = 0.05;
  double output_ceiling = 0.95;
  Rt60FitOptions rt60_fit;
  double max_images = 6.0e7;
};

struct SceneSpec {
  std::string name;
  uint64_t seed = 1;
  int sample_rate = 48000;
  double duration_s = 10.0;  // of one period
  int repeat = 1;            // the period is repeated this many times (the paper: 30 s x 4)
  ArrayGeometry array;
  Vec3 array_position{3.0, 2.5, 1.2};
  double array_yaw_deg = 0.0;
  RoomSpec room;
  std::vector<SourceSpec> sources;
  DiffuseNoiseSpec diffuse;
  std::optional<double> sensor_snr_db;  // independent white noise per mic
  std::string speech_subset = "all";    // which prompts speech draws from: all, train, validation
  RenderOptions render;
};

struct RenderedSource {
  SourceSpec spec;
  uint64_t signal_seed = 0;
  bool moving = false;
  std::vector<AzimuthKnot> azimuth;  // truth knots over the whole (repeated) scene
  std::vector<Interval> activity;    // over the whole scene
  Vec3 start_position;               // room coordinates at t = 0
  std::vector<float> dry;            // level and output gain applied
  std::vector<float> image;          // at the reference mic (mic0), as contained in the mixture
};

struct RenderedScene {
  SceneSpec spec;
  int sample_rate = 48000;
  int channels = 0;
  size_t frames = 0;           // of the whole scene (period x repeat)
  std::vector<float> mixture;  // interleaved, frames x channels
  std::vector<RenderedSource> sources;
  std::vector<Vec3> mic_positions;  // room coordinates
  ShoeboxRoom room;                 // with the absorption used
  std::optional<double> rt60_target;
  DecayMeasurement rt60_measured;  // at mic0, energy summed over the sources' responses
  int rt60_iterations = 0;
  double sabine_rt60 = 0.0, eyring_rt60 = 0.0;  // of the absorption used
  size_t rir_length = 0;
  double output_gain = 1.0;
  std::string snr_reference;                       // what the SNRs are relative to
  double reference_power = 0.0;                    // its mean power (after the output gain)
  double diffuse_power = 0.0, sensor_power = 0.0;  // per channel (after the output gain)

  double duration_s() const { return static_cast<double>(frames) / sample_rate; }
};

// Progress: a stage name and the fraction of the whole render done, in [0, 1].
using ProgressFn = std::function<void(std::string_view stage, double fraction)>;

// Every check render_scene() makes before any work; throws SceneError naming the field.
void validate_scene(const SceneSpec& spec);

// Positions in room coordinates.
std::vector<Vec3> mic_positions(const SceneSpec& spec);
Vec3 source_position(const SceneSpec& spec, const SourceSpec& source, double t);

// The seed a source's signal gets unless SourceSpec::seed says otherwise.
uint64_t derived_seed(uint64_t scene_seed, size_t source_index, std::string_view purpose);

// Deterministic: the same spec and provider give bit-identical results.
RenderedScene render_scene(const SceneSpec& spec, const SignalProvider& provider, const ProgressFn& progress = {});

}  // namespace masa::sim
