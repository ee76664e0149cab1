#pragma once
// The in-process message bus of the offline executor: one FIFO per topic holding copies of the
// published messages until they are due. Single-threaded by design (the offline executor).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "masa/runtime/agent.hpp"
#include "masa/runtime/topic_type.hpp"

namespace masa::rt {

class AgentHost;

struct TopicSettings {
  double latency_s = 0.0;  // extra delivery delay; 0 = the next block
  size_t depth = 64;       // undelivered messages kept; the oldest is dropped beyond that
  int audio_channels = 1;  // for JackAudio topics: how the recorder de-interleaves them
};

class TopicQueue {
 public:
  struct Entry {
    TimePoint published;
    int64_t due_sample = 0;
    uint64_t sequence = 0;
    const AgentHost* publisher = nullptr;
  };
  struct Subscriber {
    SubscriptionBase* subscription;
    AgentHost* host;
  };

  TopicQueue(std::string name, const TopicType& type, TopicSettings settings);

  const std::string& name() const { return name_; }
  const TopicType& type() const { return *type_; }
  const TopicSettings& settings() const { return settings_; }
  std::vector<Subscriber>& subscribers() { return subscribers_; }
  const std::vector<Subscriber>& subscribers() const { return subscribers_; }
  std::vector<const AgentHost*>& publishers() { return publishers_; }
  const std::vector<const AgentHost*>& publishers() const { return publishers_; }

  // Copies the message in. Returns false when the queue was full and the oldest was dropped.
  bool push(const void* message, const Entry& entry);
  bool empty() const { return count_ == 0; }
  const Entry& front_entry() const { return entries_[head_]; }
  const void* front_message() const { return storage_.get() + head_ * type_->size; }
  void pop();
  uint64_t published() const { return next_sequence_; }
  uint64_t dropped() const { return dropped_; }
  uint64_t next_sequence() { return next_sequence_++; }

 private:
  std::string name_;
  const TopicType* type_;
  TopicSettings settings_;
  std::vector<Subscriber> subscribers_;
  std::vector<const AgentHost*> publishers_;
  // depth slots, allocated once and never zeroed: the pages of slots never written are never
  // touched, so a deep queue costs memory only for what is in flight (the ring restarts at slot 0
  // whenever it empties).
  std::unique_ptr<unsigned char[]> storage_;
  std::vector<Entry> entries_;
  size_t head_ = 0, count_ = 0;
  uint64_t next_sequence_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace masa::rt
