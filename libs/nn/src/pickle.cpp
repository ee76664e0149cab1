#include "pickle.hpp"

#include <cstring>
#include <map>
#include <unordered_map>

namespace masa::nn::pickle {

const Value* Value::find(std::string_view key) const {
  for (const auto& [k, v] : dict)
    if (k && k->kind == Kind::Str && k->s == key) return v.get();
  return nullptr;
}

namespace {
using K = Value::Kind;

// Every value one load() makes, so that it can unlink them: a hostile pickle can build a list
// that holds itself (memo, then APPEND), a cycle of shared_ptrs that would never be freed.
thread_local std::vector<Ref>* tl_made = nullptr;

Ref make(K k) {
  auto v = std::make_shared<Value>();
  v->kind = k;
  if (tl_made != nullptr) tl_made->push_back(v);
  return v;
}

void unlink(Value& v) {
  v.items.clear();
  v.dict.clear();
  v.storage.reset();
}

// Depth-first over items, dict and storage; false when a value is reached again on its own path.
bool acyclic(const Value* v, std::unordered_map<const Value*, int>& state, int depth = 0) {
  if (v == nullptr) return true;
  if (depth > 10000) throw PickleError("the pickle nests more than 10000 levels deep");
  int& s = state[v];
  if (s == 1) return false;  // on the current path: a cycle
  if (s == 2) return true;   // shared, already checked
  s = 1;
  bool ok = acyclic(v->storage.get(), state, depth + 1);
  for (const auto& x : v->items) ok = ok && acyclic(x.get(), state, depth + 1);
  for (const auto& [k, x] : v->dict) ok = ok && acyclic(k.get(), state, depth + 1) && acyclic(x.get(), state, depth + 1);
  state[v] = 2;
  return ok;
}

std::vector<int64_t> int_tuple(const Ref& v, const char* what) {
  if (!v || (v->kind != K::Tuple && v->kind != K::List)) throw PickleError(std::string(what) + " is not a tuple");
  std::vector<int64_t> r;
  for (const auto& x : v->items) {
    if (!x || x->kind != K::Int) throw PickleError(std::string(what) + " holds a non-integer");
    r.push_back(x->i);
  }
  return r;
}

class Reader {
 public:
  Reader(std::string_view d, size_t& pos, const PersistentLoad& pl) : d_(d), pos_(pos), pl_(pl) {}

