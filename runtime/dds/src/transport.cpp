#include "masa/dds/transport.hpp"

#include <cstdlib>
#include <stdexcept>

#include "masa/dds/ros_names.hpp"
#include "masa/dds/security.hpp"

namespace masa::dds {
namespace {

std::runtime_error dds_error(const std::string& what, dds_return_t rc) {
  return std::runtime_error("DDS: " + what + ": " + dds_strretcode(rc));
}

dds_qos_t* ros_qos(int depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

size_t words(size_t bytes) { return (bytes + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t); }

}  // namespace

DdsTransport::DdsTransport(TransportOptions options) : options_(options) {
  try {
    domain_ = options_.domain >= 0 ? options_.domain : ros_domain_id();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  security_dir_ = options_.security_dir;
  if (security_dir_.empty()) {
    if (const char* env = std::getenv("MASA_DDS_SECURITY"); env != nullptr) security_dir_ = env;
  }
  dds_qos_t* qos = nullptr;
  if (!security_dir_.empty()) {
    qos = dds_create_qos();
    try {
      set_security_properties(qos, security_dir_);
    } catch (...) {
      dds_delete_qos(qos);
      throw;
    }
  }
  participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_), qos, nullptr);
  if (qos != nullptr) dds_delete_qos(qos);
  if (participant_ < 0) {
    throw dds_error("cannot create a participant on domain " + std::to_string(domain_) +
                        (security_dir_.empty() ? "" : " with the keystore " + security_dir_ +
                                                          " (its certificates or signed documents were refused)"),
                    participant_);
  }
  waitset_ = dds_create_waitset(participant_);
  stop_guard_ = dds_create_guardcondition(participant_);
  if (waitset_ < 0 || stop_guard_ < 0) throw std::runtime_error("DDS: cannot create the reader waitset");
  dds_waitset_attach(waitset_, stop_guard_, 0);
}

DdsTransport::~DdsTransport() {
  stop();
  if (participant_ > 0) dds_delete(participant_);
}

dds_entity_t DdsTransport::topic_for(const std::string& ros_topic, const TypeSupport& ts) {
  const std::string name = dds_topic_name(ros_topic);
  if (auto it = topics_.find(name); it != topics_.end()) return it->second;
  const dds_topic_descriptor_t* desc = ts.descriptor;
  if (!options_.type_information) {
    descriptors_.push_back(without_type_information(*ts.descriptor));
    desc = &descriptors_.back();
  }
  dds_entity_t t = dds_create_topic(participant_, desc, name.c_str(), nullptr, nullptr);
  if (t < 0) throw dds_error("cannot create topic " + name + " (" + ts.descriptor->m_typename + ")", t);
  topics_.emplace(name, t);
  return t;
}

int DdsTransport::add_writer(const std::string& ros_topic, const std::string& ros_type) {
  const TypeSupport* ts = find_type_support(ros_type);
  if (ts == nullptr) throw std::runtime_error("DDS: message type " + ros_type + " (topic " + ros_topic + ") has no DDS mapping");
  auto w = std::make_unique<Writer>();
  w->ts = ts;
  w->ros_topic = ros_topic;
  w->wire.resize(words(ts->wire_size));
  dds_qos_t* q = ros_qos(ts->depth);
  w->entity = dds_create_writer(participant_, topic_for(ros_topic, *ts), q, nullptr);
  dds_delete_qos(q);
  if (w->entity < 0) throw dds_error("cannot create a writer on " + ros_topic, w->entity);
  dds_set_status_mask(w->entity, DDS_PUBLICATION_MATCHED_STATUS);
  writers_.push_back(std::move(w));
  return static_cast<int>(writers_.size() - 1);
}

int DdsTransport::add_reader(const std::string& ros_topic, const std::string& ros_type, Receive on_message) {
  if (running_) throw std::logic_error("DdsTransport::add_reader after start()");
  const TypeSupport* ts = find_type_support(ros_type);
  if (ts == nullptr) throw std::runtime_error("DDS: message type " + ros_type + " (topic " + ros_topic + ") has no DDS mapping");
  auto r = std::make_unique<Reader>();
  r->ts = ts;
  r->ros_topic = ros_topic;
  r->cb = std::move(on_message);
  r->message.resize(words(ts->message_size));
  dds_qos_t* q = ros_qos(ts->depth);
  r->entity = dds_create_reader(participant_, topic_for(ros_topic, *ts), q, nullptr);
  dds_delete_qos(q);
  if (r->entity < 0) throw dds_error("cannot create a reader on " + ros_topic, r->entity);
  dds_set_status_mask(r->entity, DDS_SUBSCRIPTION_MATCHED_STATUS);
  r->condition = dds_create_readcondition(r->entity, DDS_ANY_STATE);
  dds_waitset_attach(waitset_, r->condition, static_cast<dds_attach_t>(readers_.size() + 1));
  readers_.push_back(std::move(r));
  return static_cast<int>(readers_.size() - 1);
}

void DdsTransport::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { read_loop(); });
}

