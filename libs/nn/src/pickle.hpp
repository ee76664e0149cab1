#pragma once
// A restricted unpickler for the subset of pickle (protocols 2–4) that torch.save writes:
// containers, scalars, strings, globals (kept as opaque names), REDUCE/BUILD (recorded, with
// OrderedDict and the tensor rebuild functions understood) and persistent ids (storages).
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace masa::nn::pickle {

struct PickleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Value;
using Ref = std::shared_ptr<Value>;

struct Value {
  enum class Kind { None, Bool, Int, Float, Str, Bytes, Tuple, List, Dict, Global, Object, Storage, Tensor, Mark };
  Kind kind = Kind::None;
  bool b = false;
  int64_t i = 0;
  double f = 0.0;
  std::string s;                           // Str, Bytes, Global ("module.name"), Storage key
  std::vector<Ref> items;                  // Tuple, List; Object: {callable, args, state}
  std::vector<std::pair<Ref, Ref>> dict;   // Dict, in insertion order
  // Storage
  std::string storage_type;  // e.g. "torch.FloatStorage"
  int64_t numel = 0;
  // Tensor
  Ref storage;
  int64_t offset = 0;
  std::vector<int64_t> size, stride;

  bool is_str() const { return kind == Kind::Str; }
  const Value* find(std::string_view key) const;  // Dict lookup by string key
};

// Maps a persistent id (the tuple torch writes for a storage) to a value.
using PersistentLoad = std::function<Ref(const Ref& pid)>;

// Unpickles one object from data[pos...]; pos is advanced past the STOP opcode.
Ref load(std::string_view data, size_t& pos, const PersistentLoad& persistent_load);

}  // namespace masa::nn::pickle
