#include "masa/scenes/sim_scene.hpp"

#include <sndfile.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "masa/audio_io/wav_file.hpp"
#include "masa/dsp/resampler.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/scenes/temp_dirs.hpp"
#include "masa/speech_corpus/speech_corpus.hpp"
#include "masa/urban_sounds/urban_sounds.hpp"

namespace masa::scenes {

namespace fs = std::filesystem;
using rt::ConfigError;

namespace {

// ---- YAML helpers: errors name the file, the line and the field. ----

struct Ctx {
  std::string source;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& what) const {
    std::string where = source;
    if (n.IsDefined() && n.Mark().line >= 0) where += ":" + std::to_string(n.Mark().line + 1);
    throw ConfigError(where + ": " + field + ": " + what);
  }
  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "expected a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
      return v;
    } catch (const YAML::Exception&) {
      fail(n, field, "expected a number, got '" + n.Scalar() + "'");
    }
  }
  int integer(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (v != std::floor(v) || std::abs(v) > 1e9) fail(n, field, "expected a whole number, got '" + n.Scalar() + "'");
    return static_cast<int>(v);
  }
  uint64_t seed(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "expected a seed (a whole number >= 0)");
    try {
      return n.as<uint64_t>();
    } catch (const YAML::Exception&) {
      fail(n, field, "expected a seed (a whole number >= 0), got '" + n.Scalar() + "'");
    }
  }
  bool boolean(const YAML::Node& n, const std::string& field) const {
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, field, "expected true or false");
    }
  }
  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "expected text");
    return n.Scalar();
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& field, size_t count) const {
    if (!n.IsSequence() || (count > 0 && n.size() != count))
      fail(n, field,
           count > 0 ? "expected a list of " + std::to_string(count) + " numbers" : "expected a list of numbers");
    std::vector<double> v;
    for (size_t i = 0; i < n.size(); ++i) v.push_back(number(n[i], field + "[" + std::to_string(i) + "]"));
    return v;
  }
  std::vector<std::string> texts(const YAML::Node& n, const std::string& field) const {
    if (n.IsScalar()) return {n.Scalar()};
    if (!n.IsSequence()) fail(n, field, "expected a list of names");
    std::vector<std::string> v;
    for (size_t i = 0; i < n.size(); ++i) v.push_back(text(n[i], field + "[" + std::to_string(i) + "]"));
    return v;
  }
  sim::Range range(const YAML::Node& n, const std::string& field) const {
    if (n.IsScalar()) {
      const double v = number(n, field);
      return {v, v};
    }
    const auto v = numbers(n, field, 2);
    if (v[0] > v[1]) fail(n, field, "expected [min, max] with min <= max");
    return {v[0], v[1]};
  }
  // Refuses fields not in `known` (catches typos).
  void only(const YAML::Node& map, const std::string& field, std::initializer_list<const char*> known) const {
    if (!map.IsMap()) fail(map, field, "expected a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      bool ok = false;
      for (const char* k : known) ok = ok || key == k;
      if (!ok) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(kv.first, field.empty() ? key : field + "." + key, "unknown field (known: " + list + ")");
      }
    }
  }
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw ConfigError(p.string() + ": cannot read the scene file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}


std::vector<sim::AzimuthKnot> parse_azimuth(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (n.IsScalar()) return {{0.0, c.number(n, field)}};
  if (!n.IsSequence() || n.size() == 0)
    c.fail(n, field, "expected degrees, or [[t, degrees], ...] knots for a moving source");
  std::vector<sim::AzimuthKnot> k;
  for (size_t i = 0; i < n.size(); ++i) {
    const auto v = c.numbers(n[i], field + "[" + std::to_string(i) + "]", 2);
    k.push_back({v[0], v[1]});
  }
  return k;
}

sim::SourceSpec parse_source(const Ctx& c, const YAML::Node& n, const std::string& field, size_t index) {
  c.only(n, field,
         {"id", "role", "class", "voice", "azimuth", "distance", "height", "level_db", "pauses", "start_s", "end_s",
          "seed", "honk_s"});
  sim::SourceSpec s;
  s.id = n["id"] ? c.text(n["id"], field + ".id") : "source" + std::to_string(index);
  if (n["role"]) s.role = c.text(n["role"], field + ".role");
  if (n["class"]) s.cls = c.text(n["class"], field + ".class");
  if (n["voice"]) s.voice = c.text(n["voice"], field + ".voice");
  if (!n["azimuth"]) c.fail(n, field + ".azimuth", "missing (degrees, or [[t, degrees], ...])");
  s.azimuth = parse_azimuth(c, n["azimuth"], field + ".azimuth");
  if (!n["distance"]) c.fail(n, field + ".distance", "missing (horizontal metres from the array centre)");
  s.distance = c.number(n["distance"], field + ".distance");
  if (n["height"]) s.height = c.number(n["height"], field + ".height");
  if (n["level_db"]) s.level_db = c.number(n["level_db"], field + ".level_db");
  if (n["pauses"]) {
    const auto p = c.range(n["pauses"], field + ".pauses");
    s.min_pause_s = p.first;
    s.max_pause_s = p.second;
  }
  if (n["start_s"]) s.start_s = c.number(n["start_s"], field + ".start_s");
  if (n["end_s"]) s.end_s = c.number(n["end_s"], field + ".end_s");
  if (n["seed"]) s.seed = c.seed(n["seed"], field + ".seed");
  if (n["honk_s"]) {
    const auto h = c.range(n["honk_s"], field + ".honk_s");
    s.honk_s = std::pair{h.first, h.second};
  }
  if (s.cls == "speech" && s.voice.empty())
    c.fail(n, field + ".voice", "missing: speech needs a voice (en, es, fr, it, ru)");
  return s;
}

sim::RandomSceneOptions parse_random(const Ctx& c, const YAML::Node& n, sim::RandomSceneOptions o) {
  if (!n) return o;
  c.only(n, "random",
         {"duration_s",
          "voices",
          "speech_subset",
          "room_size",
          "rt60",
          "anechoic_probability",
          "array_height",
          "wall_margin",
          "distance",
          "height",
          "speech_interferers",
          "urban_probability",
          "urban_classes",
          "interferer_level_db",
          "urban_level_db",
          "min_separation_deg",
          "moving_probability",
          "moving_sweep_deg",
          "diffuse_probability",
          "diffuse_types",
          "diffuse_snr_db",
          "sensor_snr_db"});
  const std::string f = "random.";
  if (n["duration_s"]) o.duration_s = c.number(n["duration_s"], f + "duration_s");
  if (n["voices"]) o.voices = c.texts(n["voices"], f + "voices");
  if (n["speech_subset"]) o.speech_subset = c.text(n["speech_subset"], f + "speech_subset");
  if (n["room_size"]) {
    const YAML::Node r = n["room_size"];
    if (!r.IsSequence() || r.size() != 3)
      c.fail(r, f + "room_size", "expected [[xmin, xmax], [ymin, ymax], [zmin, zmax]]");
    for (size_t a = 0; a < 3; ++a) o.room_size[a] = c.range(r[a], f + "room_size[" + std::to_string(a) + "]");
  }
  auto rng = [&](const char* key, sim::Range& dst) {
    if (n[key]) dst = c.range(n[key], f + key);
  };
  auto num = [&](const char* key, double& dst) {
    if (n[key]) dst = c.number(n[key], f + key);
  };
  rng("rt60", o.rt60);
  num("anechoic_probability", o.anechoic_probability);
  rng("array_height", o.array_height);
  num("wall_margin", o.wall_margin);
  rng("distance", o.distance);
  rng("height", o.height);
  if (n["speech_interferers"]) {
    const auto r = c.range(n["speech_interferers"], f + "speech_interferers");
    o.speech_interferers = {static_cast<int>(r.first), static_cast<int>(r.second)};
  }
  num("urban_probability", o.urban_probability);
  if (n["urban_classes"]) o.urban_classes = c.texts(n["urban_classes"], f + "urban_classes");
  rng("interferer_level_db", o.interferer_level_db);
  rng("urban_level_db", o.urban_level_db);
  num("min_separation_deg", o.min_separation_deg);
  num("moving_probability", o.moving_probability);
  rng("moving_sweep_deg", o.moving_sweep_deg);
  num("diffuse_probability", o.diffuse_probability);
  if (n["diffuse_types"]) o.diffuse_types = c.texts(n["diffuse_types"], f + "diffuse_types");
  rng("diffuse_snr_db", o.diffuse_snr_db);
  rng("sensor_snr_db", o.sensor_snr_db);
  for (const double p : {o.anechoic_probability, o.urban_probability, o.moving_probability, o.diffuse_probability})
    if (p < 0 || p > 1) c.fail(n, "random", "probabilities must be in [0, 1]");
  return o;
}

void parse_render(const Ctx& c, const YAML::Node& n, sim::RenderOptions& r) {
  c.only(n, "render",
         {"sinc_half_width", "moving_hop", "moving_late_hop", "moving_early_s", "output_ceiling", "max_images"});
  if (n["sinc_half_width"]) r.sinc_half_width = c.integer(n["sinc_half_width"], "render.sinc_half_width");
  if (n["moving_hop"]) r.moving_hop = static_cast<size_t>(std::max(0, c.integer(n["moving_hop"], "render.moving_hop")));
  if (n["moving_late_hop"])
    r.moving_late_hop = static_cast<size_t>(std::max(0, c.integer(n["moving_late_hop"], "render.moving_late_hop")));
  if (n["moving_early_s"]) r.moving_early_s = c.number(n["moving_early_s"], "render.moving_early_s");
  if (n["output_ceiling"]) r.output_ceiling = c.number(n["output_ceiling"], "render.output_ceiling");
  if (n["max_images"]) r.max_images = c.number(n["max_images"], "render.max_images");
}

}  // namespace

