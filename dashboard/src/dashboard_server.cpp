#include "masa/dashboard/dashboard_server.hpp"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>

#include "masa/dds/transport.hpp"
#include "masa/report/run_report.hpp"
#include "masa/runtime/agent.hpp"
#include "masa/runtime/topic_type.hpp"
#include "masa/scene_truth/scene_truth.hpp"

namespace masa::dashboard {

namespace web {
struct EmbeddedFile {
  std::string_view name;
  std::string_view data;
};
extern const EmbeddedFile kEmbeddedFiles[];
extern const std::size_t kEmbeddedFileCount;
}  // namespace web

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// A JSON array of numbers (of `size` entries when size >= 0)?
bool numbers(const json& j, long size = -1) {
  if (!j.is_array() || (size >= 0 && static_cast<long>(j.size()) != size)) return false;
  return std::all_of(j.begin(), j.end(), [](const json& v) { return v.is_number(); });
}
}  // namespace

// Fields are read with at() and checked for type: a message of the wrong shape (another tool's
// log, a hand-edited line) is skipped, never read past its end.
std::optional<json> dashboard_event(const std::string& topic, double t, const json& msg) {
  if (!msg.is_object()) return std::nullopt;
  try {
    if (topic == "/masa/tracks") {
      json tracks = json::array();
      for (const auto& tr : msg.at("tracks")) {
        if (!tr.at("id").is_number() || !tr.at("azimuth").is_number() || !tr.at("confidence").is_number()) return std::nullopt;
        tracks.push_back({{"id", tr.at("id")}, {"azimuth", tr.at("azimuth")}, {"confidence", tr.at("confidence")}});
      }
      return json{{"type", "tracks"}, {"t", t}, {"tracks", tracks}};
    }
    if (topic == "/theta_est") {
      const json& doas = msg.at("doas");
      if (!numbers(doas) || !numbers(msg.at("confs"), static_cast<long>(doas.size()))) return std::nullopt;
      return json{{"type", "theta_est"}, {"t", t}, {"doas", doas}, {"confs", msg.at("confs")}};
    }
    if (topic == "/theta" || topic == "/STOI" || topic == "/SDR") {
      if (!msg.at("data").is_number()) return std::nullopt;
      if (topic == "/theta") return json{{"type", "theta"}, {"t", t}, {"value", msg.at("data")}};
      return json{{"type", "quality"}, {"t", t}, {"metric", topic.substr(1)}, {"value", msg.at("data")}};
    }
    if (topic == "/doafrequencies") {
      if (!numbers(msg.at("w"))) return std::nullopt;
      return json{{"type", "frequencies"}, {"t", t}, {"hz", msg.at("w")}};
    }
    if (topic == "/masa/stats") {  // one live process (masa_msgs/ProcessStats)
      json agents = json::array();
      for (const auto& a : msg.value("agents", json::array()))
        agents.push_back({{"name", a.at("name")},
                          {"calls", a.at("process_calls")},
                          {"mean_us", a.at("process_ms_mean").get<double>() * 1e3},
                          {"max_us", a.at("process_ms_max").get<double>() * 1e3},
                          {"dropped", a.at("dropped_periods").get<uint64_t>() + a.at("messages_dropped").get<uint64_t>()},
                          {"xruns", msg.value("xruns", 0)}});
      return json{{"type", "stats"}, {"t", t}, {"process", msg.value("process", "")}, {"agents", agents}};
    }
    if (topic == "/masa/sound_class") {
      json e{{"type", "sound_class"}, {"t", t}};
      for (const char* k : {"name", "class_name", "label"})
        if (msg.contains(k)) e["name"] = msg.at(k);
      if (!e.contains("name")) e["name"] = msg.dump();
      return e;
    }
  } catch (const json::exception&) {
    return std::nullopt;
  }
  return std::nullopt;
}

json stats_event(const json& statistics, double t) {
  json agents = json::array();
  for (const auto& [name, s] : statistics.items()) {
    agents.push_back({{"name", name},
                      {"calls", s.value("process_calls", 0)},
                      {"mean_us", s.value("process_mean_us", 0.0)},
                      {"max_us", s.value("process_max_us", 0.0)},
                      {"dropped", s.value("messages_dropped", 0)},
                      {"xruns", s.value("xruns", 0)}});
  }
  return json{{"type", "stats"}, {"t", t}, {"agents", agents}};
}

EventHub::EventHub(size_t history) : history_(std::max<size_t>(1, history)) {}

void EventHub::push(const json& event) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return;
    std::string text = event.dump();
    if (event.is_object() && event.value("type", "") == "meta") sticky_.push_back(text);
    events_.push_back(std::move(text));
    while (events_.size() > history_) {
      events_.pop_front();
      ++first_;
    }
  }
  cv_.notify_all();
}

