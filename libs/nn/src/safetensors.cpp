#include "masa/nn/safetensors.hpp"

#include <bit>
#include <cstring>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

namespace masa::nn {

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian");

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string shape_to_string(const std::vector<int64_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + ")";
}

SafeTensors SafeTensors::load(const std::filesystem::path& path) {
  const std::string where = path.string();
  std::ifstream f(path, std::ios::binary);
  if (!f) throw WeightError(where + ": cannot open weight file");
  f.seekg(0, std::ios::end);
  const auto file_size = static_cast<uint64_t>(f.tellg());
  f.seekg(0);
  if (file_size < 8) throw WeightError(where + ": truncated (no 8-byte header length)");
  uint64_t header_len = 0;
  f.read(reinterpret_cast<char*>(&header_len), 8);
  if (header_len > file_size - 8) {
    throw WeightError(where + ": truncated (header of " + std::to_string(header_len) + " bytes, file has " +
                      std::to_string(file_size) + ")");
  }
  std::string header(header_len, '\0');
  f.read(header.data(), static_cast<std::streamsize>(header_len));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(header);
  } catch (const std::exception& e) {
    throw WeightError(where + ": header is not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw WeightError(where + ": header is not a JSON object");
  const uint64_t data_start = 8 + header_len;
  const uint64_t data_size = file_size - data_start;
  SafeTensors st;
  st.path_ = path;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& name = it.key();
    const auto& v = it.value();
    if (name == "__metadata__") {
      if (!v.is_object()) throw WeightError(where + ": __metadata__ is not an object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) throw WeightError(where + ": metadata '" + m.key() + "' is not a string");
        st.metadata_[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    const std::string what = where + ": tensor '" + name + "'";
    if (!v.is_object() || !v.contains("dtype") || !v.contains("shape") || !v.contains("data_offsets")) {
      throw WeightError(what + ": header entry needs dtype, shape and data_offsets");
    }
    const std::string dtype = v["dtype"].is_string() ? v["dtype"].get<std::string>() : "?";
    if (dtype != "F32") throw WeightError(what + ": dtype " + dtype + ", expected F32");
    Tensor t;
    for (const auto& d : v["shape"]) {
      if (!d.is_number_integer() || d.get<int64_t>() < 0) throw WeightError(what + ": bad shape");
      t.shape.push_back(d.get<int64_t>());
    }
    const auto& off = v["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned()) {
      throw WeightError(what + ": data_offsets must be [begin, end]");
    }
    const uint64_t b = off[0].get<uint64_t>(), e = off[1].get<uint64_t>();
    if (e < b) throw WeightError(what + ": data_offsets end before begin");
    if (e - b != static_cast<uint64_t>(t.numel()) * 4) {
      throw WeightError(what + ": " + std::to_string(e - b) + " bytes do not hold shape " + shape_to_string(t.shape) +
                        " in F32");
    }
    if (e > data_size) {
      throw WeightError(what + ": data ends at byte " + std::to_string(e) + " but the file has only " +
                        std::to_string(data_size) + " data bytes (truncated file)");
    }
    t.data.resize(static_cast<size_t>(t.numel()));
    f.seekg(static_cast<std::streamoff>(data_start + b));
    f.read(reinterpret_cast<char*>(t.data.data()), static_cast<std::streamsize>(e - b));
    if (!f) throw WeightError(what + ": read failed (truncated file)");
    // A NaN or infinite weight turns every output into NaN: refuse the file, not the audio.
    for (size_t i = 0; i < t.data.size(); ++i) {
      if (!std::isfinite(t.data[i])) {
        throw WeightError(what + ": value " + std::to_string(i) + " is " + (std::isnan(t.data[i]) ? "NaN" : "infinite") +
                          "; the weights must be finite");
      }
    }
    st.tensors_.emplace(name, std::move(t));
  }
  return st;
}

const Tensor& SafeTensors::get(const std::string& name) const {
  auto it = tensors_.find(name);
  if (it == tensors_.end()) throw WeightError(path_.string() + ": tensor '" + name + "' is missing");
  return it->second;
}

const Tensor& SafeTensors::get(const std::string& name, const std::vector<int64_t>& expected_shape) const {
  const Tensor& t = get(name);
  if (t.shape != expected_shape) {
    throw WeightError(path_.string() + ": tensor '" + name + "' has shape " + shape_to_string(t.shape) +
                      ", expected " + shape_to_string(expected_shape));
  }
  return t;
}

const std::string& SafeTensors::meta(const std::string& key) const {
  auto it = metadata_.find(key);
  if (it == metadata_.end()) throw WeightError(path_.string() + ": metadata '" + key + "' is missing");
  return it->second;
}

int SafeTensors::meta_int(const std::string& key) const {
  const std::string& v = meta(key);
  try {
    size_t used = 0;
    const long r = std::stol(v, &used);
    if (used == v.size() && r >= std::numeric_limits<int>::min() && r <= std::numeric_limits<int>::max())
      return static_cast<int>(r);
  } catch (const std::exception&) {
  }
  throw WeightError(path_.string() + ": metadata '" + key + "' = '" + v + "' is not an integer");
}

double SafeTensors::meta_real(const std::string& key) const {
  const std::string& v = meta(key);
  try {
    size_t used = 0;
    const double r = std::stod(v, &used);
    if (used == v.size() && std::isfinite(r)) return r;
  } catch (const std::exception&) {
  }
  throw WeightError(path_.string() + ": metadata '" + key + "' = '" + v + "' is not a number");
}

void write_safetensors(const std::filesystem::path& path, const std::map<std::string, Tensor>& tensors,
                       const std::map<std::string, std::string>& metadata) {
  nlohmann::json j = nlohmann::json::object();
  if (!metadata.empty()) j["__metadata__"] = metadata;
  uint64_t offset = 0;
  for (const auto& [name, t] : tensors) {
    if (static_cast<int64_t>(t.data.size()) != t.numel()) {
      throw WeightError(path.string() + ": tensor '" + name + "' holds " + std::to_string(t.data.size()) +
                        " values, its shape " + shape_to_string(t.shape) + " needs " + std::to_string(t.numel()));
    }
    const uint64_t bytes = t.data.size() * 4;
    j[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  std::string header = j.dump();
  header.append((8 - header.size() % 8) % 8, ' ');  // keeps the data 8-byte aligned
  const auto tmp = std::filesystem::path(path.string() + ".tmp");
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw WeightError(path.string() + ": cannot write");
    const uint64_t n = header.size();
    f.write(reinterpret_cast<const char*>(&n), 8);
    f.write(header.data(), static_cast<std::streamsize>(header.size()));
    for (const auto& [name, t] : tensors) {
      f.write(reinterpret_cast<const char*>(t.data.data()), static_cast<std::streamsize>(t.data.size() * 4));
    }
    if (!f) throw WeightError(path.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace masa::nn