std::vector<std::string> available_scenes(const fs::path& data_dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(data_dir / "configs" / "scenes", ec))
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

sim::SceneSpec parse_scene_spec(const std::string& text, const std::string& source, const fs::path& data_dir,
                                const SceneSpecOptions& options) {
  const Ctx c{source};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg + ")");
  }
  if (!root.IsMap()) c.fail(root, "(top level)", "expected a mapping (see docs/scene_format.md)");
  c.only(root, "",
         {"description", "generator", "name", "seed", "duration_s", "repeat", "sample_rate", "array", "array_position",
          "array_yaw_deg", "speech_subset", "room", "noise", "sources", "render", "random"});
  const std::string name = root["name"] ? c.text(root["name"], "name") : fs::path(source).stem().string();
  const uint64_t seed = options.seed ? *options.seed : (root["seed"] ? c.seed(root["seed"], "seed") : 1);
  if (root["sample_rate"] && c.integer(root["sample_rate"], "sample_rate") != 48000)
    c.fail(root["sample_rate"], "sample_rate", "scenes are made at 48000 Hz (the capture rate)");
  ArrayGeometry array;
  {
    const std::string a = root["array"] ? c.text(root["array"], "array") : "aira3";
    try {
      array = rt::load_array(a, data_dir);
    } catch (const ConfigError& e) {
      c.fail(root["array"], "array", e.what());
    }
  }

  sim::SceneSpec s;
  const std::string generator = root["generator"] ? c.text(root["generator"], "generator") : "fixed";
  if (generator == "random") {
    for (const char* k : {"room", "sources", "noise", "array_position", "array_yaw_deg", "duration_s"})
      if (root[k]) c.fail(root[k], k, "a random scene draws this; set its range under random: instead");
    sim::RandomSceneOptions o;
    o.array = array;
    o = parse_random(c, root["random"], o);
    if (!options.voices.empty()) o.voices = options.voices;
    try {
      s = sim::random_scene(o, seed);
    } catch (const sim::SceneError& e) {
      c.fail(root["random"], "random", e.what());
    }
  } else if (generator == "fixed") {
    if (root["random"]) c.fail(root["random"], "random", "only for generator: random");
    if (!options.voices.empty()) throw ConfigError(source + ": --voices applies to random scenes only");
    s.array = array;
    s.seed = seed;
    s.duration_s = root["duration_s"] ? c.number(root["duration_s"], "duration_s") : 10.0;
    if (root["array_position"]) {
      const auto p = c.numbers(root["array_position"], "array_position", 3);
      s.array_position = {p[0], p[1], p[2]};
    } else {
      c.fail(root, "array_position", "missing ([x, y, z] of the array centre in room coordinates, metres)");
    }
    if (root["array_yaw_deg"]) s.array_yaw_deg = c.number(root["array_yaw_deg"], "array_yaw_deg");
    const YAML::Node room = root["room"];
    if (!room) c.fail(root, "room", "missing (size and rt60, absorption or anechoic)");
    c.only(room, "room", {"size", "rt60", "absorption", "absorption_weights", "max_order", "anechoic"});
    if (!room["size"]) c.fail(room, "room.size", "missing ([Lx, Ly, Lz] in metres)");
    const auto size = c.numbers(room["size"], "room.size", 3);
    s.room.size = {size[0], size[1], size[2]};
    if (room["rt60"]) s.room.rt60 = c.number(room["rt60"], "room.rt60");
    if (room["absorption"]) {
      sim::WallArray a{};
      if (room["absorption"].IsScalar()) {
        a.fill(c.number(room["absorption"], "room.absorption"));
      } else {
        const auto v = c.numbers(room["absorption"], "room.absorption", 6);
        std::copy(v.begin(), v.end(), a.begin());
      }
      s.room.absorption = a;
    }
    if (room["absorption_weights"]) {
      const auto v = c.numbers(room["absorption_weights"], "room.absorption_weights", 6);
      std::copy(v.begin(), v.end(), s.room.absorption_weights.begin());
    }
    if (room["max_order"]) s.room.max_order = c.integer(room["max_order"], "room.max_order");
    if (room["anechoic"]) s.room.anechoic = c.boolean(room["anechoic"], "room.anechoic");
    if (const YAML::Node noise = root["noise"]) {
      c.only(noise, "noise", {"diffuse", "sensor_snr_db"});
      if (const YAML::Node d = noise["diffuse"]) {
        c.only(d, "noise.diffuse", {"type", "snr_db", "talkers", "voices"});
        s.diffuse.type = d["type"] ? c.text(d["type"], "noise.diffuse.type") : "pink";
        if (s.diffuse.type != "none" && !d["snr_db"]) c.fail(d, "noise.diffuse.snr_db", "missing (dB)");
        if (d["snr_db"]) s.diffuse.snr_db = c.number(d["snr_db"], "noise.diffuse.snr_db");
        if (d["talkers"]) s.diffuse.babble_talkers = c.integer(d["talkers"], "noise.diffuse.talkers");
        if (d["voices"]) s.diffuse.babble_voices = c.texts(d["voices"], "noise.diffuse.voices");
      }
      if (noise["sensor_snr_db"] && !noise["sensor_snr_db"].IsNull())
        s.sensor_snr_db = c.number(noise["sensor_snr_db"], "noise.sensor_snr_db");
    }
    const YAML::Node src = root["sources"];
    if (!src || !src.IsSequence() || src.size() == 0) c.fail(root, "sources", "missing (a list of sources)");
    for (size_t i = 0; i < src.size(); ++i)
      s.sources.push_back(parse_source(c, src[i], "sources[" + std::to_string(i) + "]", i));
  } else {
    c.fail(root["generator"], "generator", "expected fixed or random, got '" + generator + "'");
  }
  s.name = name;
  s.seed = seed;
  if (root["repeat"]) s.repeat = c.integer(root["repeat"], "repeat");
  if (root["speech_subset"]) s.speech_subset = c.text(root["speech_subset"], "speech_subset");
  if (root["render"]) parse_render(c, root["render"], s.render);
  try {
    sim::validate_scene(s);
  } catch (const sim::SceneError& e) {
    throw ConfigError(source + ": " + e.what());
  }
  return s;
}

