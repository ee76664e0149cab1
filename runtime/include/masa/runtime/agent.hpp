#pragma once
// The agent API (docs/design.md §3.2 rule 2). An agent declares its ports, topics, parameters, timers and
// counters once in declare(), then lives through configure → activate → process… → deactivate.
// It cannot tell how it is hosted: the same object runs under every executor.
//
//   class Gain : public rt::Agent {
//     void declare(rt::Declaration& d) override {
//       d.doc("Scales its input.");
//       in_ = &d.audio_input("in", {48000, 1, "signal"});
//       out_ = &d.audio_output("out", {48000, 1, "scaled signal"});
//       d.param("gain", &gain_, "linear gain").range(0, 10);
//     }
//     void process(const rt::Block&) override { ... }
//   };
//   MASA_REGISTER_AGENT(Gain, "gain");
//
// process() is the one real-time path: no allocation, no lock, no I/O, no logging. Raise a
// declared Warning or bump a Counter instead; the host reports them.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "masa/array_geometry/array_geometry.hpp"
#include "masa/runtime/deferred_work.hpp"
#include "masa/runtime/parameters.hpp"
#include "masa/runtime/statistics.hpp"
#include "masa/runtime/time.hpp"

namespace masa::rt {

// Thrown by configure() (and by the graph builder) with a message for the user.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct AudioPortSpec {
  int rate = kSampleRate;
  int channels = 0;  // inputs: 0 = as many as the source has; outputs: 0 = as many as the first input
  std::string doc;
};

// Largest number of frames a port at `rate` may carry in one block.
int max_frames_per_block(int rate);

// Planar audio owned by the host; an agent reads inputs and writes outputs in process().
class AudioBuffer {
 public:
  int rate() const { return spec_.rate; }
  int channels() const { return channels_; }
  int frames() const { return frames_; }
  int max_frames() const { return max_frames_; }
  const std::string& name() const { return name_; }
  const AudioPortSpec& spec() const { return spec_; }

  void allocate(int channels);  // host side, before configure
  void set_frames(int n) { frames_ = n < 0 ? 0 : (n > max_frames_ ? max_frames_ : n); }
  // The valid frames of channel c.
  std::span<const float> channel(int c) const {
    return {data_.data() + static_cast<size_t>(c) * max_frames_, static_cast<size_t>(frames_)};
  }
  // All max_frames() of channel c, for whoever fills the buffer (the host for inputs, the agent
  // for outputs), before set_frames().
  std::span<float> writable(int c) {
    return {data_.data() + static_cast<size_t>(c) * max_frames_, static_cast<size_t>(max_frames_)};
  }

 protected:
  AudioBuffer(std::string name, AudioPortSpec spec) : name_(std::move(name)), spec_(std::move(spec)) {}

 private:
  std::string name_;
  AudioPortSpec spec_;
  int channels_ = 0;
  int frames_ = 0;
  int max_frames_ = 0;
  std::vector<float> data_;
};

class AudioInput : public AudioBuffer {
 public:
  AudioInput(std::string name, AudioPortSpec spec) : AudioBuffer(std::move(name), std::move(spec)) {}
  bool connected() const { return connected_; }
  void mark_connected() { connected_ = true; }

 private:
  bool connected_ = false;
};

// Outputs: the agent writes channel(c)[0..n) and calls set_frames(n). A 48 kHz output starts
// every block with frames = 1024.
class AudioOutput : public AudioBuffer {
 public:
  AudioOutput(std::string name, AudioPortSpec spec) : AudioBuffer(std::move(name), std::move(spec)) {}
  using AudioBuffer::channel;
  std::span<float> channel(int c) { return writable(c); }
};

// What a subscriber learns besides the message itself.
struct MessageInfo {
  TimePoint published;  // sample clock when it was published (end of the publishing block)
  TimePoint delivered;  // sample clock when it was handed over
  uint64_t sequence = 0;
};

// Host-side sink the publishers push into (implemented by the bus of each executor).
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void publish(int topic_index, const void* message) = 0;
};

struct TopicType;  // topic_type.hpp: how the bus stores, records and maps one message type
template <class T>
const TopicType& topic_type_of();  // instantiated for every message type in topic_type.cpp

