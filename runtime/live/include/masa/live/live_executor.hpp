#pragma once
// The live executor (docs/design.md §3.3): the agents of a graph, each on its own worker thread, driven by
// the JACK period clock. The JACK process callback only copies: mic samples into one lock-free
// ring per agent, and agent audio out of one ring per exported output. Workers deliver the
// messages due, fire timers and call process() once per period, exactly as the offline
// executor does, but concurrently. Topics between agents of the graph go through lock-free
// rings; topics to other processes go through a TopicTransport (DDS).
//
// Without JACK (use_jack = false) a ticker thread makes the periods from the steady clock, with
// silent input: enough for agents that only exchange messages.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "masa/live/topic_transport.hpp"
#include "masa/runtime/graph.hpp"

namespace masa::live {

struct LiveOptions {
  std::string client_name = "masa";  // JACK client name (the server may make it unique)
  bool use_jack = true;
  bool single_agent_port_names = false;  // ports "PORT_c" instead of "AGENT_PORT_c" (masa agent)
  TopicTransport* transport = nullptr;   // topics to/from other processes; nullptr = none
  size_t audio_ring_periods = 32;        // slack between the callback and each worker (0.68 s)
  std::function<void(const std::string&)> log;
};

class LiveExecutor : public rt::MessageSink {
 public:
  LiveExecutor(rt::Graph& graph, LiveOptions options);
  ~LiveExecutor() override;
  LiveExecutor(const LiveExecutor&) = delete;
  LiveExecutor& operator=(const LiveExecutor&) = delete;

  // Opens JACK (checks 48 kHz / 1024 frames), configures and activates every agent, starts the
  // workers. Throws rt::ConfigError with a message for the user.
  void start(const rt::ConfigureContext& base);
  // Stops the clock, joins the workers, deactivates the agents. Idempotent.
  void stop();

  void publish(int topic_index, const void* message) override;

  // Full JACK port names ("client:input_1"), valid after start().
  const std::vector<std::string>& input_ports() const { return input_port_names_; }
  const std::vector<std::string>& output_ports() const { return output_port_names_; }
  const std::string& client_name() const { return client_name_; }
  // Connects two JACK ports by full name; returns an error text or "" (already connected is ok).
  std::string connect(const std::string& from, const std::string& to);
  bool jack_shut_down() const { return jack_gone_.load(); }
  // The JACK process thread (valid after start() with JACK), for tests that watch it.
  unsigned long process_thread() const;

  uint64_t periods() const { return periods_.load(); }
  uint64_t xruns() const { return xruns_.load(); }
  // Per agent: process calls and times, dropped periods (worker too slow), message drops.
  nlohmann::json statistics() const;

  // JACK trampolines (public for the C callbacks).
  int on_process(uint32_t nframes);
  void on_xrun() { xruns_.fetch_add(1, std::memory_order_relaxed); }
  void on_shutdown() { jack_gone_.store(true); }

  struct Impl;

 private:
  void produce_period(const float* const* mic, uint32_t nframes);
  void ticker_loop();

  rt::Graph& graph_;
  LiveOptions options_;
  std::unique_ptr<Impl> impl_;
  std::string client_name_;
  std::vector<std::string> input_port_names_, output_port_names_;
  std::atomic<uint64_t> periods_{0}, xruns_{0};
  std::atomic<bool> jack_gone_{false};
  std::atomic<bool> running_{false};
  std::thread ticker_;
  bool started_ = false;
};

}  // namespace masa::live
