#include "masa/live/live_executor.hpp"

#include <jack/jack.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <semaphore>

#include "masa/stream_buffers/spsc_ring.hpp"

namespace masa::live {
using buffers::SpscSlots;
namespace {

// What precedes every message in a ring.
struct MessageHeader {
  int64_t published = 0;  // sample clock at the end of the publishing block
  uint64_t sequence = 0;
};

// What precedes the mic samples of one period in an agent's tick ring.
struct TickHeader {
  int64_t start = 0;
  int32_t frames = 0;
};

// What precedes the planar samples of one block on an agent→agent edge.
struct EdgeHeader {
  int32_t frames = 0;
};

size_t message_ring_depth(const rt::TopicQueue& q) {
  size_t d = std::max<size_t>(q.settings().depth, 16);
  // Audio messages are 16 KiB; keep their rings within a few MiB.
  if (q.type().size > 4096) d = std::min<size_t>(d, 128);
  return std::min<size_t>(d, 1024);
}

class WorkerClock : public rt::Clock {
 public:
  rt::TimePoint now() const override { return rt::TimePoint{sample.load(std::memory_order_relaxed)}; }
  std::atomic<int64_t> sample{0};
};

}  // namespace

struct Inbox {
  int topic = -1;
  std::vector<rt::SubscriptionBase*> subscriptions;
  std::unique_ptr<SpscSlots> ring;
  std::atomic<uint64_t> dropped{0};  // full when the publisher pushed
};

struct Outbox {
  int topic = -1;
  int handle = -1;
  std::unique_ptr<SpscSlots> ring;
  std::atomic<uint64_t> dropped{0};
};

struct JackOut {
  int worker = -1;
  rt::AudioOutput* port = nullptr;
  std::vector<jack_port_t*> ports;
  std::unique_ptr<SpscSlots> ring;  // planar 1024 × channels per slot
  std::atomic<uint64_t> underruns{0};
  std::atomic<uint64_t> overruns{0};
};

struct Worker {
  int index = 0;
  rt::AgentHost* host = nullptr;
  WorkerClock clock;
  std::unique_ptr<SpscSlots> ticks;
  std::vector<int> input_edges;  // edges from the mic signal into this agent
  std::vector<size_t> input_edge_offset;  // float offset of each edge's channels in a tick slot
  std::vector<int> agent_edges;  // edges from another agent into this one
  std::vector<std::unique_ptr<Inbox>> inboxes;
  std::vector<std::vector<SpscSlots*>> routes;         // per topic: rings this agent publishes into
  std::vector<std::vector<std::atomic<uint64_t>*>> route_drops;
  std::vector<int> out_edges;                           // edges from this agent to another
  std::vector<SpscSlots*> in_edge_rings, out_edge_rings;  // parallel to agent_edges / out_edges
  std::vector<Worker*> out_edge_consumers;                // parallel to out_edges
  std::vector<JackOut*> jack_outs;
  std::counting_semaphore<1 << 20> wake{0};
  // Bumped (and waited on) when a block lands in one of in_edge_rings: an epoch, not a count,
  // so wake-ups that find their block already read cannot pile up.
  std::atomic<uint32_t> edge_epoch{0};
  std::thread thread;
  std::atomic<uint64_t> dropped_periods{0};  // the callback found the tick ring full
  // What statistics() reads while the worker runs: the worker copies its host's AgentStatistics
  // here after every block (relaxed: numbers for reports, not synchronisation; reading the plain
  // struct from another thread was a data race, found by TSan).
  struct Snapshot {
    std::atomic<uint64_t> calls{0}, received{0}, published{0}, timers{0};
    std::atomic<double> total_s{0.0}, max_s{0.0};
  } snap;
  std::vector<int64_t> timer_due, timer_count;
  std::vector<const float*> src_ptrs;
  int64_t block_end = 0;
};

struct LiveExecutor::Impl {
  jack_client_t* client = nullptr;
  std::vector<jack_port_t*> inputs;
  std::vector<std::unique_ptr<Worker>> workers;
  std::vector<std::unique_ptr<JackOut>> jack_outs;
  std::vector<std::unique_ptr<SpscSlots>> edge_rings;  // per graph edge (agent sources only)
  std::vector<std::unique_ptr<Outbox>> outboxes;
  std::vector<std::unique_ptr<Inbox>> transport_inboxes_owner;  // (owned by workers; kept for lookup)
  std::vector<std::vector<Inbox*>> transport_routes;           // per topic: inboxes fed by the transport
  std::vector<std::atomic<uint64_t>> topic_sequence;
  std::counting_semaphore<1 << 20> sender_wake{0};
  std::thread sender;
  std::atomic<bool> sender_running{false};
  std::atomic<bool> stopping{false};
  std::atomic<int64_t> sample_clock{0};  // written by the callback/ticker thread only
  std::vector<float> zeros;
  std::vector<std::max_align_t> transport_scratch;
  explicit Impl(size_t topics) : transport_routes(topics), topic_sequence(topics) {}
};

namespace {
thread_local Worker* tl_worker = nullptr;

extern "C" int jack_process_cb(jack_nframes_t n, void* arg) { return static_cast<LiveExecutor*>(arg)->on_process(n); }
extern "C" int jack_xrun_cb(void* arg) {
  static_cast<LiveExecutor*>(arg)->on_xrun();
  return 0;
}
extern "C" void jack_shutdown_cb(void* arg) { static_cast<LiveExecutor*>(arg)->on_shutdown(); }

void run_worker(Worker& w, rt::Graph& g, std::atomic<bool>& stopping);
}  // namespace

LiveExecutor::LiveExecutor(rt::Graph& graph, LiveOptions options)
    : graph_(graph), options_(std::move(options)), impl_(std::make_unique<Impl>(graph.topics.size())) {
  auto& I = *impl_;
  const size_t n_agents = graph_.agents.size();
  for (size_t a = 0; a < n_agents; ++a) {
    auto w = std::make_unique<Worker>();
    w->index = static_cast<int>(a);
    w->host = graph_.agents[a].get();
    w->routes.resize(graph_.topics.size());
    w->route_drops.resize(graph_.topics.size());
    w->host->agent().attach_clock(&w->clock);
    for (auto& p : w->host->declaration().publishers()) p->bind(this, p->topic_index(), p->resolved_topic());
    I.workers.push_back(std::move(w));
  }
  // Audio edges: mic edges ride in the tick ring, agent edges get a ring of their own.
  I.edge_rings.resize(graph_.edges.size());
  for (size_t e = 0; e < graph_.edges.size(); ++e) {
    const auto& edge = graph_.edges[e];
    Worker& dst = *I.workers[static_cast<size_t>(edge.dest_agent)];
    if (edge.source_agent < 0) {
      dst.input_edges.push_back(static_cast<int>(e));
    } else {
      dst.agent_edges.push_back(static_cast<int>(e));
      I.workers[static_cast<size_t>(edge.source_agent)]->out_edges.push_back(static_cast<int>(e));
      const size_t floats = edge.channels.size() * static_cast<size_t>(edge.source_port->max_frames());
      I.edge_rings[e] = std::make_unique<SpscSlots>(sizeof(EdgeHeader) + floats * sizeof(float), options_.audio_ring_periods);
      dst.in_edge_rings.push_back(I.edge_rings[e].get());
      I.workers[static_cast<size_t>(edge.source_agent)]->out_edge_rings.push_back(I.edge_rings[e].get());
      I.workers[static_cast<size_t>(edge.source_agent)]->out_edge_consumers.push_back(&dst);
    }
  }
  for (auto& w : I.workers) {
    size_t floats = 0;
    for (int e : w->input_edges) {
      w->input_edge_offset.push_back(floats);
      floats += graph_.edges[static_cast<size_t>(e)].channels.size() * rt::kBlockFrames;
    }
    w->ticks = std::make_unique<SpscSlots>(sizeof(TickHeader) + floats * sizeof(float), options_.audio_ring_periods);
    w->src_ptrs.resize(64);
    // 48 kHz outputs are exported to JACK.
    for (auto& out : w->host->declaration().outputs()) {
      if (out->rate() != rt::kSampleRate || out->channels() == 0) continue;
      auto jo = std::make_unique<JackOut>();
      jo->worker = w->index;
      jo->port = out.get();
      jo->ring = std::make_unique<SpscSlots>(static_cast<size_t>(out->channels()) * rt::kBlockFrames * sizeof(float),
                                             options_.audio_ring_periods);
      w->jack_outs.push_back(jo.get());
      I.jack_outs.push_back(std::move(jo));
    }
  }
  // Topics: one ring per (producer, subscriber agent, topic); the transport is a producer too.
  for (size_t t = 0; t < graph_.topics.size(); ++t) {
    rt::TopicQueue& q = *graph_.topics[t];
    const size_t slot = sizeof(MessageHeader) + q.type().size;
    std::vector<std::pair<Worker*, std::vector<rt::SubscriptionBase*>>> subs;
    for (auto& s : q.subscribers()) {
      Worker* sw = nullptr;
      for (auto& w : I.workers)
        if (w->host == s.host) sw = w.get();
      auto it = std::find_if(subs.begin(), subs.end(), [&](auto& p) { return p.first == sw; });
      if (it == subs.end()) subs.push_back({sw, {s.subscription}});
      else it->second.push_back(s.subscription);
    }
    std::vector<Worker*> pubs;
    for (const rt::AgentHost* ph : q.publishers())
      for (auto& w : I.workers)
        if (w->host == ph) pubs.push_back(w.get());
    for (Worker* pw : pubs) {
      for (auto& [sw, list] : subs) {
        auto in = std::make_unique<Inbox>();
        in->topic = static_cast<int>(t);
        in->subscriptions = list;
        in->ring = std::make_unique<SpscSlots>(slot, message_ring_depth(q));
        pw->routes[t].push_back(in->ring.get());
        pw->route_drops[t].push_back(&in->dropped);
        sw->inboxes.push_back(std::move(in));
      }
    }
    if (options_.transport == nullptr) continue;
    if (!pubs.empty()) {
      // Published here: goes out to other processes through the sender thread.
      for (Worker* pw : pubs) {
        auto ob = std::make_unique<Outbox>();
        ob->topic = static_cast<int>(t);
        ob->handle = options_.transport->advertise(q.name(), q.type());
        ob->ring = std::make_unique<SpscSlots>(slot, message_ring_depth(q));
        pw->routes[t].push_back(ob->ring.get());
        pw->route_drops[t].push_back(&ob->dropped);
        I.outboxes.push_back(std::move(ob));
      }
    } else if (!subs.empty()) {
      // Published elsewhere: the transport feeds the subscribers.
      for (auto& [sw, list] : subs) {
        auto in = std::make_unique<Inbox>();
        in->topic = static_cast<int>(t);
        in->subscriptions = list;
        in->ring = std::make_unique<SpscSlots>(slot, message_ring_depth(q));
        I.transport_routes[t].push_back(in.get());
        sw->inboxes.push_back(std::move(in));
      }
      const size_t topic = t;
      options_.transport->subscribe(q.name(), q.type(), [this, topic](const void* m) {
        auto& II = *impl_;
        const rt::TopicQueue& tq = *graph_.topics[topic];
        const uint64_t seq = II.topic_sequence[topic].fetch_add(1, std::memory_order_relaxed);
        for (Inbox* in : II.transport_routes[topic]) {
          void* s = in->ring->write_slot();
          if (s == nullptr) {
            in->dropped.fetch_add(1, std::memory_order_relaxed);
            continue;
          }
          // Remote messages carry no sample clock of ours: stamp them with the receiver's.
          auto* h = static_cast<MessageHeader*>(s);
          h->published = II.sample_clock.load(std::memory_order_relaxed);
          h->sequence = seq;
          std::memcpy(h + 1, m, tq.type().size);
          in->ring->commit();
        }
      });
    }
  }
}

LiveExecutor::~LiveExecutor() {
  try {
    stop();
  } catch (...) {
  }
}

void LiveExecutor::publish(int topic_index, const void* message) {
  Worker* w = tl_worker;
  if (w == nullptr) return;  // not published from an agent's thread: nowhere to route it
  const auto t = static_cast<size_t>(topic_index);
  const rt::TopicQueue& q = *graph_.topics[t];
  const uint64_t seq = impl_->topic_sequence[t].fetch_add(1, std::memory_order_relaxed);
  ++w->host->stats().messages_published;
  auto& rings = w->routes[t];
  for (size_t i = 0; i < rings.size(); ++i) {
    void* s = rings[i]->write_slot();
    if (s == nullptr) {
      w->route_drops[t][i]->fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto* h = static_cast<MessageHeader*>(s);
    h->published = w->block_end;
    h->sequence = seq;
    std::memcpy(h + 1, message, q.type().size);
    rings[i]->commit();
  }
  if (options_.transport != nullptr && !rings.empty()) impl_->sender_wake.release();
}

std::string LiveExecutor::connect(const std::string& from, const std::string& to) {
  if (impl_->client == nullptr) return "no JACK client";
  const int rc = jack_connect(impl_->client, from.c_str(), to.c_str());
  if (rc == 0 || rc == EEXIST) return "";
  return "cannot connect JACK port " + from + " to " + to + " (do both ports exist?)";
}

unsigned long LiveExecutor::process_thread() const {
  return impl_->client != nullptr ? static_cast<unsigned long>(jack_client_thread_id(impl_->client)) : 0UL;
}

void LiveExecutor::start(const rt::ConfigureContext& base) {
  if (started_) return;
  auto& I = *impl_;
  // 1. Configure and activate every agent, on this thread, as its worker would.
  for (auto& w : I.workers) {
    rt::ConfigureContext ctx = base;
    ctx.deferred_work = rt::make_threaded_work;
    ctx.instance_name = w->host->name();
    ctx.array = graph_.array ? &*graph_.array : nullptr;
    tl_worker = w.get();
    try {
      w->host->agent().configure(ctx);
    } catch (const rt::ConfigError& e) {
      tl_worker = nullptr;
      throw rt::ConfigError(w->host->name() + ": " + e.what());
    } catch (const std::exception& e) {
      tl_worker = nullptr;
      throw rt::ConfigError(w->host->name() + ": configure failed: " + e.what());
    }
    tl_worker = nullptr;
    w->timer_due.clear();
    w->timer_count.clear();
    for (auto& t : w->host->declaration().timers()) {
      if (!(t.period_seconds() > 0)) throw rt::ConfigError(w->host->name() + ": timer '" + t.name() + "' has no positive period");
      w->timer_due.push_back(rt::seconds_to_samples(t.period_seconds()));
      w->timer_count.push_back(1);
    }
  }
  // 2. JACK.
  I.zeros.assign(rt::kBlockFrames, 0.0f);
  if (options_.use_jack) {
    jack_status_t status{};
    I.client = jack_client_open(options_.client_name.c_str(), JackNoStartServer, &status);
    if (I.client == nullptr) {
      const char* server = std::getenv("JACK_DEFAULT_SERVER");
      throw rt::ConfigError(std::string("cannot connect to the JACK server '") + (server ? server : "default") +
                            "': is jackd running (e.g. jackd -d alsa -r 48000 -p 1024)?");
    }
    client_name_ = jack_get_client_name(I.client);
    const auto rate = jack_get_sample_rate(I.client);
    const auto period = jack_get_buffer_size(I.client);
    if (rate != static_cast<jack_nframes_t>(rt::kSampleRate) || period != static_cast<jack_nframes_t>(rt::kBlockFrames)) {
      jack_client_close(I.client);
      I.client = nullptr;
      throw rt::ConfigError("the JACK server runs at " + std::to_string(rate) + " Hz with " + std::to_string(period) +
                            "-frame periods; MASA needs 48000 Hz and 1024 frames (jackd -r 48000 -p 1024)");
    }
    bool any_mic = false;
    for (auto& w : I.workers) any_mic = any_mic || !w->input_edges.empty();
    if (any_mic) {
      for (int c = 0; c < graph_.input_channels; ++c) {
        const std::string name = "input_" + std::to_string(c + 1);
        jack_port_t* p = jack_port_register(I.client, name.c_str(), JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
        if (p == nullptr) throw rt::ConfigError("JACK: cannot register port " + name);
        I.inputs.push_back(p);
        input_port_names_.push_back(jack_port_name(p));
      }
    }
    for (auto& jo : I.jack_outs) {
      const auto& host = *I.workers[static_cast<size_t>(jo->worker)]->host;
      for (int c = 0; c < jo->port->channels(); ++c) {
        std::string name = options_.single_agent_port_names ? jo->port->name() : host.name() + "_" + jo->port->name();
        if (jo->port->channels() > 1 || !options_.single_agent_port_names) {
          name.push_back('_');
          name.append(std::to_string(c + 1));
        }
        jack_port_t* p = jack_port_register(I.client, name.c_str(), JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput, 0);
        if (p == nullptr) throw rt::ConfigError("JACK: cannot register port " + name);
        jo->ports.push_back(p);
        output_port_names_.push_back(jack_port_name(p));
      }
    }
    jack_set_process_callback(I.client, jack_process_cb, this);
    jack_set_xrun_callback(I.client, jack_xrun_cb, this);
    jack_on_shutdown(I.client, jack_shutdown_cb, this);
  } else {
    client_name_ = options_.client_name;
  }
  // 3. Activate, then threads, then the clock.
  for (auto& w : I.workers) {
    tl_worker = w.get();
    w->host->agent().activate();
    tl_worker = nullptr;
  }
  I.stopping = false;
  for (auto& w : I.workers) {
    Worker* wp = w.get();
    w->thread = std::thread([wp, this] { run_worker(*wp, graph_, impl_->stopping); });
  }
  if (options_.transport != nullptr) {
    I.sender_running = true;
    I.sender = std::thread([this] {
      auto& II = *impl_;
      for (;;) {
        II.sender_wake.try_acquire_for(std::chrono::milliseconds(100));
        for (auto& ob : II.outboxes) {
          while (const void* s = ob->ring->read_slot()) {
            options_.transport->send(ob->handle, static_cast<const MessageHeader*>(s) + 1);
            ob->ring->release();
          }
        }
        if (!II.sender_running) break;
      }
    });
    options_.transport->start();
  }
  running_ = true;
  started_ = true;
  if (options_.use_jack) {
    if (jack_activate(I.client) != 0) throw rt::ConfigError("JACK: cannot activate client " + client_name_);
  } else {
    ticker_ = std::thread([this] { ticker_loop(); });
  }
}

void LiveExecutor::stop() {
  if (!started_) return;
  started_ = false;
  auto& I = *impl_;
  running_ = false;
  if (I.client != nullptr) {
    jack_deactivate(I.client);
  }
  if (ticker_.joinable()) ticker_.join();
  I.stopping = true;
  for (auto& w : I.workers) {
    w->wake.release();
    w->edge_epoch.fetch_add(1, std::memory_order_release);
    w->edge_epoch.notify_all();
    if (w->thread.joinable()) w->thread.join();
  }
  if (options_.transport != nullptr) {
    options_.transport->stop();
    I.sender_running = false;
    I.sender_wake.release();
    if (I.sender.joinable()) I.sender.join();
  }
  for (auto& w : I.workers) {
    tl_worker = w.get();
    w->host->agent().deactivate();
    tl_worker = nullptr;
  }
  if (I.client != nullptr) {
    jack_client_close(I.client);
    I.client = nullptr;
  }
}

int LiveExecutor::on_process(uint32_t nframes) {
  auto& I = *impl_;
  if (!running_.load(std::memory_order_relaxed)) return 0;
  const float* mic[64] = {};
  const size_t nmic = std::min<size_t>(I.inputs.size(), 64);
  for (size_t c = 0; c < nmic; ++c) mic[c] = static_cast<const float*>(jack_port_get_buffer(I.inputs[c], nframes));
  produce_period(mic, nframes);
  for (auto& jo : I.jack_outs) {
    const void* s = jo->ring->read_slot();
    const auto* src = static_cast<const float*>(s);
    for (size_t c = 0; c < jo->ports.size(); ++c) {
      auto* dst = static_cast<float*>(jack_port_get_buffer(jo->ports[c], nframes));
      if (src != nullptr) std::memcpy(dst, src + c * rt::kBlockFrames, nframes * sizeof(float));
      else std::memset(dst, 0, nframes * sizeof(float));
    }
    if (src != nullptr) jo->ring->release();
    else if (periods_.load(std::memory_order_relaxed) > 2) jo->underruns.fetch_add(1, std::memory_order_relaxed);
  }
  return 0;
}

// The copy-only part of a period, shared by the JACK callback and the ticker: one tick (with the
// mic channels each agent takes) into every worker's ring.
void LiveExecutor::produce_period(const float* const* mic, uint32_t nframes) {
  auto& I = *impl_;
  const auto frames = static_cast<int32_t>(std::min<uint32_t>(nframes, rt::kBlockFrames));
  for (auto& w : I.workers) {
    void* s = w->ticks->write_slot();
    if (s == nullptr) {
      w->dropped_periods.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto* h = static_cast<TickHeader*>(s);
    h->start = I.sample_clock.load(std::memory_order_relaxed);
    h->frames = frames;
    auto* data = reinterpret_cast<float*>(h + 1);
    for (size_t k = 0; k < w->input_edges.size(); ++k) {
      const auto& e = graph_.edges[static_cast<size_t>(w->input_edges[k])];
      float* dst = data + w->input_edge_offset[k];
      for (size_t j = 0; j < e.channels.size(); ++j) {
        const int c = e.channels[j];
        const float* src = (c < 64 && mic[c] != nullptr) ? mic[c] : I.zeros.data();
        std::memcpy(dst + j * rt::kBlockFrames, src, static_cast<size_t>(frames) * sizeof(float));
      }
    }
    w->ticks->commit();
    w->wake.release();
  }
  I.sample_clock.store(I.sample_clock.load(std::memory_order_relaxed) + frames, std::memory_order_relaxed);
  periods_.fetch_add(1, std::memory_order_relaxed);
}

void LiveExecutor::ticker_loop() {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(
      static_cast<double>(rt::kBlockFrames) / rt::kSampleRate));
  auto next = clock::now();
  const float* mic[64] = {};
  while (running_.load()) {
    produce_period(mic, rt::kBlockFrames);
    // Nobody plays the exported outputs: drain them so the workers never block.
    for (auto& jo : impl_->jack_outs)
      while (jo->ring->read_slot() != nullptr) jo->ring->release();
    next += period;
    std::this_thread::sleep_until(next);
  }
}

nlohmann::json LiveExecutor::statistics() const {
  nlohmann::json agents = nlohmann::json::array();
  for (const auto& w : impl_->workers) {
    const auto& snap = w->snap;
    const uint64_t calls = snap.calls.load(std::memory_order_relaxed);
    const double total_s = snap.total_s.load(std::memory_order_relaxed);
    uint64_t inbox_drops = 0;
    for (const auto& in : w->inboxes) inbox_drops += in->dropped.load();
    nlohmann::json counters = nlohmann::json::object();
    for (const auto& c : w->host->declaration().counters()) counters[c.name()] = c.value();
    uint64_t underruns = 0;
    for (const JackOut* jo : w->jack_outs) underruns += jo->underruns.load();
    agents.push_back({{"name", w->host->name()},
                      {"type", w->host->type()},
                      {"process_calls", calls},
                      {"process_ms_mean", calls ? total_s / static_cast<double>(calls) * 1e3 : 0.0},
                      {"process_ms_max", snap.max_s.load(std::memory_order_relaxed) * 1e3},
                      {"dropped_periods", w->dropped_periods.load()},
                      {"messages_received", snap.received.load(std::memory_order_relaxed)},
                      {"messages_published", snap.published.load(std::memory_order_relaxed)},
                      {"messages_dropped", inbox_drops},
                      {"output_underruns", underruns},
                      {"timer_fires", snap.timers.load(std::memory_order_relaxed)},
                      {"counters", counters}});
  }
  uint64_t out_drops = 0;
  for (const auto& ob : impl_->outboxes) out_drops += ob->dropped.load();
  return {{"client", client_name_}, {"periods", periods()}, {"xruns", xruns()}, {"transport_send_drops", out_drops},
          {"agents", agents}};
}

namespace {

void deliver_inboxes(Worker& w, int64_t now) {
  for (auto& in : w.inboxes) {
    while (const void* s = in->ring->read_slot()) {
      const auto* h = static_cast<const MessageHeader*>(s);
      const rt::MessageInfo info{rt::TimePoint{h->published}, rt::TimePoint{now}, h->sequence};
      for (auto* sub : in->subscriptions) {
        ++w.host->stats().messages_received;
        sub->deliver(h + 1, info);
      }
      in->ring->release();
    }
  }
}

void fire_timers(Worker& w, int64_t now) {
  size_t ti = 0;
  for (auto& t : w.host->declaration().timers()) {
    while (w.timer_due[ti] <= now) {
      ++w.host->stats().timer_fires;
      t.fire(rt::TimePoint{now});
      ++w.timer_count[ti];
      w.timer_due[ti] = rt::seconds_to_samples(t.period_seconds() * static_cast<double>(w.timer_count[ti]));
    }
    ++ti;
  }
}

void run_worker(Worker& w, rt::Graph& g, std::atomic<bool>& stopping) {
  tl_worker = &w;
  for (;;) {
    w.wake.acquire();
    if (stopping.load()) break;
    const void* s = w.ticks->read_slot();
    if (s == nullptr) continue;
    const auto* th = static_cast<const TickHeader*>(s);
    const int64_t start = th->start;
    const int frames = th->frames;
    w.clock.sample.store(start, std::memory_order_relaxed);
    w.block_end = start + frames;
    deliver_inboxes(w, start);
    fire_timers(w, start);
    const auto* data = reinterpret_cast<const float*>(th + 1);
    for (size_t k = 0; k < w.input_edges.size(); ++k) {
      auto& e = g.edges[static_cast<size_t>(w.input_edges[k])];
      for (size_t j = 0; j < e.channels.size() && j < w.src_ptrs.size(); ++j)
        w.src_ptrs[j] = data + w.input_edge_offset[k] + j * rt::kBlockFrames;
      rt::fill_edge(e, w.src_ptrs.data(), frames);
    }
    w.ticks->release();
    // Audio from other agents of this process: their block of the same period.
    for (size_t k = 0; k < w.agent_edges.size(); ++k) {
      SpscSlots& ring = *w.in_edge_rings[k];
      const void* es = nullptr;
      uint32_t seen = w.edge_epoch.load(std::memory_order_acquire);
      while ((es = ring.read_slot()) == nullptr && !stopping.load()) {
        w.edge_epoch.wait(seen, std::memory_order_acquire);  // until a producer commits (or stop)
        seen = w.edge_epoch.load(std::memory_order_acquire);
      }
      if (es == nullptr) break;
      auto& e = g.edges[static_cast<size_t>(w.agent_edges[k])];
      const auto* eh = static_cast<const EdgeHeader*>(es);
      const auto* ed = reinterpret_cast<const float*>(eh + 1);
      const auto stride = static_cast<size_t>(e.source_port->max_frames());
      for (size_t j = 0; j < e.channels.size() && j < w.src_ptrs.size(); ++j) w.src_ptrs[j] = ed + j * stride;
      rt::fill_edge(e, w.src_ptrs.data(), eh->frames);
      ring.release();
    }
    if (stopping.load()) break;
    for (auto& out : w.host->declaration().outputs()) out->set_frames(out->rate() == rt::kSampleRate ? frames : 0);
    const auto t0 = std::chrono::steady_clock::now();
    w.host->agent().process(rt::Block{rt::TimePoint{start}, frames});
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto& st = w.host->stats();
    ++st.process_calls;
    st.process_seconds_total += dt;
    st.process_seconds_max = std::max(st.process_seconds_max, dt);
    constexpr auto relaxed = std::memory_order_relaxed;
    w.snap.calls.store(st.process_calls, relaxed);
    w.snap.received.store(st.messages_received, relaxed);
    w.snap.published.store(st.messages_published, relaxed);
    w.snap.timers.store(st.timer_fires, relaxed);
    w.snap.total_s.store(st.process_seconds_total, relaxed);
    w.snap.max_s.store(st.process_seconds_max, relaxed);
    for (size_t k = 0; k < w.out_edges.size(); ++k) {
      auto& e = g.edges[static_cast<size_t>(w.out_edges[k])];
      void* o = w.out_edge_rings[k]->write_slot();
      if (o == nullptr) continue;  // the consumer is stalled; it will resynchronise on later blocks
      auto* eh = static_cast<EdgeHeader*>(o);
      const rt::AudioOutput& src = *e.source_port;
      eh->frames = src.frames();
      auto* ed = reinterpret_cast<float*>(eh + 1);
      const auto stride = static_cast<size_t>(src.max_frames());
      for (size_t j = 0; j < e.channels.size(); ++j) std::copy_n(src.channel(e.channels[j]).data(), src.frames(), ed + j * stride);
      w.out_edge_rings[k]->commit();
      Worker& consumer = *w.out_edge_consumers[k];
      consumer.edge_epoch.fetch_add(1, std::memory_order_release);
      consumer.edge_epoch.notify_one();
    }
    for (JackOut* jo : w.jack_outs) {
      void* o = jo->ring->write_slot();
      if (o == nullptr) {
        jo->overruns.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      auto* dst = static_cast<float*>(o);
      const int n = std::min(jo->port->frames(), rt::kBlockFrames);
      for (int c = 0; c < jo->port->channels(); ++c) {
        const auto ch = static_cast<const rt::AudioOutput&>(*jo->port).channel(c);
        std::copy_n(ch.data(), n, dst + static_cast<size_t>(c) * rt::kBlockFrames);
        std::fill(dst + static_cast<size_t>(c) * rt::kBlockFrames + n, dst + static_cast<size_t>(c + 1) * rt::kBlockFrames, 0.0f);
      }
      jo->ring->commit();
    }
  }
  tl_worker = nullptr;
}

}  // namespace

}  // namespace masa::live
