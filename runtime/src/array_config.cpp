#include "masa/runtime/array_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "yaml_errors.hpp"

namespace masa::rt {

namespace yaml_detail {
std::string read_text_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read " + what);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}
}  // namespace yaml_detail

using yaml_detail::fail;

std::filesystem::path default_data_dir() {
  if (const char* env = std::getenv("MASA_DATA_DIR"); env != nullptr && *env != '\0') return env;
  // Installed (cmake --install): PREFIX/bin/masa finds PREFIX/share/masa (the FHS data dir).
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto share = exe.parent_path().parent_path() / "share" / "masa";
    if (std::filesystem::is_directory(share / "configs", ec)) return share;
  }
#ifdef MASA_SOURCE_DIR
  // In the build tree: the source checkout it was built from.
  if (std::filesystem::is_directory(std::filesystem::path(MASA_SOURCE_DIR) / "configs", ec)) return MASA_SOURCE_DIR;
#endif
  return std::filesystem::current_path();
}

namespace {

double number_at(const YAML::Node& n, const std::string& source, const std::string& field) {
  if (!n.IsScalar()) fail(source, field, n, "expected a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) fail(source, field, n, "expected a finite number, got '" + n.Scalar() + "'");
    return v;
  } catch (const YAML::Exception&) {
    fail(source, field, n, "expected a number, got '" + n.Scalar() + "'");
  }
}

std::filesystem::path resolve(const std::string& name_or_path, const std::filesystem::path& data_dir,
                              const char* folder) {
  std::filesystem::path p(name_or_path);
  if (p.has_extension() || p.has_parent_path()) return p;
  return data_dir / "configs" / folder / (name_or_path + ".yaml");
}

std::vector<std::string> names_in(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

namespace {
ArrayGeometry parse_array_yaml(const std::string& text, const std::string& source) {
  YAML::Node root = yaml_detail::load_text(text, source);
  if (!root.IsMap()) fail(source, "(top level)", root, "expected a mapping with name and mics");
  for (const auto& kv : root) {
    const std::string k = yaml_detail::scalar_text(kv.first, source, "(a key)");
    if (k != "name" && k != "speed_of_sound" && k != "mics")
      fail(source, k, kv.first, "unknown field (expected name, speed_of_sound, mics)");
  }
  ArrayGeometry a;
  if (root["name"]) a.name = yaml_detail::scalar_text(root["name"], source, "name");
  if (root["speed_of_sound"]) {
    a.speed_of_sound = number_at(root["speed_of_sound"], source, "speed_of_sound");
    if (a.speed_of_sound <= 0) fail(source, "speed_of_sound", root["speed_of_sound"], "must be positive (m/s)");
  }
  const YAML::Node mics = root["mics"];
  if (!mics) fail(source, "mics", root, "missing (a list of [x, y] or [x, y, z] in metres)");
  if (!mics.IsSequence()) fail(source, "mics", mics, "expected a list of [x, y] or [x, y, z] in metres");
  for (size_t i = 0; i < mics.size(); ++i) {
    const std::string field = "mics[" + std::to_string(i) + "]";
    YAML::Node m = mics[i];
    MicPosition p;
    if (m.IsSequence()) {
      if (m.size() < 2 || m.size() > 3) fail(source, field, m, "expected [x, y] or [x, y, z]");
      p.x = number_at(m[0], source, field + "[0]");
      p.y = number_at(m[1], source, field + "[1]");
      if (m.size() == 3) p.z = number_at(m[2], source, field + "[2]");
    } else if (m.IsMap()) {
      if (!m["x"] || !m["y"]) fail(source, field, m, "expected x and y (and optionally z)");
      for (const auto& kv : m) {
        const std::string k = yaml_detail::scalar_text(kv.first, source, field + " (a key)");
        if (k != "x" && k != "y" && k != "z") fail(source, field + "." + k, kv.first, "unknown field (expected x, y, z)");
      }
      p.x = number_at(m["x"], source, field + ".x");
      p.y = number_at(m["y"], source, field + ".y");
      if (m["z"]) p.z = number_at(m["z"], source, field + ".z");
    } else {
      fail(source, field, m, "expected [x, y] or [x, y, z]");
    }
    a.mics.push_back(p);
  }
  if (auto err = validate(a, 1)) fail(source, "mics", mics, *err);
  return a;
}
}  // namespace

ArrayGeometry parse_array(const std::string& text, const std::string& source) {
  return yaml_detail::with_file_errors(source, [&] { return parse_array_yaml(text, source); });
}

ArrayGeometry load_array(const std::string& name_or_path, const std::filesystem::path& data_dir) {
  const auto path = resolve(name_or_path, data_dir, "arrays");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    std::string known;
    for (const auto& n : available_arrays(data_dir)) known += (known.empty() ? "" : ", ") + n;
    throw ConfigError("unknown array '" + name_or_path + "' (no " + path.string() + "); known arrays: " + known);
  }
  ArrayGeometry a = parse_array(yaml_detail::read_text_file(path.string(), "the array file"), path.string());
  if (a.name.empty()) a.name = path.stem().string();
  return a;
}

std::vector<std::string> available_arrays(const std::filesystem::path& data_dir) {
  return names_in(data_dir / "configs" / "arrays");
}

std::vector<std::string> available_sets(const std::filesystem::path& data_dir) {
  return names_in(data_dir / "configs" / "sets");
}

// Set files share the resolver.
std::filesystem::path resolve_set_path(const std::string& name_or_path, const std::filesystem::path& data_dir) {
  return resolve(name_or_path, data_dir, "sets");
}

}  // namespace masa::rt