  Ref run() {
    for (;;) {
      const uint8_t op = u8();
      switch (op) {
        case 0x80: u8(); break;                      // PROTO
        case 0x95: bytes(8); break;                  // FRAME
        case '.': return pop();                      // STOP
        case '(': stack_.push_back(make(K::Mark)); break;
        case '0': pop(); break;                      // POP
        case '1': pop_mark(); break;                 // POP_MARK
        case '2': stack_.push_back(top()); break;    // DUP
        case 'N': stack_.push_back(make(K::None)); break;
        case 0x88: stack_.push_back(boolean(true)); break;
        case 0x89: stack_.push_back(boolean(false)); break;
        case '}': stack_.push_back(make(K::Dict)); break;
        case ']': stack_.push_back(make(K::List)); break;
        case ')': stack_.push_back(make(K::Tuple)); break;
        case 't': {
          auto t = make(K::Tuple);
          t->items = pop_mark();
          stack_.push_back(t);
          break;
        }
        case 0x85: case 0x86: case 0x87: {
          const size_t n = op - 0x84u;
          auto t = make(K::Tuple);
          need(n);
          t->items.assign(stack_.end() - static_cast<std::ptrdiff_t>(n), stack_.end());
          stack_.resize(stack_.size() - n);
          stack_.push_back(t);
          break;
        }
        case 'X': push_str(K::Str, le32()); break;   // BINUNICODE
        case 0x8c: push_str(K::Str, u8()); break;    // SHORT_BINUNICODE
        case 0x8d: push_str(K::Str, le64()); break;  // BINUNICODE8
        case 'T': push_str(K::Str, le32()); break;   // BINSTRING (python 2 str)
        case 'U': push_str(K::Str, u8()); break;     // SHORT_BINSTRING
        case 'B': push_str(K::Bytes, le32()); break;
        case 'C': push_str(K::Bytes, u8()); break;
        case 'J': push_int(static_cast<int32_t>(le32())); break;
        case 'K': push_int(u8()); break;
        case 'M': {
          const int lo = u8();
          push_int(lo | (u8() << 8));
          break;
        }
        case 0x8a: push_long(u8()); break;  // LONG1
        case 0x8b: push_long(le32()); break;  // LONG4
        case 'G': {
          uint64_t bits = 0;
          for (int k = 0; k < 8; ++k) bits = (bits << 8) | u8();  // big-endian
          auto v = make(K::Float);
          std::memcpy(&v->f, &bits, 8);
          stack_.push_back(v);
          break;
        }
        case 'q': memo_[u8()] = top(); break;
        case 'r': memo_[le32()] = top(); break;
        case 0x94: memo_[memo_.size()] = top(); break;  // MEMOIZE
        case 'h': get(u8()); break;
        case 'j': get(le32()); break;
        case 's': {
          auto v = pop(), k = pop();
          dict_target()->dict.emplace_back(k, v);
          break;
        }
        case 'u': {
          auto items = pop_mark();
          auto& d = dict_target()->dict;
          if (items.size() % 2) throw PickleError("SETITEMS with an odd number of items");
          for (size_t k = 0; k + 1 < items.size(); k += 2) d.emplace_back(items[k], items[k + 1]);
          break;
        }
        case 'a': {
          auto v = pop();
          list_target()->items.push_back(v);
          break;
        }
        case 'e': {
          auto items = pop_mark();
          auto& l = list_target()->items;
          l.insert(l.end(), items.begin(), items.end());
          break;
        }
        case 'c': {
          auto g = make(K::Global);
          const std::string module = line(), name = line();
          g->s = module + "." + name;
          stack_.push_back(g);
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          auto name = pop(), module = pop();
          auto g = make(K::Global);
          g->s = module->s + "." + name->s;
          stack_.push_back(g);
          break;
        }
        case 'R': {
          auto args = pop(), fn = pop();
          stack_.push_back(reduce(fn, args));
          break;
        }
        case 0x81: {  // NEWOBJ
          auto args = pop(), cls = pop();
          stack_.push_back(reduce(cls, args));
          break;
        }
        case 'b': {
          auto state = pop();
          auto obj = top();
          if (obj->kind == K::Object) obj->items[2] = state;
          // Dict (OrderedDict attributes such as _metadata) and tensors: state is ignored.
          break;
        }
        case 'Q': {
          auto pid = pop();
          if (!pl_) throw PickleError("persistent id without a loader");
          stack_.push_back(pl_(pid));
          break;
        }
        default: {
          char buf[64];
          std::snprintf(buf, sizeof buf, "unsupported pickle opcode 0x%02x at byte %zu", op, pos_ - 1);
          throw PickleError(buf);
        }
      }
    }
  }