fs::path scene_spec_path(const std::string& name_or_path, const fs::path& data_dir) {
  fs::path p(name_or_path);
  if (p.has_extension() || p.has_parent_path()) return p;
  return data_dir / "configs" / "scenes" / (name_or_path + ".yaml");
}

sim::SceneSpec load_scene_spec(const std::string& name_or_path, const fs::path& data_dir,
                               const SceneSpecOptions& options) {
  const fs::path p = scene_spec_path(name_or_path, data_dir);
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    std::string known;
    for (const auto& n : available_scenes(data_dir)) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError("unknown scene '" + name_or_path + "' (no " + p.string() + "); presets: " + known);
  }
  return parse_scene_spec(read_file(p), p.string(), data_dir, options);
}

namespace {

nlohmann::json vec(sim::Vec3 p) { return {p.x, p.y, p.z}; }

nlohmann::json nullable(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Float WAV without libsndfile's PEAK chunk (it holds a timestamp).
void write_float_wav(const fs::path& path, int rate, int channels, const float* data, size_t frames) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  if (f == nullptr) throw audio_io::AudioFileError(path.string() + ": cannot write (" + sf_strerror(nullptr) + ")");
  sf_command(f, SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
  const sf_count_t n = sf_writef_float(f, data, static_cast<sf_count_t>(frames));
  const int rc = sf_close(f);
  if (n != static_cast<sf_count_t>(frames) || rc != 0) throw audio_io::AudioFileError(path.string() + ": write failed");
}

void write_mono(const fs::path& path, int rate, const std::vector<float>& x) {
  write_float_wav(path, rate, 1, x.data(), x.size());
}

}  // namespace

nlohmann::json scene_truth(const sim::RenderedScene& r) {
  const sim::SceneSpec& s = r.spec;
  nlohmann::json j;
  j["format"] = 1;
  j["generator"] = "masa sim";
  j["preset"] = s.name;
  j["seed"] = s.seed;
  j["sample_rate"] = r.sample_rate;
  j["duration_s"] = r.duration_s();
  j["repeat"] = s.repeat;
  j["period_s"] = r.duration_s() / s.repeat;
  j["array"] = {{"name", s.array.name}, {"speed_of_sound", s.array.speed_of_sound}, {"mics", nlohmann::json::array()}};
  for (const auto& m : s.array.mics) j["array"]["mics"].push_back({m.x, m.y, m.z});
  j["array_position"] = vec(s.array_position);
  j["directions_from"] = "array_centre";
  j["render_version"] = sim::kSceneRenderVersion;
  j["array_yaw_deg"] = s.array_yaw_deg;
  j["mic_positions"] = nlohmann::json::array();
  for (const auto& m : r.mic_positions) j["mic_positions"].push_back(vec(m));
  nlohmann::json room;
  room["size"] = {s.room.size[0], s.room.size[1], s.room.size[2]};
  room["rt60_target"] = r.rt60_target ? nlohmann::json(*r.rt60_target) : nlohmann::json(nullptr);
  room["rt60_measured"] = nullable(r.rt60_measured.rt60());
  room["t20_measured"] = nullable(r.rt60_measured.t20);
  room["t30_measured"] = nullable(r.rt60_measured.t30);
  room["edt_measured"] = nullable(r.rt60_measured.edt);
  room["rt60_measured_at"] = "mic0, energy summed over the responses from every source's start position";
  room["sabine_rt60"] = s.room.anechoic ? nlohmann::json(nullptr) : nullable(r.sabine_rt60);
  room["eyring_rt60"] = s.room.anechoic ? nlohmann::json(nullptr) : nullable(r.eyring_rt60);
  room["absorption"] = r.room.absorption;
  room["walls"] = {"x0", "x1", "y0", "y1", "floor", "ceiling"};
  room["max_order"] = s.room.max_order;
  room["anechoic"] = s.room.anechoic;
  room["rir_length_s"] = static_cast<double>(r.rir_length) / r.sample_rate;
  j["room"] = room;
  nlohmann::json noise;
  noise["diffuse"] = {{"type", s.diffuse.type}};
  if (s.diffuse.type != "none") {
    noise["diffuse"]["snr_db"] = s.diffuse.snr_db;
    if (s.diffuse.type == "babble") noise["diffuse"]["talkers"] = s.diffuse.babble_talkers;
  }
  noise["sensor_snr_db"] = s.sensor_snr_db ? nlohmann::json(*s.sensor_snr_db) : nlohmann::json(nullptr);
  noise["snr_reference"] = r.snr_reference;
  j["noise"] = noise;
  j["output_gain"] = r.output_gain;
  j["speech_subset"] = s.speech_subset;
  j["sources"] = nlohmann::json::array();
  for (const auto& src : r.sources) {
    nlohmann::json o;
    o["id"] = src.spec.id;
    o["role"] = src.spec.role;
    o["class"] = src.spec.cls;
    if (src.spec.cls == "speech") o["voice"] = src.spec.voice;
    o["distance"] = src.spec.distance;
    o["height"] = src.spec.height;
    o["level_db"] = src.spec.level_db;
    if (src.spec.honk_s) o["honk_s"] = {src.spec.honk_s->first, src.spec.honk_s->second};
    o["moving"] = src.moving;
    o["azimuth"] = nlohmann::json::array();
    for (const auto& k : src.azimuth) o["azimuth"].push_back({k.t, k.deg});
    o["activity"] = nlohmann::json::array();
    for (const auto& [a, b] : src.activity) o["activity"].push_back({a, b});
    o["start_position"] = vec(src.start_position);
    o["signal_seed"] = src.signal_seed;
    j["sources"].push_back(o);
  }
  return j;
}

void write_scene_files(const sim::RenderedScene& r, const fs::path& dir) {
  fs::create_directories(dir / "refs");
  write_float_wav(dir / "mixture.wav", r.sample_rate, r.channels, r.mixture.data(), r.frames);
  for (const auto& src : r.sources) {
    const std::string base = (dir / "refs" / src.spec.id).string();
    write_mono(base + ".dry.48k.wav", r.sample_rate, src.dry);
    write_mono(base + ".image.48k.wav", r.sample_rate, src.image);
    write_mono(base + ".dry.16k.wav", 16000, dsp::resample(src.dry, r.sample_rate, 16000));
    write_mono(base + ".image.16k.wav", 16000, dsp::resample(src.image, r.sample_rate, 16000));
  }
  std::ofstream out(dir / "truth.json");
  out << scene_truth(r).dump(2) << "\n";
  if (!out) throw ConfigError((dir / "truth.json").string() + ": write failed");
}

SimResult simulate_scene(const SimRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path data = req.data_dir.empty() ? rt::default_data_dir() : req.data_dir;
  if (req.out.empty()) throw ConfigError("--out: missing (the scene directory to write)");
  check_destination(req.out, req.overwrite);
  const sim::SceneSpec spec = load_scene_spec(req.scene, data, req.spec_options);
  sim::RenderedScene scene;
  try {
    scene = sim::render_scene(spec, make_signal_provider(req.signals), [&](std::string_view stage, double f) {
      if (req.progress) req.progress(std::string(stage), f);
    });
  } catch (const sim::SceneError& e) {
    throw ConfigError(spec.name + ": " + e.what());
  } catch (const speech::CorpusError& e) {
    throw ConfigError(spec.name + ": " + e.what());
  }
  if (req.progress) req.progress("writing files", 1.0);
  TempDirBeside tmp(req.out);
  write_scene_files(scene, tmp.path());
  tmp.commit(req.out, req.overwrite);
  SimResult res;
  res.truth = scene_truth(scene);
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace masa::scenes
