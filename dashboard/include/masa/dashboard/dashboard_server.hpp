#pragma once
// `masa dashboard`: a small HTTP server on localhost that streams a run's messages to a
// browser page over server-sent events. The page (dashboard/web, uPlot from npm) is embedded
// in the binary. The latest events are kept (a bounded history), so a page opened late still
// sees the recent past. The server answers only requests whose Host header names it (a web
// page elsewhere cannot read the telemetry through DNS rebinding) and serves a bounded number
// of event streams (each holds a server thread; the page itself stays reachable).
#include <atomic>
#include <chrono>
#include <deque>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace masa::dashboard {

// The event the page draws for one message on `topic` at time t (seconds); nothing for
// topics it does not show. Events: meta, tracks, theta_est, theta, quality, sound_class,
// frequencies, stats, end.
std::optional<nlohmann::json> dashboard_event(const std::string& topic, double t, const nlohmann::json& msg);
// Per-agent timing from a manifest's "statistics".
nlohmann::json stats_event(const nlohmann::json& statistics, double t);

class EventHub {
 public:
  // Keeps the last `history` events (older ones are dropped; "meta" events are always kept):
  // about 200 bytes each, so the default bounds a live view to a few MB however long it runs.
  explicit EventHub(size_t history = 20000);
  void push(const nlohmann::json& event);
  // Waits up to `timeout` for events numbered `next` and later; returns those still held (a
  // client that fell behind the history skips what was dropped; a new one, next = 0, gets the
  // meta events first) and advances `next` past them.
  std::vector<std::string> wait_from(size_t& next, std::chrono::milliseconds timeout);
  size_t size() const;  // events pushed so far (dropped ones included)
  size_t held() const;  // events in memory
  void close();  // wakes every waiting client; no more events
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  size_t history_;
  std::vector<std::string> sticky_;  // meta events
  std::deque<std::string> events_;   // events first_ .. first_ + size − 1
  size_t first_ = 0;
  bool closed_ = false;
};

class DashboardServer {
 public:
  static constexpr int kMaxStreams = 8;  // concurrent /events clients; more get 503
  DashboardServer(EventHub& hub, std::string host, int port);
  ~DashboardServer();
  // Binds and serves on a background thread; throws ConfigError when the port is taken.
  void start();
  void stop();
  int port() const { return port_; }
  std::string url() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  EventHub& hub_;
  std::string host_;
  int port_;
  std::thread thread_;
  std::atomic<int> streams_{0};
};

// True for a Host header that names this server: localhost, 127.0.0.1, [::1] or the address it
// is bound to, with its port (or none).
bool dashboard_host_allowed(const std::string& host_header, const std::string& bound_host, int port);

// The view of a running system: the agents' topics over DDS (ROS_DOMAIN_ID, ROS 2 names),
// shown as they arrive. Used by `masa dashboard` and `masa coord --dashboard`.
class LiveDashboard {
 public:
  LiveDashboard(const std::string& host, int port);
  ~LiveDashboard();
  void start();
  void stop();
  std::string url() const { return server_.url(); }
  int domain() const;

 private:
  struct Readers;
  EventHub hub_;
  DashboardServer server_;
  std::unique_ptr<Readers> readers_;
};

// Feeds a run directory's topics (merged by time) into the hub: at real speed × `speed`, or
// all at once when speed is 0. The scene's truth, when known, gives the reference DOA.
void replay_run(const std::filesystem::path& run_dir, EventHub& hub, double speed,
                const std::optional<std::filesystem::path>& scene_dir);

}  // namespace masa::dashboard
