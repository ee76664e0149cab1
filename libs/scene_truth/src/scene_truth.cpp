#include "masa/scene_truth/scene_truth.hpp"

#include <fstream>

namespace masa::scene {

namespace {

using nlohmann::json;

std::string text_field(const json& o, const char* key, const std::string& where) {
  if (!o.contains(key)) return "";
  if (!o[key].is_string()) throw TruthError(where + "." + key + " must be a string");
  return o[key].get<std::string>();
}

bool number_pair(const json& k) { return k.is_array() && k.size() == 2 && k[0].is_number() && k[1].is_number(); }

}  // namespace

const TruthSource* SceneTruth::target() const {
  for (const auto& s : sources)
    if (s.role == "target") return &s;
  return nullptr;
}

SceneTruth read_truth(const std::filesystem::path& path) {
  SceneTruth t;
  t.file = path;
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw TruthError(file + ": cannot read");
  try {
    t.document = json::parse(in);
  } catch (const json::exception& e) {
    throw TruthError(file + ": not valid JSON (" + e.what() + ")");
  }
  const json& d = t.document;
  if (!d.is_object()) throw TruthError(file + ": expected a JSON object");
  if (d.contains("duration_s") && d["duration_s"].is_number()) t.duration_s = d["duration_s"].get<double>();
  if (!d.contains("sources") || !d["sources"].is_array()) throw TruthError(file + ": field sources must be a list");
  for (size_t i = 0; i < d["sources"].size(); ++i) {
    const json& s = d["sources"][i];
    const std::string where = file + ": sources[" + std::to_string(i) + "]";
    if (!s.is_object()) throw TruthError(where + " must be an object");
    TruthSource src;
    src.id = text_field(s, "id", where);
    src.role = text_field(s, "role", where);
    src.cls = text_field(s, "class", where);
    const std::string named = file + ": sources[" + (src.id.empty() ? std::to_string(i) : src.id) + "]";
    if (s.contains("azimuth")) {
      if (!s["azimuth"].is_array()) throw TruthError(named + ".azimuth must be a list of [t, degrees]");
      for (const auto& k : s["azimuth"]) {
        if (!number_pair(k)) throw TruthError(named + ".azimuth entries must be [t, degrees]");
        src.azimuth.push_back({k[0].get<double>(), k[1].get<double>()});
      }
    }
    if (s.contains("activity")) {
      if (!s["activity"].is_array()) throw TruthError(named + ".activity must be a list of [t0, t1]");
      for (const auto& a : s["activity"]) {
        if (!number_pair(a)) throw TruthError(named + ".activity entries must be [t0, t1]");
        src.activity.emplace_back(a[0].get<double>(), a[1].get<double>());
      }
    }
    t.sources.push_back(std::move(src));
  }
  if (d.contains("array") && d["array"].is_object() && d["array"].contains("mics")) {
    const json& a = d["array"];
    ArrayGeometry g;
    g.name = a.contains("name") && a["name"].is_string() ? a["name"].get<std::string>() : "scene";
    if (a.contains("speed_of_sound") && a["speed_of_sound"].is_number()) g.speed_of_sound = a["speed_of_sound"].get<double>();
    if (!a["mics"].is_array()) throw TruthError(file + ": array.mics must be a list of [x, y, z]");
    for (const auto& m : a["mics"]) {
      if (!m.is_array() || m.size() != 3 || !m[0].is_number() || !m[1].is_number() || !m[2].is_number())
        throw TruthError(file + ": array.mics entries must be [x, y, z]");
      g.mics.push_back({m[0].get<double>(), m[1].get<double>(), m[2].get<double>()});
    }
    t.array = std::move(g);
  }
  return t;
}

}  // namespace masa::scene
