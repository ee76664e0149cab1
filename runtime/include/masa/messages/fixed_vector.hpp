#pragma once
// A vector with a fixed capacity stored inline, so messages are trivially copyable and
// publishing one never allocates (the real-time rule of docs/design.md §3.2).
#include <algorithm>
#include <array>
#include <cstddef>
#include <initializer_list>
#include <span>

namespace masa::msg {

template <class T, size_t Capacity>
class FixedVector {
 public:
  using value_type = T;
  static constexpr size_t capacity() { return Capacity; }

  FixedVector() = default;
  FixedVector(std::initializer_list<T> init) {
    for (const T& v : init) push_back(v);
  }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  // Returns false (and keeps the vector unchanged) when full.
  bool push_back(const T& v) {
    if (size_ >= Capacity) return false;
    data_[size_++] = v;
    return true;
  }
  void clear() { size_ = 0; }
  // Sets the size, clamped to the capacity; new elements are value-initialised.
  void resize(size_t n) {
    n = std::min(n, Capacity);
    for (size_t i = size_; i < n; ++i) data_[i] = T{};
    size_ = n;
  }
  void assign(std::span<const T> values) {
    size_ = std::min(values.size(), Capacity);
    std::copy_n(values.begin(), size_, data_.begin());
  }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  T* begin() { return data_.data(); }
  T* end() { return data_.data() + size_; }
  const T* begin() const { return data_.data(); }
  const T* end() const { return data_.data() + size_; }
  std::span<const T> span() const { return {data_.data(), size_}; }
  std::span<T> span() { return {data_.data(), size_}; }

  friend bool operator==(const FixedVector& a, const FixedVector& b) {
    return a.size_ == b.size_ && std::equal(a.begin(), a.end(), b.begin());
  }

 private:
  std::array<T, Capacity> data_{};
  size_t size_ = 0;
};

}  // namespace masa::msg