std::vector<std::string> EventHub::wait_from(size_t& next, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return first_ + events_.size() > next || closed_; });
  std::vector<std::string> out;
  if (next < first_) {
    if (next == 0 && first_ > 0) out = sticky_;  // a new client: the run's meta, then the history held
    next = first_;
  }
  for (size_t i = next - first_; i < events_.size(); ++i) out.push_back(events_[i]);
  next = first_ + events_.size();
  return out;
}

size_t EventHub::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return first_ + events_.size();
}

size_t EventHub::held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return events_.size();
}

void EventHub::close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool EventHub::closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_;
}

struct DashboardServer::Impl {
  httplib::Server server;
};

DashboardServer::DashboardServer(EventHub& hub, std::string host, int port)
    : impl_(std::make_unique<Impl>()), hub_(hub), host_(std::move(host)), port_(port) {}

DashboardServer::~DashboardServer() { stop(); }

std::string DashboardServer::url() const { return "http://" + host_ + ":" + std::to_string(port_) + "/"; }

void DashboardServer::start() {
  auto& srv = impl_->server;
  for (size_t i = 0; i < web::kEmbeddedFileCount; ++i) {
    const auto& f = web::kEmbeddedFiles[i];
    const std::string name(f.name);
    const std::string type = name.ends_with(".html") ? "text/html; charset=utf-8"
                             : name.ends_with(".js") ? "application/javascript"
                                                     : "text/css";
    const std::string path = name == "index.html" ? "/" : "/" + name;
    srv.Get(path, [f, type](const httplib::Request&, httplib::Response& res) { res.set_content(std::string(f.data), type); });
  }
  srv.Get("/healthz", [](const httplib::Request&, httplib::Response& res) { res.set_content("ok\n", "text/plain"); });
  // More threads than event streams, so the page and /healthz are served while kMaxStreams
  // clients hold theirs.
  srv.new_task_queue = [] { return new httplib::ThreadPool(kMaxStreams + 4); };
  srv.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (dashboard_host_allowed(req.get_header_value("Host"), host_, port_)) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content("masa dashboard: Host '" + req.get_header_value("Host") + "' is not this server\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  srv.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams_.fetch_add(1) >= kMaxStreams) {
      streams_.fetch_sub(1);
      res.status = 503;
      res.set_content("masa dashboard: " + std::to_string(kMaxStreams) + " event streams are open already\n", "text/plain");
      return;
    }
    auto next = std::make_shared<size_t>(0);
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, next](size_t, httplib::DataSink& sink) {
      const auto batch = hub_.wait_from(*next, std::chrono::milliseconds(500));
      std::string out;
      for (const auto& e : batch) out += "data: " + e + "\n\n";
      if (out.empty()) out = ": keep-alive\n\n";
      if (!sink.write(out.data(), out.size())) return false;
      if (hub_.closed() && *next >= hub_.size()) {
        sink.done();
        return false;
      }
      return true;
        },
        [this](bool) { streams_.fetch_sub(1); });
  });
  if (port_ == 0) {
    port_ = srv.bind_to_any_port(host_);
    if (port_ < 0) throw rt::ConfigError("dashboard: cannot bind to " + host_);
  } else if (!srv.bind_to_port(host_, port_)) {
    throw rt::ConfigError("dashboard: cannot listen on " + host_ + ":" + std::to_string(port_) + " (port in use?); try --port 0");
  }
  if (host_ != "127.0.0.1" && host_ != "localhost" && host_ != "::1") {
    std::fprintf(stderr,
                 "masa dashboard: warning: listening on %s, beyond loopback: anyone who can reach it sees the "
                 "telemetry (there is no authentication)\n",
                 host_.c_str());
  }
  thread_ = std::thread([this] { impl_->server.listen_after_bind(); });
}

bool dashboard_host_allowed(const std::string& header, const std::string& bound_host, int port) {
  if (header.empty()) return false;
  std::string name = header, port_text;
  if (!name.empty() && name.front() == '[') {  // [::1]:8765
    const auto close = name.find(']');
    if (close == std::string::npos) return false;
    port_text = close + 1 < name.size() && name[close + 1] == ':' ? name.substr(close + 2) : "";
    name = name.substr(1, close - 1);
  } else if (const auto colon = name.rfind(':'); colon != std::string::npos) {
    port_text = name.substr(colon + 1);
    name = name.substr(0, colon);
  }
  if (!port_text.empty() && port_text != std::to_string(port)) return false;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name == "localhost" || name == "127.0.0.1" || name == "::1" || name == bound_host;
}

void DashboardServer::stop() {
  if (thread_.joinable()) {
    hub_.close();
    impl_->server.stop();
    thread_.join();
  }
}

