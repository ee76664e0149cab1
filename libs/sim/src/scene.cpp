#include "masa/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "masa/core/angles.hpp"
#include "masa/sim/convolution.hpp"
#include "masa/sim/image_source.hpp"
#include "masa/sim/noise.hpp"
#include "masa/sim/test_signals.hpp"
#include "rng.hpp"

namespace masa::sim {

const std::vector<std::string>& urban_classes() {
  static const std::vector<std::string> v{"car_horn", "siren", "dog_bark", "gun_shot", "drilling", "engine_idling"};
  return v;
}
const std::vector<std::string>& test_classes() {
  static const std::vector<std::string> v{"white_noise", "pink_noise", "chirp", "tone"};
  return v;
}
const std::vector<std::string>& speech_voices() {
  static const std::vector<std::string> v{"en", "es", "fr", "it", "ru"};
  return v;
}

bool is_speech_voice(std::string_view voice) {
  for (const auto& v : speech_voices())
    if (voice == v) return true;
  for (std::string_view prefix : {std::string_view("klettres-"), std::string_view("ktuberling-")}) {
    if (voice.substr(0, prefix.size()) != prefix || voice.size() == prefix.size()) continue;
    const auto lang = voice.substr(prefix.size());
    return std::all_of(lang.begin(), lang.end(), [](char c) {
      return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '@';
    });
  }
  return false;
}

std::string speech_voice_names() { return "en, es, fr, it, ru, klettres-LANG, ktuberling-LANG"; }

namespace {

bool contains(const std::vector<std::string>& v, std::string_view s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string num3(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string room_text(const std::array<double, 3>& s) {
  return num(s[0]) + " x " + num(s[1]) + " x " + num(s[2]) + " m";
}

std::string source_name(const SceneSpec& spec, size_t i) {
  return "sources[" + std::to_string(i) + "] '" + spec.sources[i].id + "'";
}

bool safe_id(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

uint64_t fnv1a(std::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (char c : s) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// Times at which a moving source's position is checked against the walls.
std::vector<double> check_times(const SourceSpec& s, double duration) {
  std::vector<double> t{0.0, duration};
  for (const auto& k : s.azimuth)
    if (k.t >= 0 && k.t <= duration) t.push_back(k.t);
  if (is_moving(s.azimuth)) {
    const double step = std::max(duration / 2000.0, 0.01);
    for (double x = 0.0; x < duration; x += step) t.push_back(x);
  }
  return t;
}

double mean_power(const std::vector<float>& x, const std::vector<Interval>& on, int fs) {
  double acc = 0.0;
  size_t count = 0;
  if (on.empty()) {
    for (float v : x) acc += static_cast<double>(v) * v;
    count = x.size();
  } else {
    for (const auto& [a, b] : on) {
      const size_t i0 = static_cast<size_t>(std::max(0.0, std::floor(a * fs)));
      const size_t i1 = std::min(x.size(), static_cast<size_t>(std::max(0.0, std::ceil(b * fs))));
      for (size_t i = i0; i < i1; ++i) acc += static_cast<double>(x[i]) * x[i];
      count += i1 > i0 ? i1 - i0 : 0;
    }
  }
  return count > 0 ? acc / static_cast<double>(count) : 0.0;
}

double channels_power(const std::vector<std::vector<float>>& ch) {
  double acc = 0.0;
  size_t n = 0;
  for (const auto& c : ch) {
    for (float v : c) acc += static_cast<double>(v) * v;
    n += c.size();
  }
  return n > 0 ? acc / static_cast<double>(n) : 0.0;
}

void scale(std::vector<float>& x, double g) {
  for (float& v : x) v = static_cast<float>(v * g);
}

std::vector<float> tile(const std::vector<float>& x, int repeat) {
  std::vector<float> out;
  out.reserve(x.size() * static_cast<size_t>(repeat));
  for (int r = 0; r < repeat; ++r) out.insert(out.end(), x.begin(), x.end());
  return out;
}

ImageSourceOptions rir_options(const SceneSpec& spec) {
  ImageSourceOptions o;
  o.sample_rate = spec.sample_rate;
  o.speed_of_sound = spec.array.speed_of_sound;
  o.max_order = spec.room.max_order;
  o.anechoic = spec.room.anechoic;
  o.sinc_half_width = spec.render.sinc_half_width;
  o.max_images = spec.render.max_images;
  return o;
}

struct ProgressStage {
  const ProgressFn& fn;
  void operator()(std::string_view stage, double f) const {
    if (fn) fn(stage, std::clamp(f, 0.0, 1.0));
  }
};

}  // namespace

bool is_known_class(std::string_view cls) {
  return cls == "speech" || contains(urban_classes(), cls) || contains(test_classes(), cls);
}

uint64_t derived_seed(uint64_t scene_seed, size_t index, std::string_view purpose) {
  return detail::splitmix64(detail::splitmix64(scene_seed) ^ detail::splitmix64(index + 0x51ED) ^ fnv1a(purpose));
}

std::vector<Vec3> mic_positions(const SceneSpec& spec) {
  // array_position is the array's centre: each mic sits at its offset from the centroid.
  const double yaw = deg_to_rad(spec.array_yaw_deg), c = std::cos(yaw), s = std::sin(yaw);
  const MicPosition o = spec.array.centre();
  std::vector<Vec3> out;
  for (const auto& m : spec.array.mics) {
    const double x = m.x - o.x, y = m.y - o.y;
    out.push_back(spec.array_position + Vec3{c * x - s * y, s * x + c * y, m.z - o.z});
  }
  return out;
}

Vec3 source_position(const SceneSpec& spec, const SourceSpec& src, double t) {
  const double th = deg_to_rad(azimuth_at(src.azimuth, t) + spec.array_yaw_deg);
  return spec.array_position + Vec3{src.distance * std::cos(th), src.distance * std::sin(th), src.height};
}

void validate_scene(const SceneSpec& spec) {
  auto fail = [](const std::string& m) { throw SceneError(m); };
  if (spec.sample_rate < 8000 || spec.sample_rate > 192000)
    fail("sample_rate: expected 8000 to 192000 Hz, got " + num(spec.sample_rate));
  if (!std::isfinite(spec.duration_s) || spec.duration_s <= 0.0 || spec.duration_s > 3600.0)
    fail("duration_s: expected a length in seconds in (0, 3600], got " + num(spec.duration_s));
  if (spec.repeat < 1 || spec.repeat > 1000) fail("repeat: expected 1 to 1000, got " + std::to_string(spec.repeat));
  if (auto err = validate(spec.array, 1)) fail("array: " + *err);
  const RoomSpec& r = spec.room;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(r.size[static_cast<size_t>(i)]) || r.size[static_cast<size_t>(i)] <= 0.0)
      fail("room.size: expected three positive lengths in metres, got " + room_text(r.size));
  if (r.absorption && r.rt60) fail("room: give either rt60 or absorption, not both");
  if (!r.anechoic && !r.absorption && !r.rt60)
    fail("room: give rt60 (seconds) or absorption (per wall), or anechoic: true");
  if (r.absorption) {
    ShoeboxRoom room{r.size, *r.absorption};
    if (auto err = validate(room)) fail("room.absorption: " + *err);
    if (!r.anechoic && mean_absorption(room) <= 0.0 && r.max_order < 0)
      fail(
          "room.absorption: no wall absorbs anything, so the reverberation never ends; give some absorption or a "
          "max_order");
  }
  if (r.rt60 && (!std::isfinite(*r.rt60) || *r.rt60 <= 0.0))
    fail("room.rt60: expected a positive time in seconds, got " + num(*r.rt60));
  if (r.rt60 && !r.anechoic) {
    const double a = sabine_absorption(r.size, *r.rt60, spec.array.speed_of_sound);
    if (a >= 1.0) {
      fail("room.rt60: " + num(*r.rt60) + " s is unreachable in a " + room_text(r.size) +
           " room: Sabine's formula needs a mean absorption of " + num3(a) + " (above 1); the shortest it allows is " +
           num3(*r.rt60 * a) + " s. Ask for more, or make the room larger");
    }
  }
  for (double w : r.absorption_weights)
    if (!std::isfinite(w) || w <= 0.0) fail("room.absorption_weights: expected six positive numbers");
  if (r.max_order < -1) fail("room.max_order: expected -1 (no limit) or a number of reflections >= 0");

  const auto mics = mic_positions(spec);
  for (size_t m = 0; m < mics.size(); ++m) {
    if (!inside(r.size, mics[m])) {
      fail("array: mic " + std::to_string(m) + " at " + to_string(mics[m]) + " is outside the room " +
           room_text(r.size) + " (array_position " + to_string(spec.array_position) + ", yaw " +
           num(spec.array_yaw_deg) + " deg)");
    }
  }
  if (spec.sources.empty()) fail("sources: a scene needs at least one source");
  std::set<std::string> ids;
  int targets = 0;
  for (size_t i = 0; i < spec.sources.size(); ++i) {
    const SourceSpec& s = spec.sources[i];
    const std::string who = source_name(spec, i);
    if (!safe_id(s.id)) fail(who + ": id must be 1-64 letters, digits, '_' or '-' (it names the reference files)");
    if (!ids.insert(s.id).second) fail(who + ": id used twice");
    if (s.role == "target") {
      ++targets;
    } else if (s.role != "interferer") {
      fail(who + ": role must be 'target' or 'interferer', got '" + s.role + "'");
    }
    if (!is_known_class(s.cls)) {
      fail(who + ": unknown class '" + s.cls + "' (known: speech, " + join(urban_classes()) + ", " +
           join(test_classes()) + ")");
    }
    if (s.cls == "speech" && !is_speech_voice(s.voice)) {
      fail(who + ": unknown voice '" + s.voice + "' (known: " + speech_voice_names() + ")");
    }
    if (s.azimuth.empty()) fail(who + ": azimuth: expected degrees or [[t, degrees], ...] knots");
    for (size_t k = 0; k < s.azimuth.size(); ++k) {
      if (!std::isfinite(s.azimuth[k].t) || !std::isfinite(s.azimuth[k].deg))
        fail(who + ": azimuth knots must be finite");
      if (k > 0 && s.azimuth[k].t < s.azimuth[k - 1].t) fail(who + ": azimuth knot times must not decrease");
    }
    if (!std::isfinite(s.distance) || s.distance < 0.1)
      fail(who + ": distance: expected at least 0.1 m, got " + num(s.distance));
    if (!std::isfinite(s.height)) fail(who + ": height: expected metres");
    if (!std::isfinite(s.level_db) || std::abs(s.level_db) > 120) fail(who + ": level_db: expected a gain in dB");
    if (!(s.min_pause_s >= 0 && s.max_pause_s >= s.min_pause_s && s.max_pause_s < 60))
      fail(who + ": pauses: expected 0 <= min <= max < 60 s");
    if (!(s.start_s >= 0 && std::isfinite(s.start_s))) fail(who + ": start_s: expected seconds >= 0");
    if (s.honk_s && s.cls != "car_horn") fail(who + ": honk_s: only a car_horn has honks (class '" + s.cls + "')");
    if (s.honk_s && !(s.honk_s->first >= 0.05 && s.honk_s->second <= 30.0 && s.honk_s->first <= s.honk_s->second))
      fail(who + ": honk_s: expected [min, max] seconds with 0.05 <= min <= max <= 30");
    if (s.end_s != -1.0 && !(s.end_s > s.start_s)) fail(who + ": end_s: expected -1 (the end) or a time after start_s");
    for (double t : check_times(s, spec.duration_s)) {
      const Vec3 p = source_position(spec, s, t);
      if (!inside(r.size, p)) {
        fail(who + ": at t = " + num(t) + " s its position " + to_string(p) + " (azimuth " +
             num(azimuth_at(s.azimuth, t)) + " deg, distance " + num(s.distance) + " m, height " + num(s.height) +
             " m from the array at " + to_string(spec.array_position) + ") is outside the room " + room_text(r.size));
      }
      for (size_t m = 0; m < mics.size(); ++m)
        if (norm(p - mics[m]) < 0.05)
          fail(who + ": closer than 5 cm to mic " + std::to_string(m) + " at t = " + num(t) + " s");
    }
  }
  if (targets > 1) fail("sources: at most one source may have role 'target'");
  const DiffuseNoiseSpec& d = spec.diffuse;
  if (d.type != "none" && d.type != "white" && d.type != "pink" && d.type != "babble")
    fail("noise.diffuse.type: expected none, white, pink or babble, got '" + d.type + "'");
  if (d.type != "none" && !std::isfinite(d.snr_db)) fail("noise.diffuse.snr_db: expected dB");
  if (d.type == "babble") {
    if (d.babble_talkers < 1 || d.babble_talkers > 64) fail("noise.diffuse.talkers: expected 1 to 64");
    for (const auto& v : d.babble_voices)
      if (!is_speech_voice(v))
        fail("noise.diffuse.voices: unknown voice '" + v + "' (known: " + speech_voice_names() + ")");
  }
  if (spec.sensor_snr_db && !std::isfinite(*spec.sensor_snr_db)) fail("noise.sensor_snr_db: expected dB");
  if (spec.speech_subset != "all" && spec.speech_subset != "train" && spec.speech_subset != "validation")
    fail("speech_subset: expected all, train or validation, got '" + spec.speech_subset + "'");
  if (spec.render.moving_hop < 64 || spec.render.moving_hop > 65536)
    fail("render.moving_hop: expected 64 to 65536 samples");
  if (spec.render.moving_late_hop < spec.render.moving_hop || spec.render.moving_late_hop > 262144)
    fail("render.moving_late_hop: expected moving_hop to 262144 samples");
  if (!(spec.render.moving_early_s >= 0.0 && spec.render.moving_early_s <= 1.0))
    fail("render.moving_early_s: expected 0 to 1 s");
  if (spec.render.sinc_half_width < 4 || spec.render.sinc_half_width > 256)
    fail("render.sinc_half_width: expected 4 to 256");
  if (!(spec.render.output_ceiling > 0 && spec.render.output_ceiling <= 1))
    fail("render.output_ceiling: expected (0, 1]");
}

RenderedScene render_scene(const SceneSpec& spec, const SignalProvider& provider, const ProgressFn& progress_fn) {
  validate_scene(spec);
  const ProgressStage progress{progress_fn};
  const int fs = spec.sample_rate;
  const size_t n = static_cast<size_t>(std::llround(spec.duration_s * fs));
  const size_t ns = spec.sources.size();
  const auto mics = mic_positions(spec);
  const size_t nm = mics.size();

  RenderedScene out;
  out.spec = spec;
  out.sample_rate = fs;
  out.channels = static_cast<int>(nm);
  out.frames = n * static_cast<size_t>(spec.repeat);
  out.mic_positions = mics;

  // 1. Signals.
  progress("signals", 0.0);
  out.sources.resize(ns);
  std::vector<std::string> scene_voices;
  for (size_t i = 0; i < ns; ++i) {
    const SourceSpec& s = spec.sources[i];
    RenderedSource& rs = out.sources[i];
    rs.spec = s;
    rs.signal_seed = s.seed ? *s.seed : derived_seed(spec.seed, i, "signal");
    rs.moving = is_moving(s.azimuth);
    SourceSignal sig;
    if (s.cls == "white_noise") {
      sig.samples = white_noise(n, rs.signal_seed);
      scale(sig.samples, 0.1);
    } else if (s.cls == "pink_noise") {
      sig.samples = pink_noise(n, fs, rs.signal_seed);
      scale(sig.samples, 0.1);
    } else if (s.cls == "chirp") {
      sig.samples = chirp_train(n, fs);
    } else if (s.cls == "tone") {
      sig.samples = tone(n, fs, 1000.0);
    } else {
      if (!provider) throw SceneError(source_name(spec, i) + ": no signal provider for class '" + s.cls + "'");
      SignalRequest req{s.cls,          s.voice,       spec.duration_s, fs,
                        rs.signal_seed, s.min_pause_s, s.max_pause_s,   spec.speech_subset, s.honk_s};
      try {
        sig = provider(req);
      } catch (const SceneError&) {
        throw;
      } catch (const std::exception& e) {
        throw SceneError(source_name(spec, i) + " (" + s.cls + (s.voice.empty() ? "" : " " + s.voice) +
                         "): " + e.what());
      }
      if (s.cls == "speech" && !contains(scene_voices, s.voice)) scene_voices.push_back(s.voice);
    }
    if (sig.activity.empty() && !contains(urban_classes(), s.cls) && s.cls != "speech")
      sig.activity.push_back({0.0, spec.duration_s});
    sig.samples.resize(n, 0.0f);
    for (float v : sig.samples)
      if (!std::isfinite(v)) throw SceneError(source_name(spec, i) + ": the signal holds NaN or infinite samples");
    // Active window.
    const double end = s.end_s < 0 ? spec.duration_s : std::min(s.end_s, spec.duration_s);
    const size_t i0 = std::min(n, static_cast<size_t>(std::llround(s.start_s * fs)));
    const size_t i1 = std::min(n, static_cast<size_t>(std::llround(end * fs)));
    for (size_t k = 0; k < n; ++k)
      if (k < i0 || k >= i1) sig.samples[k] = 0.0f;
    std::vector<Interval> act;
    for (auto [a, b] : sig.activity) {
      a = std::max(a, s.start_s);
      b = std::min({b, end, spec.duration_s});
      if (b > a) act.push_back({a, b});
    }
    rs.activity = act;
    scale(sig.samples, std::pow(10.0, s.level_db / 20.0));
    rs.dry = std::move(sig.samples);
    rs.start_position = source_position(spec, s, 0.0);
    progress("signals", 0.15 * static_cast<double>(i + 1) / static_cast<double>(ns));
  }

  // 2. Room.
  ImageSourceOptions opt = rir_options(spec);
  out.room.size = spec.room.size;
  std::vector<Vec3> probes;
  for (const auto& s : spec.sources) probes.push_back(source_position(spec, s, 0.0));
  if (spec.room.anechoic) {
    out.room.absorption.fill(1.0);
  } else if (spec.room.rt60) {
    progress("rt60", 0.15);
    Rt60FitOptions fit = spec.render.rt60_fit;
    fit.weights = spec.room.absorption_weights;
    Rt60Fit f;
    try {
      f = fit_absorption_to_rt60(spec.room.size, *spec.room.rt60, probes, mics[0], opt, fit);
    } catch (const SceneError& e) {
      throw SceneError(std::string("room.rt60: ") + e.what());
    }
    out.room.absorption = f.absorption;
    out.rt60_target = spec.room.rt60;
    out.rt60_measured = f.measured;
    out.rt60_iterations = f.iterations;
  } else {
    out.room.absorption = *spec.room.absorption;
    out.rt60_measured = measure_decay_energy(probe_energy(out.room, probes, mics[0], opt), fs);
  }
  if (!spec.room.anechoic && std::isfinite(out.rt60_measured.rt60())) {
    // Responses long enough for the decay measured (60 dB and a margin), not Sabine's guess.
    double direct = 0.0;
    for (const auto& s : spec.sources) {
      for (const Vec3& m : mics) {
        for (double t : check_times(s, spec.duration_s))
          direct = std::max(direct, norm(source_position(spec, s, t) - m));
      }
    }
    opt.length_s = direct / opt.speed_of_sound + 1.15 * out.rt60_measured.rt60();
  }
  out.sabine_rt60 = spec.room.anechoic ? 0.0 : sabine_rt60(out.room, opt.speed_of_sound);
  out.eyring_rt60 = spec.room.anechoic ? 0.0 : eyring_rt60(out.room, opt.speed_of_sound);
  progress("rt60", 0.25);

  // 3. Sources through the room.
  std::vector<std::vector<float>> mix(nm, std::vector<float>(n, 0.0f));
  std::vector<std::vector<std::vector<float>>> per_source(ns);  // [source][mic]
  for (size_t i = 0; i < ns; ++i) {
    const SourceSpec& s = spec.sources[i];
    RenderedSource& rs = out.sources[i];
    std::vector<std::vector<float>> y;
    if (!rs.moving) {
      const auto rirs = image_source_rirs(out.room, rs.start_position, mics, opt);
      const size_t l = rirs.empty() ? 0 : rirs[0].size();
      out.rir_length = std::max(out.rir_length, l);
      y = convolve(rs.dry, rirs, spec.repeat > 1 ? n + l - 1 : n);
    } else {
      // Two rates: the direct sound and early reflections (up to moving_early_s after the
      // latest direct sound) follow every moving_hop; the late tail every moving_late_hop.
      std::vector<Vec3> path;
      for (double t : check_times(s, spec.duration_s)) path.push_back(source_position(spec, s, t));
      const size_t l = rir_length_samples(out.room, path, mics, opt);
      out.rir_length = std::max(out.rir_length, l);
      const size_t pad = static_cast<size_t>(opt.sinc_half_width) + 2;
      double direct = 0.0;
      for (const Vec3& p : path)
        for (const Vec3& m : mics) direct = std::max(direct, norm(p - m));
      ImageSourceOptions early = opt, late = opt;
      early.part = ImagePart::early;
      late.part = ImagePart::late;
      early.split_distance = late.split_distance = direct + opt.speed_of_sound * spec.render.moving_early_s;
      const size_t le = std::min(
          l, static_cast<size_t>(std::ceil((early.split_distance + 0.5 * early.split_ramp) / opt.speed_of_sound * fs)) +
                 pad);
      early.length_s = static_cast<double>(le - pad) / fs;
      late.length_s = static_cast<double>(l - pad) / fs;
      const bool two_rates = !spec.room.anechoic && le < l;
      if (!two_rates) early.part = ImagePart::all;
      const size_t out_len = spec.repeat > 1 ? n + l - 1 : n;
      const size_t hop = spec.render.moving_hop, late_hop = spec.render.moving_late_hop;
      const double steps =
          static_cast<double>((n + hop - 1) / hop + 1) + (two_rates ? (n + late_hop - 1) / late_hop + 1 : 0);
      double done = 0.0;
      auto responses = [&](const ImageSourceOptions& o, size_t h, size_t len) {
        return [&, h, len](size_t b) {
          const double t = static_cast<double>(b * h) / fs;
          auto rirs = image_source_rirs(out.room, source_position(spec, s, t), mics, o);
          for (auto& r : rirs) r.resize(len, 0.0f);
          done += 1.0;
          progress("sources", 0.25 + 0.65 * (static_cast<double>(i) + done / steps) / static_cast<double>(ns));
          return rirs;
        };
      };
      y = convolve_time_varying(rs.dry, hop, nm, le, responses(early, hop, le), out_len);
      if (two_rates) {
        const auto tail = convolve_time_varying(rs.dry, late_hop, nm, l, responses(late, late_hop, l), out_len);
        for (size_t m = 0; m < nm; ++m)
          for (size_t k = 0; k < out_len; ++k) y[m][k] += tail[m][k];
      }
    }
    if (spec.repeat > 1)
      for (auto& ch : y) wrap_to_period(ch, n);
    for (size_t m = 0; m < nm; ++m)
      for (size_t k = 0; k < n; ++k) mix[m][k] += y[m][k];
    per_source[i] = std::move(y);
    progress("sources", 0.25 + 0.65 * static_cast<double>(i + 1) / static_cast<double>(ns));
  }

  // 4. Noise, relative to the reference.
  int target = -1;
  for (size_t i = 0; i < ns; ++i)
    if (spec.sources[i].role == "target") target = static_cast<int>(i);
  double ref = 0.0;
  if (target >= 0) {
    out.snr_reference = "the target's image at mic0, mean power over its activity intervals";
    ref = mean_power(per_source[static_cast<size_t>(target)][0], out.sources[static_cast<size_t>(target)].activity, fs);
  } else {
    out.snr_reference = "the sum of the source images at mic0, mean power over the scene";
    ref = mean_power(mix[0], {}, fs);
  }
  std::vector<std::vector<float>> diffuse, sensor;
  if (spec.diffuse.type != "none" || spec.sensor_snr_db) {
    if (!(ref > 0.0)) throw SceneError("noise: cannot set an SNR: the reference (" + out.snr_reference + ") is silent");
  }
  if (spec.diffuse.type != "none") {
    progress("diffuse noise", 0.9);
    std::vector<std::vector<float>> ind(nm);
    for (size_t m = 0; m < nm; ++m) {
      const uint64_t seed = derived_seed(spec.seed, m, "diffuse");
      if (spec.diffuse.type == "white") {
        ind[m] = white_noise(n, seed);
      } else if (spec.diffuse.type == "pink") {
        ind[m] = pink_noise(n, fs, seed);
      } else {
        const auto& voices = spec.diffuse.babble_voices.empty() ? scene_voices : spec.diffuse.babble_voices;
        if (voices.empty()) throw SceneError("noise.diffuse: babble needs voices (set noise.diffuse.voices)");
        if (!provider) throw SceneError("noise.diffuse: babble needs a speech provider");
        ind[m].assign(n, 0.0f);
        for (int k = 0; k < spec.diffuse.babble_talkers; ++k) {
          SignalRequest req{"speech",
                            voices[static_cast<size_t>(k) % voices.size()],
                            spec.duration_s,
                            fs,
                            derived_seed(seed, static_cast<size_t>(k), "babble"),
                            0.05,
                            0.4,
                            spec.speech_subset,
                            std::nullopt};
          SourceSignal sig;
          try {
            sig = provider(req);
          } catch (const std::exception& e) {
            throw SceneError(std::string("noise.diffuse (babble): ") + e.what());
          }
          sig.samples.resize(n, 0.0f);
          for (size_t t = 0; t < n; ++t) ind[m][t] += sig.samples[t];
        }
        double p = 0.0;
        for (float v : ind[m]) p += static_cast<double>(v) * v;
        p /= static_cast<double>(n);
        if (p > 0) scale(ind[m], 1.0 / std::sqrt(p));
      }
    }
    diffuse = impose_diffuse_coherence(ind, mics, spec.array.speed_of_sound, fs);
    const double p = channels_power(diffuse);
    const double want = ref / std::pow(10.0, spec.diffuse.snr_db / 10.0);
    for (auto& ch : diffuse) scale(ch, p > 0 ? std::sqrt(want / p) : 0.0);
    out.diffuse_power = want;
  }
  if (spec.sensor_snr_db) {
    const double want = ref / std::pow(10.0, *spec.sensor_snr_db / 10.0);
    for (size_t m = 0; m < nm; ++m) {
      sensor.push_back(white_noise(n, derived_seed(spec.seed, m, "sensor")));
      scale(sensor.back(), std::sqrt(want));
    }
    out.sensor_power = want;
  }

  // 5. Output gain, then the mixture from the scaled parts.
  double peak = 0.0;
  for (size_t m = 0; m < nm; ++m) {
    for (size_t k = 0; k < n; ++k) {
      double v = mix[m][k];
      if (!diffuse.empty()) v += diffuse[m][k];
      if (!sensor.empty()) v += sensor[m][k];
      peak = std::max(peak, std::abs(v));
    }
  }
  const double g = peak > spec.render.output_ceiling ? spec.render.output_ceiling / peak : 1.0;
  out.output_gain = g;
  out.reference_power = ref * g * g;
  out.diffuse_power *= g * g;
  out.sensor_power *= g * g;
  for (auto& ch : mix) std::fill(ch.begin(), ch.end(), 0.0f);
  for (size_t i = 0; i < ns; ++i) {
    for (size_t m = 0; m < nm; ++m) {
      scale(per_source[i][m], g);
      for (size_t k = 0; k < n; ++k) mix[m][k] += per_source[i][m][k];
    }
    scale(out.sources[i].dry, g);
  }
  for (auto* part : {&diffuse, &sensor}) {
    for (size_t m = 0; m < part->size(); ++m) {
      scale((*part)[m], g);
      for (size_t k = 0; k < n; ++k) mix[m][k] += (*part)[m][k];
    }
  }

  // 6. The whole scene: the period repeated, with the truth.
  const int rep = spec.repeat;
  out.mixture.resize(out.frames * nm);
  for (int r = 0; r < rep; ++r)
    for (size_t k = 0; k < n; ++k)
      for (size_t m = 0; m < nm; ++m) out.mixture[(static_cast<size_t>(r) * n + k) * nm + m] = mix[m][k];
  const double period = static_cast<double>(n) / fs;
  const double total = period * rep;
  for (size_t i = 0; i < ns; ++i) {
    RenderedSource& rs = out.sources[i];
    rs.image = tile(per_source[i][0], rep);
    rs.dry = tile(rs.dry, rep);
    std::vector<Interval> act;
    for (int r = 0; r < rep; ++r)
      for (auto [a, b] : rs.activity) act.push_back({a + r * period, b + r * period});
    rs.activity = act;
    if (!rs.moving) {
      const double th = wrap180(spec.sources[i].azimuth.front().deg);
      rs.azimuth = {{0.0, th}, {total, th}};
    } else {
      const auto one = truth_knots(spec.sources[i].azimuth, period);
      for (int r = 0; r < rep; ++r) {
        for (size_t k = 0; k < one.size(); ++k) {
          AzimuthKnot p = one[k];
          p.t += r * period;
          if (k + 1 == one.size() && r + 1 < rep) p.t -= 1.0 / fs;  // the jump back to the start
          rs.azimuth.push_back(p);
        }
      }
    }
  }
  progress("rendered", 1.0);
  return out;
}

}  // namespace masa::sim