void DdsTransport::stop() {
  if (!running_.exchange(false)) return;
  dds_set_guardcondition(stop_guard_, true);
  if (thread_.joinable()) thread_.join();
}

bool DdsTransport::write(int writer, const void* message) {
  Writer& w = *writers_[static_cast<size_t>(writer)];
  w.ts->to_c(message, w.wire.data());
  const dds_return_t rc = dds_write(w.entity, w.wire.data());
  if (rc != DDS_RETCODE_OK) {
    write_errors_.fetch_add(1);
    return false;
  }
  w.written.fetch_add(1, std::memory_order_relaxed);
  return true;
}

uint32_t DdsTransport::matched_readers(int writer) const {
  dds_publication_matched_status_t st{};
  dds_get_publication_matched_status(writers_[static_cast<size_t>(writer)]->entity, &st);
  return st.current_count;
}

uint32_t DdsTransport::matched_writers(int reader) const {
  dds_subscription_matched_status_t st{};
  dds_get_subscription_matched_status(readers_[static_cast<size_t>(reader)]->entity, &st);
  return st.current_count;
}

std::string DdsTransport::last_malformed_reason(int reader) const {
  std::lock_guard lock(reason_mutex_);
  return readers_[static_cast<size_t>(reader)]->last_reason;
}

nlohmann::json DdsTransport::statistics() const {
  nlohmann::json readers = nlohmann::json::array(), writers = nlohmann::json::array();
  for (size_t i = 0; i < readers_.size(); ++i) {
    const Reader& r = *readers_[i];
    readers.push_back({{"topic", r.ros_topic},
                       {"type", r.ts->ros_type},
                       {"received", r.counters->received.load()},
                       {"malformed", r.counters->malformed.load()},
                       {"last_malformed", last_malformed_reason(static_cast<int>(i))},
                       {"matched", matched_writers(static_cast<int>(i))}});
  }
  for (size_t i = 0; i < writers_.size(); ++i) {
    const Writer& w = *writers_[i];
    writers.push_back({{"topic", w.ros_topic}, {"type", w.ts->ros_type}, {"written", w.written.load()}, {"matched", matched_readers(static_cast<int>(i))}});
  }
  return {{"domain", domain_}, {"readers", readers}, {"writers", writers}, {"write_errors", write_errors_.load()}};
}

void DdsTransport::read_loop() {
  std::vector<dds_attach_t> fired(readers_.size() + 1);
  while (running_) {
    const dds_return_t n = dds_waitset_wait(waitset_, fired.data(), fired.size(), DDS_MSECS(200));
    if (!running_) break;
    if (n <= 0) continue;
    for (auto& r : readers_) take_all(*r);  // cheap when empty; avoids missing a reader
  }
}

void DdsTransport::take_all(Reader& r) {
  constexpr int kBatch = 16;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  for (;;) {
    samples[0] = nullptr;  // loan
    const dds_return_t n = dds_take(r.entity, samples, infos, kBatch, kBatch);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      if (const char* why = r.ts->from_c(samples[i], r.message.data())) {
        r.counters->malformed.fetch_add(1);
        std::lock_guard lock(reason_mutex_);
        r.last_reason = why;
        continue;
      }
      r.counters->received.fetch_add(1);
      if (r.cb) r.cb(r.message.data());
    }
    dds_return_loan(r.entity, samples, n);
    if (n < kBatch) return;
  }
}

}  // namespace masa::dds
