#pragma once
// The DDS transport: one participant per process on ROS_DOMAIN_ID, one writer or reader per
// (topic, direction), ROS 2 names and QoS (reliable, volatile, keep-last 10; audio 100).
// Malformed samples (see TypeSupport::from_c) are dropped and counted per reader.
//
// Threads: write() may be called from any one thread per writer (never the audio thread: DDS
// locks and allocates). Reader callbacks run on the transport's own reader thread.
#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <dds/dds.h>
#include <nlohmann/json.hpp>

#include "masa/dds/type_support.hpp"

namespace masa::dds {

struct TransportOptions {
  int domain = -1;               // -1: ROS_DOMAIN_ID (0 when unset)
  bool type_information = true;  // false: register types as a ROS 2 middleware does
  // A keystore (masa keystore DIR; masa/dds/security.hpp): the participant authenticates, is
  // access-controlled and encrypts. Empty: the environment's MASA_DDS_SECURITY, else none.
  std::string security_dir;
};

struct ReaderCounters {
  std::atomic<uint64_t> received{0};   // delivered to the callback
  std::atomic<uint64_t> malformed{0};  // dropped by the checks of TypeSupport::from_c
};

class DdsTransport {
 public:
  using Receive = std::function<void(const void* message)>;

  // Throws std::runtime_error (ROS_DOMAIN_ID invalid, participant not created).
  explicit DdsTransport(TransportOptions options = {});
  ~DdsTransport();
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  int domain() const { return domain_; }
  bool secure() const { return !security_dir_.empty(); }
  // Throws std::runtime_error when the type has no DDS mapping or DDS refuses the entity.
  int add_writer(const std::string& ros_topic, const std::string& ros_type);
  int add_reader(const std::string& ros_topic, const std::string& ros_type, Receive on_message);
  // Starts the reader thread (after every add_reader).
  void start();
  void stop();

  // Returns false when DDS reported an error.
  bool write(int writer, const void* message);
  // Remote and local readers matched to this writer.
  uint32_t matched_readers(int writer) const;
  uint32_t matched_writers(int reader) const;
  const ReaderCounters& counters(int reader) const { return *readers_[static_cast<size_t>(reader)]->counters; }
  std::string last_malformed_reason(int reader) const;
  const std::string& reader_topic(int reader) const { return readers_[static_cast<size_t>(reader)]->ros_topic; }
  size_t reader_count() const { return readers_.size(); }
  uint64_t write_errors() const { return write_errors_.load(); }
  // {"domain", "readers": [{topic, type, received, malformed, last_malformed, matched}], "writers": [...]}
  nlohmann::json statistics() const;

 private:
  struct Writer {
    dds_entity_t entity = 0;
    const TypeSupport* ts = nullptr;
    std::string ros_topic;
    std::vector<std::max_align_t> wire;
    std::atomic<uint64_t> written{0};
  };
  struct Reader {
    dds_entity_t entity = 0;
    dds_entity_t condition = 0;
    const TypeSupport* ts = nullptr;
    std::string ros_topic;
    Receive cb;
    std::vector<std::max_align_t> message;
    std::unique_ptr<ReaderCounters> counters = std::make_unique<ReaderCounters>();
    std::string last_reason;
  };
  dds_entity_t topic_for(const std::string& ros_topic, const TypeSupport& ts);
  void read_loop();
  void take_all(Reader& r);

  TransportOptions options_;
  std::string security_dir_;
  int domain_ = 0;
  dds_entity_t participant_ = 0;
  dds_entity_t waitset_ = 0;
  dds_entity_t stop_guard_ = 0;
  std::map<std::string, dds_entity_t> topics_;
  std::deque<dds_topic_descriptor_t> descriptors_;  // stable addresses for the no-type-info copies
  std::vector<std::unique_ptr<Writer>> writers_;
  std::vector<std::unique_ptr<Reader>> readers_;
  mutable std::mutex reason_mutex_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<uint64_t> write_errors_{0};
};

}  // namespace masa::dds
