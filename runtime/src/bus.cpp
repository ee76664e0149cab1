#include "masa/runtime/bus.hpp"

#include <cstring>

namespace masa::rt {

TopicQueue::TopicQueue(std::string name, const TopicType& type, TopicSettings settings)
    : name_(std::move(name)), type_(&type), settings_(settings) {
  if (settings_.depth == 0) settings_.depth = 1;
  storage_.reset(new unsigned char[settings_.depth * type_->size]);  // default-initialised: untouched
  entries_.resize(settings_.depth);
}

bool TopicQueue::push(const void* message, const Entry& entry) {
  bool kept_all = true;
  if (count_ == settings_.depth) {
    pop();
    ++dropped_;
    kept_all = false;
  }
  const size_t slot = (head_ + count_) % settings_.depth;
  std::memcpy(storage_.get() + slot * type_->size, message, type_->size);
  entries_[slot] = entry;
  ++count_;
  return kept_all;
}

void TopicQueue::pop() {
  if (count_ == 0) return;
  head_ = (head_ + 1) % settings_.depth;
  if (--count_ == 0) head_ = 0;
}

}  // namespace masa::rt