class PublisherBase {
 public:
  PublisherBase(std::string topic, const TopicType& type, const char* ros_type, std::string doc)
      : topic_(std::move(topic)), type_(&type), ros_type_(ros_type), doc_(std::move(doc)) {}
  virtual ~PublisherBase() = default;
  const std::string& topic() const { return topic_; }
  const char* ros_type() const { return ros_type_; }
  const TopicType& type() const { return *type_; }
  const std::string& doc() const { return doc_; }
  void bind(MessageSink* sink, int topic_index, std::string resolved_topic) {
    sink_ = sink;
    topic_index_ = topic_index;
    resolved_ = std::move(resolved_topic);
  }
  const std::string& resolved_topic() const { return resolved_.empty() ? topic_ : resolved_; }
  int topic_index() const { return topic_index_; }
  bool bound() const { return sink_ != nullptr; }
  uint64_t published() const { return published_; }

 protected:
  void push(const void* message) {
    ++published_;
    if (sink_ != nullptr) sink_->publish(topic_index_, message);
  }

 private:
  std::string topic_;
  const TopicType* type_;
  const char* ros_type_;
  std::string doc_;
  std::string resolved_;
  MessageSink* sink_ = nullptr;
  int topic_index_ = -1;
  uint64_t published_ = 0;
};

template <class T>
class Publisher : public PublisherBase {
 public:
  Publisher(std::string topic, std::string doc)
      : PublisherBase(std::move(topic), topic_type_of<T>(), T::kRosType, std::move(doc)) {}
  // Copies the message into the bus; no allocation.
  void publish(const T& message) { push(&message); }
};

class SubscriptionBase {
 public:
  SubscriptionBase(std::string topic, const TopicType& type, const char* ros_type, std::string doc)
      : topic_(std::move(topic)), type_(&type), ros_type_(ros_type), doc_(std::move(doc)) {}
  virtual ~SubscriptionBase() = default;
  const std::string& topic() const { return topic_; }
  const char* ros_type() const { return ros_type_; }
  const TopicType& type() const { return *type_; }
  const std::string& doc() const { return doc_; }
  virtual void deliver(const void* message, const MessageInfo& info) = 0;

 private:
  std::string topic_;
  const TopicType* type_;
  const char* ros_type_;
  std::string doc_;
};

template <class T>
class Subscription : public SubscriptionBase {
 public:
  using Callback = std::function<void(const T&, const MessageInfo&)>;
  Subscription(std::string topic, std::string doc, Callback cb)
      : SubscriptionBase(std::move(topic), topic_type_of<T>(), T::kRosType, std::move(doc)), cb_(std::move(cb)) {}
  void deliver(const void* message, const MessageInfo& info) override { cb_(*static_cast<const T*>(message), info); }

 private:
  Callback cb_;
};

// A periodic callback on the sample clock. The period may be changed in configure().
class Timer {
 public:
  Timer(std::string name, std::string doc, double period_s, std::function<void(TimePoint)> cb)
      : name_(std::move(name)), doc_(std::move(doc)), period_s_(period_s), cb_(std::move(cb)) {}
  const std::string& name() const { return name_; }
  const std::string& doc() const { return doc_; }
  double period_seconds() const { return period_s_; }
  void set_period(double s) { period_s_ = s; }
  void fire(TimePoint now) { cb_(now); }

 private:
  std::string name_, doc_;
  double period_s_;
  std::function<void(TimePoint)> cb_;
};

// Everything an agent says about itself. Built once per agent object by declare().
class Declaration {
 public:
  void doc(std::string text) { doc_ = std::move(text); }
  void latency_doc(std::string text) { latency_doc_ = std::move(text); }

  AudioInput& audio_input(std::string name, AudioPortSpec spec);
  AudioOutput& audio_output(std::string name, AudioPortSpec spec);

  template <class T>
  Publisher<T>& publisher(std::string topic, std::string doc) {
    auto p = std::make_unique<Publisher<T>>(std::move(topic), std::move(doc));
    auto& ref = *p;
    publishers_.push_back(std::move(p));
    return ref;
  }

  template <class T>
  Subscription<T>& subscribe(std::string topic, std::string doc, typename Subscription<T>::Callback cb) {
    auto s = std::make_unique<Subscription<T>>(std::move(topic), std::move(doc), std::move(cb));
    auto& ref = *s;
    subscriptions_.push_back(std::move(s));
    return ref;
  }

