#pragma once
// The DDS transport seen by the live executor: topics of other processes (`masa agent`).
#include <memory>

#include "masa/dds/transport.hpp"
#include "masa/live/topic_transport.hpp"

namespace masa::dds {

class LiveDdsTransport : public live::TopicTransport {
 public:
  explicit LiveDdsTransport(TransportOptions options = {}) : dds_(options) {}
  int advertise(const std::string& topic, const rt::TopicType& type) override { return dds_.add_writer(topic, type.ros_type); }
  void subscribe(const std::string& topic, const rt::TopicType& type, std::function<void(const void*)> deliver) override {
    dds_.add_reader(topic, type.ros_type, std::move(deliver));
  }
  void start() override { dds_.start(); }
  void stop() override { dds_.stop(); }
  void send(int handle, const void* message) override { dds_.write(handle, message); }
  DdsTransport& dds() { return dds_; }

 private:
  DdsTransport dds_;
};

}  // namespace masa::dds
