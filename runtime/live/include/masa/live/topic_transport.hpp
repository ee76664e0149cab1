#pragma once
// Topics to and from other processes (the DDS transport implements it). The live executor
// calls advertise/subscribe before start(), send() from its own sender thread (never from an
// agent or the audio thread), and the transport calls the subscribe callback from its thread.
#include <functional>
#include <string>

#include "masa/runtime/topic_type.hpp"

namespace masa::live {

class TopicTransport {
 public:
  virtual ~TopicTransport() = default;
  virtual int advertise(const std::string& topic, const rt::TopicType& type) = 0;
  virtual void subscribe(const std::string& topic, const rt::TopicType& type, std::function<void(const void*)> deliver) = 0;
  virtual void start() = 0;
  virtual void stop() = 0;
  virtual void send(int handle, const void* message) = 0;
};

}  // namespace masa::live