struct LiveDashboard::Readers {
  masa::dds::DdsTransport dds;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();

  template <class T>
  void listen(EventHub& hub, const std::string& topic) {
    dds.add_reader(topic, T::kRosType, [this, &hub, topic](const void* m) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (auto e = dashboard_event(topic, t, rt::topic_type_of<T>().to_json(m))) hub.push(*e);
    });
  }
};

LiveDashboard::LiveDashboard(const std::string& host, int port)
    : server_(hub_, host, port), readers_(std::make_unique<Readers>()) {
  readers_->listen<msg::DOA>(hub_, "/theta_est");
  readers_->listen<msg::Tracks>(hub_, "/masa/tracks");
  readers_->listen<msg::Float32>(hub_, "/theta");
  readers_->listen<msg::Float32>(hub_, "/STOI");
  readers_->listen<msg::Float32>(hub_, "/SDR");
  readers_->listen<msg::Frequencies>(hub_, "/doafrequencies");
  readers_->listen<msg::ProcessStats>(hub_, "/masa/stats");
  hub_.push({{"type", "meta"}, {"t", 0.0}, {"set", "live (DDS domain " + std::to_string(readers_->dds.domain()) + ")"}});
}

LiveDashboard::~LiveDashboard() { stop(); }

int LiveDashboard::domain() const { return readers_->dds.domain(); }

void LiveDashboard::start() {
  server_.start();
  readers_->dds.start();
}

void LiveDashboard::stop() {
  readers_->dds.stop();
  server_.stop();
}

namespace {

struct Timed {
  double t;
  size_t order;
  json event;
};

}  // namespace

void replay_run(const fs::path& run_dir, EventHub& hub, double speed, const std::optional<fs::path>& scene_dir) {
  json manifest = report::read_run_manifest(run_dir);
  json meta{{"type", "meta"}, {"t", 0.0}, {"set", manifest["set"].value("name", "")}, {"duration", manifest["input"].value("seconds", 0.0)}};
  const std::optional<fs::path> scene = report::scene_of_run(manifest, scene_dir);
  if (scene) {
    // The target's first azimuth is the page's reference line; a truth it cannot read costs only that.
    try {
      const auto truth = scene::read_truth(*scene / "truth.json");
      for (const auto& s : truth.sources)
        if (s.role == "target" && !s.azimuth.empty()) meta["ref_doa"] = s.azimuth.front().deg;
    } catch (const scene::TruthError&) {
    }
  }
  std::vector<Timed> events;
  size_t order = 0, skipped = 0;
  auto known_topic = [](const std::string& topic) {
    for (const char* k : {"/masa/tracks", "/theta_est", "/theta", "/STOI", "/SDR", "/doafrequencies", "/masa/sound_class"})
      if (topic == k) return true;
    return false;
  };
  for (const auto& entry : fs::directory_iterator(run_dir / "topics")) {
    if (entry.path().extension() != ".jsonl") continue;
    std::ifstream in(entry.path());
    std::string line;
    while (std::getline(in, line)) {
      const json j = json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("msg") || (j.contains("t") && !j["t"].is_number())) {
        ++skipped;
        continue;
      }
      // The topic name is the file stem with '_' for '/', which is ambiguous for names with
      // '_' in them; the recorder's names map back for every topic the page shows.
      std::string stem = entry.path().stem().string();
      std::string topic = "/" + stem;
      if (stem.rfind("masa_", 0) == 0) topic = "/masa/" + stem.substr(5);
      if (auto e = dashboard_event(topic, j.value("t", 0.0), j["msg"])) {
        events.push_back({j.value("t", 0.0), order++, *e});
      } else if (known_topic(topic)) {
        ++skipped;
      }
    }
  }
  if (skipped > 0) std::fprintf(stderr, "masa dashboard: skipped %zu malformed lines in %s\n", skipped, (run_dir / "topics").c_str());
  std::sort(events.begin(), events.end(), [](const Timed& a, const Timed& b) { return a.t != b.t ? a.t < b.t : a.order < b.order; });
  hub.push(meta);
  const auto start = std::chrono::steady_clock::now();
  for (const auto& e : events) {
    if (speed > 0) {
      const auto due = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(e.t / speed));
      // Short sleeps, so closing the hub (Ctrl-C) stops a long replay at once.
      while (std::chrono::steady_clock::now() < due && !hub.closed()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (hub.closed()) return;
    hub.push(e.event);
  }
  const double end_t = manifest["input"].value("seconds", 0.0);
  hub.push(stats_event(manifest.value("statistics", json::object()), end_t));
  hub.push(json{{"type", "end"}, {"t", end_t}});
}

}  // namespace masa::dashboard