  template <class Value>
  ParamDecl& param(std::string name, Value* target, std::string doc) {
    params_.emplace_back(std::move(name), target, std::move(doc));
    return params_.back();
  }

  Timer& timer(std::string name, std::string doc, double period_s, std::function<void(TimePoint)> cb);
  Counter& counter(std::string name, std::string doc);
  Warning& warning(std::string name, std::string text);

  // Read side (hosts, docs).
  const std::string& doc() const { return doc_; }
  const std::string& latency_doc() const { return latency_doc_; }
  std::vector<std::unique_ptr<AudioInput>>& inputs() { return inputs_; }
  std::vector<std::unique_ptr<AudioOutput>>& outputs() { return outputs_; }
  const std::vector<std::unique_ptr<AudioInput>>& inputs() const { return inputs_; }
  const std::vector<std::unique_ptr<AudioOutput>>& outputs() const { return outputs_; }
  std::vector<std::unique_ptr<PublisherBase>>& publishers() { return publishers_; }
  const std::vector<std::unique_ptr<PublisherBase>>& publishers() const { return publishers_; }
  std::vector<std::unique_ptr<SubscriptionBase>>& subscriptions() { return subscriptions_; }
  const std::vector<std::unique_ptr<SubscriptionBase>>& subscriptions() const { return subscriptions_; }
  std::deque<ParamDecl>& params() { return params_; }
  const std::deque<ParamDecl>& params() const { return params_; }
  std::deque<Timer>& timers() { return timers_; }
  const std::deque<Timer>& timers() const { return timers_; }
  std::deque<Counter>& counters() { return counters_; }
  const std::deque<Counter>& counters() const { return counters_; }
  std::deque<Warning>& warnings() { return warnings_; }
  const std::deque<Warning>& warnings() const { return warnings_; }
  ParamDecl* find_param(const std::string& name);

 private:
  std::string doc_;
  std::string latency_doc_;
  std::vector<std::unique_ptr<AudioInput>> inputs_;
  std::vector<std::unique_ptr<AudioOutput>> outputs_;
  std::vector<std::unique_ptr<PublisherBase>> publishers_;
  std::vector<std::unique_ptr<SubscriptionBase>> subscriptions_;
  std::deque<ParamDecl> params_;  // deque: references stay valid while declaring
  std::deque<Timer> timers_;
  std::deque<Counter> counters_;
  std::deque<Warning> warnings_;
};

// What configure() may use. Paths, geometry and a logger for set-up time messages.
struct ConfigureContext {
  std::string instance_name;                      // the agent's name in the set
  const ArrayGeometry* array = nullptr;           // the set's array, when it has one
  std::filesystem::path data_dir;                 // where configs/ and models/ live
  std::function<void(const std::string&)> info;   // set-up time logging (never in process())
  std::function<void(const std::string&)> warn;
  // Where work taken off the audio path runs (deferred_work.hpp): the live executor gives a
  // worker thread; empty means synchronously at its due time on the sample clock (offline).
  DeferredWorkFactory deferred_work;
  std::unique_ptr<DeferredWork> make_deferred_work() const {
    return deferred_work ? deferred_work() : make_synchronous_work();
  }
  // Resolves a path relative to data_dir unless absolute.
  std::filesystem::path resolve(const std::filesystem::path& p) const {
    return p.is_absolute() ? p : data_dir / p;
  }
};

// Time source the host gives the agent; offline it is the simulated sample clock.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimePoint now() const = 0;
};

class Agent {
 public:
  virtual ~Agent() = default;
  virtual void declare(Declaration& d) = 0;
  // Heavy set-up: allocate, load models. Throw ConfigError with a message for the user.
  virtual void configure(const ConfigureContext&) {}
  virtual void activate() {}
  // One block of input. Real-time: no allocation, no lock, no I/O, no logging.
  virtual void process(const Block&) {}
  virtual void deactivate() {}
  // Algorithmic latency in 48 kHz samples, valid after configure().
  virtual int64_t latency_samples() const { return 0; }

  void attach_clock(const Clock* clock) { clock_ = clock; }

 protected:
  TimePoint now() const { return clock_ ? clock_->now() : TimePoint{}; }

 private:
  const Clock* clock_ = nullptr;
};

}  // namespace masa::rt
