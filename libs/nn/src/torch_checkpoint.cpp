#include "masa/nn/torch_checkpoint.hpp"

#include <zip.h>

#include <algorithm>

#include <cstring>
#include <fstream>
#include <sstream>

#include "pickle.hpp"

namespace masa::nn {

namespace {
using pickle::Ref;
using pickle::Value;
using K = Value::Kind;

struct StorageData {
  std::string dtype;   // "float32", "float64", "float16"
  std::string bytes;   // raw little-endian
};

int element_size(const std::string& storage_type, std::string& dtype) {
  if (storage_type == "torch.FloatStorage") return dtype = "float32", 4;
  if (storage_type == "torch.DoubleStorage") return dtype = "float64", 8;
  if (storage_type == "torch.HalfStorage") return dtype = "float16", 2;
  dtype = storage_type;
  return 0;
}

float half_to_float(uint16_t h) {
  const uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1f, man = h & 0x3ffu;
  uint32_t bits;
  if (exp == 0) {
    if (man == 0) {
      bits = sign;
    } else {  // subnormal
      float f = static_cast<float>(man) * (1.0f / 16777216.0f);
      std::memcpy(&bits, &f, 4);
      bits |= sign;
    }
  } else if (exp == 31) {
    bits = sign | 0x7f800000u | (man << 13);
  } else {
    bits = sign | ((exp + 112) << 23) | (man << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

// Persistent id: ("storage", type global, key, location, numel[, view_metadata]).
Ref storage_from_pid(const Ref& pid, const std::string& where) {
  if (pid->kind != K::Tuple || pid->items.size() < 5 || pid->items[0]->s != "storage") {
    throw WeightError(where + ": unsupported persistent id in the pickle");
  }
  auto s = std::make_shared<Value>();
  s->kind = K::Storage;
  s->storage_type = pid->items[1]->s;
  const auto& key = pid->items[2];
  s->s = key->kind == K::Int ? std::to_string(key->i) : key->s;
  s->numel = pid->items[4]->kind == K::Int ? pid->items[4]->i : 0;
  if (pid->items.size() > 5 && pid->items[5]->kind != K::None) {
    throw WeightError(where + ": storage views (legacy view_metadata) are not supported");
  }
  return s;
}

Tensor materialize(const Value& t, const std::map<std::string, StorageData>& storages, const std::string& name,
                   const std::string& where) {
  const std::string what = where + ": tensor '" + name + "'";
  auto it = storages.find(t.storage->s);
  if (it == storages.end()) throw WeightError(what + ": storage " + t.storage->s + " is missing (truncated file)");
  const StorageData& sd = it->second;
  std::string dtype;
  const int es = element_size(t.storage->storage_type, dtype);
  if (es == 0) throw WeightError(what + ": storage type " + t.storage->storage_type + " is not a float type");
  const int64_t avail = static_cast<int64_t>(sd.bytes.size()) / es;
  Tensor out;
  out.shape = t.size;
  const int64_t n = out.numel();
  out.data.resize(static_cast<size_t>(n));
  if (t.size.size() != t.stride.size()) throw WeightError(what + ": size and stride differ in rank");
  std::vector<int64_t> idx(t.size.size(), 0);
  for (int64_t flat = 0; flat < n; ++flat) {
    int64_t src = t.offset;
    for (size_t d = 0; d < idx.size(); ++d) src += idx[d] * t.stride[d];
    if (src < 0 || src >= avail) {
      throw WeightError(what + ": element " + std::to_string(src) + " lies outside its storage of " +
                        std::to_string(avail) + " (truncated file)");
    }
    const char* p = sd.bytes.data() + src * es;
    float v;
    if (es == 4) {
      std::memcpy(&v, p, 4);
    } else if (es == 8) {
      double dv;
      std::memcpy(&dv, p, 8);
      v = static_cast<float>(dv);
    } else {
      uint16_t h;
      std::memcpy(&h, p, 2);
      v = half_to_float(h);
    }
    out.data[static_cast<size_t>(flat)] = v;
    for (size_t d = idx.size(); d-- > 0;) {
      if (++idx[d] < t.size[d]) break;
      idx[d] = 0;
    }
  }
  return out;
}

std::string scalar_text(const Value& v) {
  switch (v.kind) {
    case K::Bool: return v.b ? "true" : "false";
    case K::Int: return std::to_string(v.i);
    case K::Float: {
      std::ostringstream os;
      os.precision(17);
      os << v.f;
      return os.str();
    }
    case K::Str: return v.s;
    case K::None: return "none";
    default: return "";
  }
}

void collect_state(const Value& dict, const std::map<std::string, StorageData>& storages, const std::string& where,
                   TorchCheckpoint& ck) {
  if (dict.kind != K::Dict) throw WeightError(where + ": the state is not a dict");
  for (const auto& [k, v] : dict.dict) {
    if (!k || k->kind != K::Str) continue;
    if (v->kind == K::Tensor) ck.state.emplace(k->s, materialize(*v, storages, k->s, where));
  }
  if (ck.state.empty()) throw WeightError(where + ": the state dict holds no tensors");
}

void interpret(const Value& top, const std::map<std::string, StorageData>& storages, const std::string& where,
               TorchCheckpoint& ck) {
  if (top.kind != K::Dict) throw WeightError(where + ": the checkpoint is not a dict");
  const Value* package = &top;
  const Value* state = nullptr;
  if (const Value* model = top.find("model"); model && model->kind == K::Dict && top.find("best_state")) {
    ck.layout = "checkpoint";
    package = model;
    state = top.find("best_state");
  } else if (top.find("state") && top.find("kwargs")) {
    ck.layout = "package";
    state = top.find("state");
  } else {
    ck.layout = "state_dict";
    collect_state(top, storages, where, ck);
    return;
  }
  if (const Value* cls = package->find("class")) ck.class_name = cls->kind == K::Global ? cls->s : "";
  if (const Value* kw = package->find("kwargs"); kw && kw->kind == K::Dict) {
    for (const auto& [k, v] : kw->dict)
      if (k && k->kind == K::Str) ck.kwargs[k->s] = scalar_text(*v);
  }
  collect_state(*state, storages, where, ck);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw WeightError(path.string() + ": cannot open checkpoint");
  std::ostringstream os;
  os << f.rdbuf();
  return os.str();
}

TorchCheckpoint read_zip(const std::filesystem::path& path) {
  const std::string where = path.string();
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_RDONLY, &err);
  if (!z) throw WeightError(where + ": not a readable zip archive (libzip error " + std::to_string(err) + ")");
  struct Closer {
    zip_t* z;
    ~Closer() { zip_discard(z); }
  } closer{z};
  std::error_code ec;
  const auto archive_bytes = std::filesystem::file_size(path, ec);
  auto read_entry = [&](const std::string& name, std::string& out) -> bool {
    zip_stat_t st;
    if (zip_stat(z, name.c_str(), 0, &st) != 0) return false;
    // The sizes come from the archive itself: check them before allocating. Deflate cannot
    // expand more than 1032:1, and torch stores its entries uncompressed anyway.
    const bool sized = (st.valid & ZIP_STAT_SIZE) && (st.valid & ZIP_STAT_COMP_SIZE);
    if (!sized || (!ec && st.comp_size > archive_bytes) || st.size > 1032 * std::max<zip_uint64_t>(st.comp_size, 1)) {
      throw WeightError(where + ": zip entry " + name + " claims " + std::to_string(st.size) + " bytes from " +
                        std::to_string(st.comp_size) + " in an archive of " + std::to_string(archive_bytes) +
                        ": the archive is corrupt");
    }
    zip_file_t* f = zip_fopen(z, name.c_str(), 0);
    if (!f) throw WeightError(where + ": cannot open zip entry " + name);
    out.resize(static_cast<size_t>(st.size));
    const zip_int64_t got = zip_fread(f, out.data(), st.size);
    zip_fclose(f);
    if (got != static_cast<zip_int64_t>(st.size)) throw WeightError(where + ": zip entry " + name + " is truncated");
    return true;
  };
  std::string root;
  const zip_int64_t n = zip_get_num_entries(z, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const std::string name = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
    if (name.size() >= 8 && name.compare(name.size() - 8, 8, "data.pkl") == 0) {
      root = name.substr(0, name.size() - 8);
      break;
    }
  }
  std::string pkl;
  if (!read_entry(root + "data.pkl", pkl)) throw WeightError(where + ": zip archive has no data.pkl");
  std::map<std::string, StorageData> storages;
  std::vector<Ref> wanted;
  auto pl = [&](const Ref& pid) {
    auto s = storage_from_pid(pid, where);
    wanted.push_back(s);
    return s;
  };
  size_t pos = 0;
  Ref top;
  try {
    top = pickle::load(pkl, pos, pl);
  } catch (const pickle::PickleError& e) {
    throw WeightError(where + ": data.pkl: " + e.what());
  }
  for (const auto& s : wanted) {
    if (storages.count(s->s)) continue;
    StorageData sd;
    if (read_entry(root + "data/" + s->s, sd.bytes)) storages.emplace(s->s, std::move(sd));
  }
  TorchCheckpoint ck;
  ck.format = "zip";
  interpret(*top, storages, where, ck);
  return ck;
}

TorchCheckpoint read_legacy(const std::filesystem::path& path) {
  const std::string where = path.string();
  const std::string data = read_file(path);
  size_t pos = 0;
  std::map<std::string, Ref> seen;
  auto pl = [&](const Ref& pid) {
    auto s = storage_from_pid(pid, where);
    auto it = seen.find(s->s);
    if (it != seen.end()) return it->second;
    seen.emplace(s->s, s);
    return s;
  };
  Ref magic, protocol, sys_info, top, keys;
  try {
    magic = pickle::load(data, pos, pl);
    protocol = pickle::load(data, pos, pl);
    sys_info = pickle::load(data, pos, pl);
    static const std::string kMagic("\x6c\xfc\x9c\x46\xf9\x20\x6a\xa8\x50\x19", 10);  // 0x1950a86a20f9469cfc6c
    if (magic->kind != K::Int || magic->s != kMagic) {
      throw WeightError(where + ": not a torch checkpoint (legacy magic number missing)");
    }
    if (protocol->kind != K::Int || protocol->i != 1001) {
      throw WeightError(where + ": legacy torch file with protocol " + scalar_text(*protocol) + ", expected 1001");
    }
    if (const Value* le = sys_info->find("little_endian"); le && le->kind == K::Bool && !le->b) {
      throw WeightError(where + ": big-endian torch files are not supported");
    }
    top = pickle::load(data, pos, pl);
    keys = pickle::load(data, pos, pl);
  } catch (const pickle::PickleError& e) {
    throw WeightError(where + ": " + e.what());
  }
  if (keys->kind != K::List) throw WeightError(where + ": legacy torch file without a storage key list");
  std::map<std::string, StorageData> storages;
  for (const auto& k : keys->items) {
    const std::string key = k->kind == K::Int ? std::to_string(k->i) : k->s;
    auto it = seen.find(key);
    if (it == seen.end()) throw WeightError(where + ": storage " + key + " is listed but never used");
    StorageData sd;
    const int es = element_size(it->second->storage_type, sd.dtype);
    if (data.size() - pos < 8) break;  // truncated: the tensors that need it report it
    uint64_t count = 0;
    std::memcpy(&count, data.data() + pos, 8);
    pos += 8;
    const uint64_t bytes = count * static_cast<uint64_t>(es == 0 ? 1 : es);
    const uint64_t have = std::min<uint64_t>(bytes, data.size() - pos);
    sd.bytes.assign(data.data() + pos, have);
    pos += have;
    storages.emplace(key, std::move(sd));
    if (have < bytes) break;
  }
  TorchCheckpoint ck;
  ck.format = "legacy";
  interpret(*top, storages, where, ck);
  return ck;
}
}  // namespace

TorchCheckpoint read_torch_checkpoint(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw WeightError(path.string() + ": cannot open checkpoint");
  char head[4] = {};
  f.read(head, 4);
  if (f.gcount() < 4) throw WeightError(path.string() + ": too short to be a torch checkpoint");
  if (head[0] == 'P' && head[1] == 'K') return read_zip(path);
  if (static_cast<uint8_t>(head[0]) == 0x80) return read_legacy(path);
  throw WeightError(path.string() + ": neither a zip-format nor a legacy torch checkpoint");
}

}  // namespace masa::nn
