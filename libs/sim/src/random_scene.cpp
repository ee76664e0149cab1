#include "masa/sim/random_scene.hpp"

#include <algorithm>
#include <cmath>

#include "masa/core/angles.hpp"
#include "rng.hpp"

namespace masa::sim {

namespace {

void check_range(const Range& r, const char* name, double lo = -1e9, double hi = 1e9) {
  if (!(std::isfinite(r.first) && std::isfinite(r.second) && r.first <= r.second && r.first >= lo && r.second <= hi)) {
    throw SceneError(std::string("random scene: ") + name + ": expected [min, max] with min <= max");
  }
}

double draw(detail::Rng& rng, const Range& r) { return rng.uniform(r.first, r.second); }

// An azimuth at least `sep` degrees from every taken one (best effort after 64 tries).
double separated_azimuth(detail::Rng& rng, const std::vector<double>& taken, double sep) {
  double best = 0.0, best_gap = -1.0;
  for (int i = 0; i < 64; ++i) {
    const double a = wrap180(rng.uniform(-180.0, 180.0));
    double gap = 360.0;
    for (double t : taken) gap = std::min(gap, angular_distance(a, t));
    if (gap >= sep) return a;
    if (gap > best_gap) {
      best_gap = gap;
      best = a;
    }
  }
  return best;
}

bool clear_of_walls(const SceneSpec& s, double margin) {
  for (const Vec3& m : mic_positions(s))
    if (!inside(s.room.size, m, margin)) return false;
  for (const SourceSpec& src : s.sources) {
    const double t1 = src.azimuth.back().t;
    for (int k = 0; k <= 16; ++k) {
      if (!inside(s.room.size, source_position(s, src, t1 * k / 16.0), margin)) return false;
    }
  }
  return true;
}

}  // namespace

SceneSpec random_scene(const RandomSceneOptions& o, uint64_t seed) {
  if (o.array.mics.empty()) throw SceneError("random scene: the array has no mics");
  if (o.voices.empty()) throw SceneError("random scene: voices: give at least one voice");
  for (const auto& v : o.voices) {
    if (!is_speech_voice(v)) {
      throw SceneError("random scene: voices: unknown voice '" + v + "' (known: " + speech_voice_names() + ")");
    }
  }
  for (const auto& c : o.urban_classes) {
    const auto& known = urban_classes();
    if (std::find(known.begin(), known.end(), c) == known.end())
      throw SceneError("random scene: unknown urban class '" + c + "'");
  }
  for (const auto& t : o.diffuse_types)
    if (t != "white" && t != "pink" && t != "babble")
      throw SceneError("random scene: unknown diffuse noise type '" + t + "'");
  for (const auto& r : o.room_size) check_range(r, "room_size", 1.0, 100.0);
  check_range(o.rt60, "rt60", 0.01, 5.0);
  check_range(o.distance, "distance", 0.1, 50.0);
  check_range(o.height, "height");
  check_range(o.array_height, "array_height", 0.0, 100.0);
  check_range(o.interferer_level_db, "interferer_level_db");
  check_range(o.urban_level_db, "urban_level_db");
  check_range(o.moving_sweep_deg, "moving_sweep_deg", 0.0, 720.0);
  check_range(o.diffuse_snr_db, "diffuse_snr_db");
  check_range(o.sensor_snr_db, "sensor_snr_db");
  if (o.speech_interferers.first < 0 || o.speech_interferers.second < o.speech_interferers.first ||
      o.speech_interferers.second > 16)
    throw SceneError("random scene: speech_interferers: expected [min, max] within 0 to 16");
  if (!(o.duration_s > 0)) throw SceneError("random scene: duration_s must be positive");

  detail::Rng rng(derived_seed(seed, 0, "random_scene"));
  for (int attempt = 0; attempt < 500; ++attempt) {
    SceneSpec s;
    s.name = "random";
    s.seed = seed;
    s.sample_rate = o.sample_rate;
    s.duration_s = o.duration_s;
    s.array = o.array;
    s.speech_subset = o.speech_subset;
    for (size_t a = 0; a < 3; ++a) s.room.size[a] = draw(rng, o.room_size[a]);
    s.room.anechoic = rng.chance(o.anechoic_probability);
    if (!s.room.anechoic) {
      // Keep clear of Sabine's limit (mean absorption 1) so the fit can converge.
      const double t_min = sabine_absorption(s.room.size, 1.0, o.array.speed_of_sound) / 0.85;
      const double rt60 = draw(rng, o.rt60);
      if (rt60 < t_min) continue;
      s.room.rt60 = rt60;
    }
    const double margin = o.wall_margin;
    s.array_yaw_deg = wrap180(rng.uniform(-180.0, 180.0));
    s.array_position = {rng.uniform(margin, s.room.size[0] - margin), rng.uniform(margin, s.room.size[1] - margin),
                        std::clamp(draw(rng, o.array_height), margin, s.room.size[2] - margin)};
    std::vector<double> taken;
    auto place = [&](SourceSpec& src) {
      const double az = separated_azimuth(rng, taken, o.min_separation_deg);
      taken.push_back(az);
      src.azimuth = {{0.0, az}};
      src.distance = draw(rng, o.distance);
      src.height = draw(rng, o.height);
    };
    SourceSpec target;
    target.id = "target";
    target.role = "target";
    target.cls = "speech";
    target.voice = o.voices[rng.index(o.voices.size())];
    place(target);
    if (rng.chance(o.moving_probability)) {
      const double sweep = draw(rng, o.moving_sweep_deg) * (rng.chance(0.5) ? 1.0 : -1.0);
      const double t0 = rng.uniform(0.0, 0.3) * o.duration_s;
      const double t1 = t0 + rng.uniform(0.4, 0.7) * o.duration_s;
      const double a0 = target.azimuth[0].deg;
      target.azimuth = {{t0, a0}, {t1, a0 + sweep}};
    }
    s.sources.push_back(target);
    const int talkers = rng.integer(o.speech_interferers.first, o.speech_interferers.second);
    for (int k = 0; k < talkers; ++k) {
      SourceSpec src;
      src.id = "talker" + std::to_string(k + 1);
      src.cls = "speech";
      src.voice = o.voices[rng.index(o.voices.size())];
      place(src);
      src.level_db = draw(rng, o.interferer_level_db);
      s.sources.push_back(src);
    }
    if (!o.urban_classes.empty() && rng.chance(o.urban_probability)) {
      SourceSpec src;
      src.id = "urban";
      src.cls = o.urban_classes[rng.index(o.urban_classes.size())];
      place(src);
      src.level_db = draw(rng, o.urban_level_db);
      s.sources.push_back(src);
    }
    if (!o.diffuse_types.empty() && rng.chance(o.diffuse_probability)) {
      s.diffuse.type = o.diffuse_types[rng.index(o.diffuse_types.size())];
      s.diffuse.snr_db = draw(rng, o.diffuse_snr_db);
      s.diffuse.babble_voices = o.voices;
    }
    s.sensor_snr_db = draw(rng, o.sensor_snr_db);
    if (!clear_of_walls(s, margin)) continue;
    try {
      validate_scene(s);
    } catch (const SceneError&) {
      continue;
    }
    return s;
  }
  throw SceneError(
      "random scene: no valid layout found in 500 tries: the rooms are too small for the distances and "
      "wall margin asked for");
}

}  // namespace masa::sim
