#pragma once
// Seeded synthesizers for the urban-sound interferences (no recordings can be downloaded).
// Each one models how the sound is made, so it has the class' spectral and temporal signature:
// a car horn is two or three pitched tones whose harmonics land on the paper's peaks, a siren
// sweeps, a gun shot is an impulse with echoes, and so on (docs/signals.md). The same class,
// duration, rate and seed always give the same samples.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

namespace masa::urban {

enum class UrbanClass { car_horn, siren, dog_bark, gun_shot, drilling, engine_idling };

// "car_horn", "siren", "dog_bark", "gun_shot", "drilling", "engine_idling" (also accepts
// '-' for '_' and any letter case); nullopt for anything else.
std::optional<UrbanClass> parse_class(std::string_view);
const char* to_string(UrbanClass);
std::vector<UrbanClass> all_classes();
// Comma-separated list of the class names, for error messages.
const char* class_names();

// The car-horn spectral peaks the MASA paper measured (Hz); the synthesized horn has them.
inline constexpr std::array<double, 12> kCarHornPeaksHz = {999,  1229, 1485, 1630, 2005, 2478,
                                                           2844, 2985, 3257, 3486, 3670, 3976};

struct UrbanSignal {
  std::vector<float> samples;                       // mono, llround(duration_s * sample_rate) samples
  std::vector<std::pair<double, double>> activity;  // [t0, t1] s where the sound is on; sorted, disjoint
};

// Per-scene choices of how a sound behaves, beyond its class. Empty = the class's own habits.
struct SynthOptions {
  // car_horn only: every honk lasts a uniform [first, second] seconds, one honk per burst with
  // 0.3–1.5 s between them (a car alarm, a driver leaning on the horn) instead of the usual
  // short double and triple toots. Seconds in [0.05, 30], first <= second.
  std::optional<std::pair<double, double>> honk_s;
};

// Peak-normalised to 0.5. Throws std::invalid_argument for a negative or non-finite duration,
// a sample rate outside [8000, 384000] Hz, or options the class does not have or out of range.
UrbanSignal synthesize(UrbanClass c, double duration_s, int sample_rate, uint64_t seed, const SynthOptions& options = {});

}  // namespace masa::urban
