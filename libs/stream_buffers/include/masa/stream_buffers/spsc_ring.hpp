#pragma once
// A single-producer single-consumer ring of fixed-size slots, lock-free and allocation-free
// after construction: the JACK callback and the agent workers hand blocks and messages over
// through these. The producer writes into write_slot() and commit()s; the consumer reads
// read_slot() and release()s. Written by hand because jack_ringbuffer copies bytes twice and
// has no slot notion.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

namespace masa::buffers {

class SpscSlots {
 public:
  SpscSlots(size_t slot_bytes, size_t slots)
      : slot_bytes_(round_up(slot_bytes)), slots_(slots < 1 ? 1 : slots),
        data_(new std::max_align_t[(slot_bytes_ * (slots_ + 1)) / sizeof(std::max_align_t)]) {}

  size_t slot_bytes() const { return slot_bytes_; }
  size_t capacity() const { return slots_; }

  // Producer side. nullptr when full.
  void* write_slot() {
    const size_t w = write_.load(std::memory_order_relaxed);
    const size_t next = w + 1 == slots_ + 1 ? 0 : w + 1;
    if (next == read_.load(std::memory_order_acquire)) return nullptr;
    return bytes() + w * slot_bytes_;
  }
  void commit() {
    const size_t w = write_.load(std::memory_order_relaxed);
    write_.store(w + 1 == slots_ + 1 ? 0 : w + 1, std::memory_order_release);
  }

  // Consumer side. nullptr when empty.
  const void* read_slot() const {
    const size_t r = read_.load(std::memory_order_relaxed);
    if (r == write_.load(std::memory_order_acquire)) return nullptr;
    return bytes() + r * slot_bytes_;
  }
  void* read_slot_mutable() { return const_cast<void*>(static_cast<const SpscSlots*>(this)->read_slot()); }
  void release() {
    const size_t r = read_.load(std::memory_order_relaxed);
    read_.store(r + 1 == slots_ + 1 ? 0 : r + 1, std::memory_order_release);
  }

  // Approximate from either side.
  size_t size() const {
    const size_t w = write_.load(std::memory_order_acquire), r = read_.load(std::memory_order_acquire);
    return w >= r ? w - r : w + slots_ + 1 - r;
  }

 private:
  static size_t round_up(size_t n) {
    const size_t a = sizeof(std::max_align_t);
    return ((n < 1 ? 1 : n) + a - 1) / a * a;
  }
  unsigned char* bytes() const { return reinterpret_cast<unsigned char*>(data_.get()); }

  size_t slot_bytes_;
  size_t slots_;  // usable slots; one more is kept empty to tell full from empty
  std::unique_ptr<std::max_align_t[]> data_;
  alignas(64) std::atomic<size_t> write_{0};
  alignas(64) std::atomic<size_t> read_{0};
};

}  // namespace masa::buffers