 private:
  uint8_t u8() {
    if (pos_ >= d_.size()) throw PickleError("pickle data ends early (truncated file)");
    return static_cast<uint8_t>(d_[pos_++]);
  }
  std::string_view bytes(size_t n) {
    if (n > d_.size() - pos_) throw PickleError("pickle data ends early (truncated file)");
    auto r = d_.substr(pos_, n);
    pos_ += n;
    return r;
  }
  uint32_t le32() {
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<uint32_t>(u8()) << (8 * k);
    return v;
  }
  uint64_t le64() {
    uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(u8()) << (8 * k);
    return v;
  }
  std::string line() {
    const size_t e = d_.find('\n', pos_);
    if (e == std::string_view::npos) throw PickleError("pickle data ends early (truncated file)");
    std::string r(d_.substr(pos_, e - pos_));
    pos_ = e + 1;
    return r;
  }
  static Ref boolean(bool b) {
    auto v = make(K::Bool);
    v->b = b;
    return v;
  }
  void push_str(K k, uint64_t n) {
    auto v = make(k);
    v->s = std::string(bytes(static_cast<size_t>(n)));
    stack_.push_back(v);
  }
  void push_int(int64_t i) {
    auto v = make(K::Int);
    v->i = i;
    stack_.push_back(v);
  }
  // Integers wider than 64 bits (the legacy magic number) keep their low 64 bits in i and
  // all their little-endian bytes in s.
  void push_long(uint64_t n) {
    auto b = bytes(static_cast<size_t>(n));
    uint64_t u = 0;
    for (size_t k = 0; k < n && k < 8; ++k) u |= static_cast<uint64_t>(static_cast<uint8_t>(b[k])) << (8 * k);
    if (n > 0 && n < 8 && (static_cast<uint8_t>(b[n - 1]) & 0x80)) u |= ~uint64_t{0} << (8 * n);  // sign-extend
    push_int(static_cast<int64_t>(u));
    stack_.back()->s = std::string(b);
  }
  void need(size_t n) {
    if (stack_.size() < n) throw PickleError("pickle stack underflow");
  }
  Ref pop() {
    need(1);
    auto v = stack_.back();
    stack_.pop_back();
    return v;
  }
  Ref top() {
    need(1);
    return stack_.back();
  }
  std::vector<Ref> pop_mark() {
    size_t k = stack_.size();
    while (k > 0 && stack_[k - 1]->kind != K::Mark) --k;
    if (k == 0) throw PickleError("pickle MARK not found");
    std::vector<Ref> items(stack_.begin() + static_cast<std::ptrdiff_t>(k), stack_.end());
    stack_.resize(k - 1);
    return items;
  }
  void get(uint64_t idx) {
    auto it = memo_.find(idx);
    if (it == memo_.end()) throw PickleError("pickle memo entry " + std::to_string(idx) + " missing");
    stack_.push_back(it->second);
  }
  Value* dict_target() {
    auto t = top();
    if (t->kind == K::Dict) return t.get();
    throw PickleError("SETITEM on a non-dict");
  }
  Value* list_target() {
    auto t = top();
    if (t->kind == K::List) return t.get();
    if (t->kind == K::Object) {  // e.g. a list subclass: keep the items on the object
      return t.get();
    }
    throw PickleError("APPEND on a non-list");
  }

  Ref reduce(const Ref& fn, const Ref& args) {
    const std::string name = fn->kind == K::Global ? fn->s : "";
    const auto& a = args->items;
    if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") {
      if (a.size() < 4 || a[0]->kind != K::Storage || a[1]->kind != K::Int) {
        throw PickleError(name + ": unexpected arguments");
      }
      auto t = make(K::Tensor);
      t->storage = a[0];
      t->offset = a[1]->i;
      t->size = int_tuple(a[2], "tensor size");
      t->stride = int_tuple(a[3], "tensor stride");
      return t;
    }
    if (name == "torch._utils._rebuild_parameter" || name == "torch._utils._rebuild_parameter_with_state" ||
        name == "torch.jit._pickle.restore_type_tag") {
      if (a.empty()) throw PickleError(name + ": no arguments");
      return a[0];
    }
    if (name == "collections.OrderedDict" || name == "builtins.dict") return make(K::Dict);
    auto o = make(K::Object);
    o->items = {fn, args, make(K::None)};
    return o;
  }

  std::string_view d_;
  size_t& pos_;
  const PersistentLoad& pl_;
  std::vector<Ref> stack_;
  std::map<uint64_t, Ref> memo_;
};
}  // namespace

Ref load(std::string_view data, size_t& pos, const PersistentLoad& persistent_load) {
  std::vector<Ref> made;
  std::vector<Ref>* outer = tl_made;
  tl_made = &made;
  struct Restore {
    std::vector<Ref>*& slot;
    std::vector<Ref>* value;
    ~Restore() { slot = value; }
  } restore{tl_made, outer};
  Ref result;
  try {
    result = Reader(data, pos, persistent_load).run();
  } catch (...) {
    for (auto& v : made) unlink(*v);
    throw;
  }
  std::unordered_map<const Value*, int> state;
  bool ok = false;
  try {
    ok = acyclic(result.get(), state);
  } catch (...) {
    for (auto& v : made) unlink(*v);
    throw;
  }
  if (!ok) {
    for (auto& v : made) unlink(*v);
    throw PickleError("the pickle holds a structure that contains itself");
  }
  // What the result does not reach (left on the stack or in the memo) may still hold cycles.
  for (auto& v : made)
    if (state.count(v.get()) == 0) unlink(*v);
  return result;
}

}  // namespace masa::nn::pickle
