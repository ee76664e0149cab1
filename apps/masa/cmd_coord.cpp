// masa coord SET: the set's agents as processes (`masa agent NAME --in-set SET`), started in the
// set's order, each awaited until it prints its MASA_READY line (no fixed sleeps). Then the JACK
// inputs are connected explicitly (docs/decisions.md D1), logs are multiplexed with "[agent]" prefixes, a
// crashed agent is restarted after a delay that doubles with each crash (and gets back the JACK
// connections its ports had), `masa coord restart AGENT` restarts one by hand, the JACK server is
// watched (its loss stops the set; it is started again when the server is back, or the coordinator
// exits with --jack-lost exit), and SIGINT/SIGTERM stop every agent (children also get PDEATHSIG,
// so none outlives a killed coordinator).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <iostream>
#include <regex>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "masa/dashboard/dashboard_server.hpp"
#include "tmux_panes.hpp"
#include "live_host.hpp"
#include "masa/dds/security.hpp"
#include "masa/live/jack_session.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"
#include "masa/subprocess/subprocess.hpp"

namespace {

namespace rt = masa::rt;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct CoordRequest {
  std::vector<std::string> args;  // SET | restart AGENT
  std::vector<std::string> overrides;
  std::string capture = "physical";  // JACK port regex feeding input_k, or "physical"
  std::string playback = "physical";
  std::vector<std::string> play_agents{"jack_write"};
  std::string control;
  double ready_timeout = 30, duration = 0;
  bool no_restart = false, no_jack = false;
  int max_restarts = 5;
  std::string jack_lost = "wait";  // what to do when the JACK server stops: wait | exit
  std::string secure;              // DDS Security keystore for every agent (and the dashboard)
  bool tmux = false;        // one tmux pane per agent instead of prefixed lines
  std::string tmux_socket;  // tmux -L (empty: the default server)
};

fs::path default_control_path() {
  const char* dir = std::getenv("XDG_RUNTIME_DIR");
  return fs::path(dir && *dir ? dir : "/tmp") / ("masa-coord-" + std::to_string(getuid()) + ".fifo");
}

struct AgentProc {
  std::string name, type;
  std::vector<std::string> argv;
  pid_t pid = -1;
  int fd = -1;
  std::string partial;
  bool ready = false;
  bool restart_requested = false;
  bool gave_up = false;
  bool restart_pending = false;  // crashed: spawn again at restart_at
  Clock::time_point restart_at;
  std::vector<std::string> inputs, outputs;
  // The connections of each input and output port as last seen while the agent ran: a restarted
  // agent gets them back (whoever made them: this coordinator, `masa play --connect`, the user).
  std::vector<std::vector<std::string>> saved_in, saved_out;
  std::string client;
  std::deque<Clock::time_point> crashes;
};

// Seconds before restarting an agent that crashed for the n-th time within 60 s: 0.5 s, doubled
// with every further crash, at most 30 s (a crash loop must not spin).
double restart_delay_s(size_t n) { return std::min(30.0, 0.5 * std::pow(2.0, static_cast<double>(n) - 1.0)); }

void log_line(const std::string& who, const std::string& text) {
  std::printf("[%s] %s\n", who.c_str(), text.c_str());
  std::fflush(stdout);
}

pid_t spawn(AgentProc& a) {
  const masa::subprocess::Spawned c = masa::subprocess::spawn(a.argv);  // dies with the coordinator
  a.pid = c.pid;
  a.fd = c.output_fd;
  a.ready = false;
  a.partial.clear();
  return c.pid;
}

class Coordinator {
 public:
  Coordinator(CoordRequest r, rt::SetConfig set) : r_(std::move(r)), set_(std::move(set)) {}

  // The signals run() reads from its signalfd. Blocked before any thread exists (the
  // dashboard's), or a thread without the mask would take SIGTERM's default action.
  static sigset_t handled_signals() {
    sigset_t mask;
    sigemptyset(&mask);
    sigaddset(&mask, SIGINT);
    sigaddset(&mask, SIGTERM);
    sigaddset(&mask, SIGCHLD);
    return mask;
  }
  static void block_handled_signals() {
    const sigset_t mask = handled_signals();
    pthread_sigmask(SIG_BLOCK, &mask, nullptr);
  }

  int run() {
    block_handled_signals();
    const sigset_t mask = handled_signals();
    sigfd_ = signalfd(-1, &mask, SFD_CLOEXEC | SFD_NONBLOCK);
    wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    open_control();
    if (!r_.no_jack) attach_jack(masa::live::open_jack_client("masa_coord"));
    const std::string self = fs::read_symlink("/proc/self/exe").string();
    for (const auto& inst : set_.agents) {
      AgentProc a;
      a.name = inst.name;
      a.type = inst.type;
      a.argv = {self, "agent", inst.name, "--in-set", set_.source.string()};
      if (r_.no_jack) a.argv.push_back("--no-jack");
      for (const auto& o : r_.overrides) {
        const auto dot = o.find('.');
        if (dot != std::string::npos && o.substr(0, dot) == inst.name) {
          a.argv.push_back("--set");
          a.argv.push_back(o.substr(dot + 1));
        }
      }
      agents_.push_back(std::move(a));
    }
    if (r_.tmux) {
      std::vector<std::string> names;
      for (const auto& a : agents_) names.push_back(a.name);
      const char* dir = std::getenv("XDG_RUNTIME_DIR");
      const fs::path logs = fs::path(dir && *dir ? dir : "/tmp") / ("masa-coord-" + set_.name + "-" + std::to_string(getpid()));
      tmux_ = std::make_unique<masa::cli::TmuxPanes>("masa-" + set_.name, r_.tmux_socket, logs, names);
      log_line("coord", "tmux: one pane per agent, logs in " + logs.string() + "; watch with: " + tmux_->attach_command());
    }
    log_line("coord", "set " + set_.name + ": starting " + std::to_string(agents_.size()) + " agents");
    if (!start_all()) {
      stop_all();
      return masa::cli::kExitBadInput;
    }
    const auto t0 = Clock::now();
    while (!stopping_) {
      poll_once(100);
      if (jack_lost_.load() && !jack_down_) on_jack_lost();
      if (jack_down_ && !stopping_ && !wait_for_jack()) {
        stop_all();
        return masa::cli::kExitBadInput;
      }
      if (ports_changed_.exchange(false)) save_connections();
      restart_due();
      if (r_.duration > 0 && Clock::now() - t0 > std::chrono::duration<double>(r_.duration)) stopping_ = true;
    }
    stop_all();
    return exit_code_;
  }

  ~Coordinator() {
    if (jack_ != nullptr) jack_client_close(jack_);
    if (wake_fd_ >= 0) close(wake_fd_);
    if (control_fd_ >= 0) {
      close(control_fd_);
      unlink(control_path_.c_str());
    }
  }

 private:
  // Starts the agents in order; each must be ready before the next starts. False: one failed (logged).
  bool start_all() {
    for (auto& a : agents_) {
      spawn(a);
      log_line("coord", "started " + a.name + " (pid " + std::to_string(a.pid) + ")");
      const auto deadline = Clock::now() + std::chrono::duration<double>(r_.ready_timeout);
      while (!a.ready && !stopping_) {
        if (Clock::now() > deadline) {
          log_line("coord", a.name + " did not report ready within " + std::to_string(static_cast<int>(r_.ready_timeout)) + " s; stopping");
          return false;
        }
        if (a.pid < 0) {
          log_line("coord", a.name + " exited before it was ready; stopping");
          return false;
        }
        poll_once(100);
      }
      if (stopping_) return true;
    }
    log_line("coord", "all agents ready");
    return true;
  }

  // JACK calls these on its own threads: they only raise a flag and wake poll().
  static void on_jack_shutdown(void* self) {
    auto* c = static_cast<Coordinator*>(self);
    c->jack_lost_.store(true);
    c->wake();
  }
  static void on_port_connect(jack_port_id_t, jack_port_id_t, int, void* self) {
    auto* c = static_cast<Coordinator*>(self);
    c->ports_changed_.store(true);
    c->wake();
  }
  void wake() const {
    const uint64_t one = 1;
    if (write(wake_fd_, &one, sizeof one) < 0) return;  // the counter is full: poll() wakes anyway
  }

  void attach_jack(jack_client_t* c) {
    jack_ = c;
    jack_lost_.store(false);
    jack_on_shutdown(jack_, &Coordinator::on_jack_shutdown, this);
    jack_set_port_connect_callback(jack_, &Coordinator::on_port_connect, this);
    // Notifications (shutdown, connections) reach active clients only; this one has no process callback.
    jack_activate(jack_);
  }

  // The JACK server stopped: every agent loses its client, so the set is stopped as a whole.
  void on_jack_lost() {
    jack_down_ = true;
    log_line("coord", "the JACK server stopped; stopping the set");
    for (auto& a : agents_) a.restart_pending = false;
    stop_agents();
    jack_client_close(jack_);
    jack_ = nullptr;
    if (r_.jack_lost == "exit") {
      log_line("coord", "exiting (--jack-lost exit)");
      exit_code_ = masa::cli::kExitBadInput;
      stopping_ = true;
      return;
    }
    log_line("coord", "waiting for the JACK server to come back (--jack-lost wait; SIGINT to stop)");
    next_jack_try_ = Clock::now();
  }

  // Tries to reach the server once a second; when it is back, starts the set again from scratch.
  // False: the set could not be started again.
  bool wait_for_jack() {
    if (Clock::now() < next_jack_try_) return true;
    next_jack_try_ = Clock::now() + std::chrono::seconds(1);
    jack_status_t status{};
    jack_set_error_function(+[](const char*) {});  // "cannot connect" once a second is noise
    jack_client_t* c = jack_client_open("masa_coord", JackNoStartServer, &status);
    jack_set_error_function(nullptr);  // JACK's default printer again
    if (c == nullptr) return true;
    jack_client_close(c);
    try {
      attach_jack(masa::live::open_jack_client("masa_coord"));
    } catch (const rt::ConfigError& e) {
      log_line("coord", std::string("the JACK server is back but: ") + e.what());
      return true;
    }
    jack_down_ = false;
    log_line("coord", "the JACK server is back; starting the set again");
    for (auto& a : agents_) {
      a.crashes.clear();
      a.gave_up = false;
      a.saved_in.clear();
      a.saved_out.clear();
    }
    return start_all();
  }

  void restart_due() {
    const auto now = Clock::now();
    for (auto& a : agents_) {
      if (!a.restart_pending || a.pid > 0 || now < a.restart_at) continue;
      a.restart_pending = false;
      spawn(a);
      log_line("coord", "restarted " + a.name + " (pid " + std::to_string(a.pid) + ")");
    }
  }

  // Remembers each running agent's connections. A port seen without any connection keeps what it
  // had: a dying agent's ports are disconnected before they disappear (so disconnecting every
  // connection of a port by hand is not remembered either).
  void save_connections() {
    if (jack_ == nullptr) return;
    for (auto& a : agents_) {
      if (a.pid < 0 || !a.ready) continue;
      const bool inputs_changed = save_ports(a.inputs, a.saved_in);
      const bool outputs_changed = save_ports(a.outputs, a.saved_out);
      if (inputs_changed || outputs_changed) log_line("coord", "remembered the JACK connections of " + a.name + ": " + describe_connections(a));
    }
  }

  bool save_ports(const std::vector<std::string>& ports, std::vector<std::vector<std::string>>& saved) {
    saved.resize(ports.size());
    bool changed = false;
    for (size_t k = 0; k < ports.size(); ++k) {
      jack_port_t* p = jack_port_by_name(jack_, ports[k].c_str());
      if (p == nullptr) continue;
      std::vector<std::string> now;
      if (const char** c = jack_port_get_all_connections(jack_, p)) {
        for (const char** q = c; *q != nullptr; ++q) now.emplace_back(*q);
        jack_free(c);
      }
      if (now.empty() || now == saved[k]) continue;
      saved[k] = std::move(now);
      changed = true;
    }
    return changed;
  }

  static std::string describe_connections(const AgentProc& a) {
    std::string out;
    auto add = [&](const std::vector<std::string>& ports, const std::vector<std::vector<std::string>>& saved,
                   const char* arrow) {
      for (size_t k = 0; k < ports.size() && k < saved.size(); ++k) {
        if (saved[k].empty()) continue;
        if (!out.empty()) out += "; ";
        out += ports[k] + arrow;
        for (size_t i = 0; i < saved[k].size(); ++i) out += (i ? ", " : "") + saved[k][i];
      }
    };
    add(a.inputs, a.saved_in, " <- ");
    add(a.outputs, a.saved_out, " -> ");
    return out.empty() ? "none" : out;
  }

  // A control path that exists is only reused when it is a FIFO nobody listens on (a coordinator
  // that is gone): a regular file is never deleted, and a running coordinator keeps its FIFO.
  void open_control() {
    control_path_ = r_.control.empty() ? default_control_path() : fs::path(r_.control);
    struct stat sb {};
    if (lstat(control_path_.c_str(), &sb) == 0) {
      if (!S_ISFIFO(sb.st_mode)) {
        throw rt::ConfigError("--control " + control_path_.string() +
                              ": exists and is not a FIFO; it is left alone (choose another --control path)");
      }
      const int probe = open(control_path_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
      if (probe >= 0) {
        close(probe);
        throw rt::ConfigError("--control " + control_path_.string() +
                              ": another coordinator is listening on it; stop that one or choose another --control path");
      }
      unlink(control_path_.c_str());
    }
    if (mkfifo(control_path_.c_str(), 0600) != 0) {
      spdlog::warn("cannot create the control FIFO {}: `masa coord restart` will not reach this coordinator", control_path_.string());
      return;
    }
    // O_RDWR keeps the FIFO open when no writer is attached (no endless EOF).
    control_fd_ = open(control_path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  }

  void poll_once(int timeout_ms) {
    std::vector<pollfd> fds;
    fds.push_back({sigfd_, POLLIN, 0});
    fds.push_back({wake_fd_, POLLIN, 0});
    if (control_fd_ >= 0) fds.push_back({control_fd_, POLLIN, 0});
    std::vector<AgentProc*> who;
    for (auto& a : agents_) {
      if (a.fd >= 0) {
        fds.push_back({a.fd, POLLIN, 0});
        who.push_back(&a);
      }
    }
    if (poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
    size_t k = 0;
    if (fds[k++].revents & POLLIN) handle_signals();
    if (fds[k++].revents & POLLIN) {
      uint64_t n = 0;
      if (read(wake_fd_, &n, sizeof n) < 0) n = 0;  // only clears the counter; the flags say why
    }
    if (control_fd_ >= 0 && (fds[k++].revents & POLLIN)) handle_control();
    for (size_t i = 0; i < who.size(); ++i) {
      if (fds[k + i].revents & (POLLIN | POLLHUP)) read_output(*who[i]);
    }
  }

  void handle_signals() {
    signalfd_siginfo si;
    while (read(sigfd_, &si, sizeof si) == sizeof si) {
      if (si.ssi_signo == SIGINT || si.ssi_signo == SIGTERM) {
        if (!stopping_) log_line("coord", std::string(si.ssi_signo == SIGINT ? "SIGINT" : "SIGTERM") + ": stopping all agents");
        stopping_ = true;
      }
    }
    reap();
  }

  void reap() {
    for (;;) {
      int st = 0;
      const pid_t pid = waitpid(-1, &st, WNOHANG);
      if (pid <= 0) return;
      for (auto& a : agents_) {
        if (a.pid != pid) continue;
        if (a.fd >= 0) {
          read_output(a);
          close(a.fd);
          a.fd = -1;
        }
        a.pid = -1;
        const std::string how = WIFEXITED(st) ? "exited with code " + std::to_string(WEXITSTATUS(st))
                                              : std::string("was killed by ") + strsignal(WTERMSIG(st));
        log_line("coord", a.name + " " + how);
        // Stopping, or the JACK server is gone (the set starts again when it is back).
        if (stopping_ || jack_down_ || jack_lost_.load()) break;
        const bool asked = a.restart_requested;
        a.restart_requested = false;
        if (!asked && r_.no_restart) break;
        if (!asked) {
          a.crashes.push_back(Clock::now());
          while (!a.crashes.empty() && Clock::now() - a.crashes.front() > std::chrono::seconds(60)) a.crashes.pop_front();
          if (static_cast<int>(a.crashes.size()) > r_.max_restarts) {
            log_line("coord", a.name + " crashed " + std::to_string(a.crashes.size()) + " times within 60 s; not restarting it");
            a.gave_up = true;
            if (std::all_of(agents_.begin(), agents_.end(), [](const AgentProc& x) { return x.gave_up; })) {
              log_line("coord", "every agent has stopped for good; exiting");
              exit_code_ = masa::cli::kExitBadInput;
              stopping_ = true;
            }
            break;
          }
          const double delay = restart_delay_s(a.crashes.size());
          a.restart_pending = true;
          a.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay));
          char text[96];
          std::snprintf(text, sizeof text, " in %.1f s (crash %zu within 60 s)", delay, a.crashes.size());
          log_line("coord", "restarting " + a.name + text);
          break;
        }
        spawn(a);
        log_line("coord", "restarted " + a.name + " (pid " + std::to_string(a.pid) + ")");
        break;
      }
    }
  }

  void handle_control() {
    char buf[512];
    const ssize_t n = read(control_fd_, buf, sizeof buf - 1);
    if (n <= 0) return;
    control_partial_.append(buf, static_cast<size_t>(n));
    size_t nl;
    while ((nl = control_partial_.find('\n')) != std::string::npos) {
      const std::string line = control_partial_.substr(0, nl);
      control_partial_.erase(0, nl + 1);
      if (line.rfind("restart ", 0) != 0) continue;
      const std::string name = line.substr(8);
      bool found = false;
      for (auto& a : agents_) {
        if (a.name != name) continue;
        found = true;
        log_line("coord", "restart of " + name + " requested");
        if (a.pid > 0) {
          a.restart_requested = true;
          kill(a.pid, SIGTERM);
        } else {
          a.gave_up = false;
          a.crashes.clear();
          spawn(a);
          log_line("coord", "restarted " + a.name + " (pid " + std::to_string(a.pid) + ")");
        }
      }
      if (!found) log_line("coord", "restart: no agent '" + name + "' in set " + set_.name);
    }
  }

  void read_output(AgentProc& a) {
    char buf[4096];
    for (;;) {
      const ssize_t n = read(a.fd, buf, sizeof buf);
      if (n <= 0) break;
      a.partial.append(buf, static_cast<size_t>(n));
    }
    size_t nl;
    while ((nl = a.partial.find('\n')) != std::string::npos) {
      const std::string line = a.partial.substr(0, nl);
      a.partial.erase(0, nl + 1);
      if (line.rfind(masa::cli::kReadyPrefix, 0) == 0) {
        on_ready(a, line.substr(std::strlen(masa::cli::kReadyPrefix)));
      } else {
        if (tmux_)
          tmux_->append(a.name, line);
        else
          log_line(a.name, line);
      }
    }
  }

  void on_ready(AgentProc& a, const std::string& json_text) {
    try {
      const auto j = nlohmann::json::parse(json_text);
      a.client = j.value("client", a.name);
      a.inputs = j.value("inputs", std::vector<std::string>{});
      a.outputs = j.value("outputs", std::vector<std::string>{});
    } catch (const std::exception& e) {
      log_line("coord", a.name + ": unreadable ready line: " + e.what());
    }
    a.ready = true;
    log_line("coord", a.name + " ready (pid " + std::to_string(a.pid) + ", JACK client " + a.client + ")");
    connect_ports(a);
  }

  std::vector<std::string> ports_for(const std::string& spec, unsigned long flags) {
    if (jack_ == nullptr) return {};
    if (spec == "physical") return masa::live::jack_find_ports(jack_, "", flags | JackPortIsPhysical);
    return masa::live::jack_find_ports(jack_, spec, flags);
  }

  // docs/decisions.md D1: every JACK input of an agent is connected here, the k-th capture port to input_k.
  void connect_ports(AgentProc& a) {
    if (jack_ == nullptr) return;
    const auto has = [](const std::vector<std::vector<std::string>>& saved) {
      return std::any_of(saved.begin(), saved.end(), [](const auto& v) { return !v.empty(); });
    };
    const bool restore_in = has(a.saved_in), restore_out = has(a.saved_out);
    for (size_t k = 0; restore_in && k < a.inputs.size() && k < a.saved_in.size(); ++k) {
      for (const auto& src : a.saved_in[k]) {
        const std::string err = masa::live::jack_connect_ports(jack_, src, a.inputs[k]);
        log_line("coord", err.empty() ? "connected " + src + " -> " + a.inputs[k] + " (as before the restart)" : err);
      }
    }
    for (size_t k = 0; restore_out && k < a.outputs.size() && k < a.saved_out.size(); ++k) {
      for (const auto& dst : a.saved_out[k]) {
        const std::string err = masa::live::jack_connect_ports(jack_, a.outputs[k], dst);
        log_line("coord", err.empty() ? "connected " + a.outputs[k] + " -> " + dst + " (as before the restart)" : err);
      }
    }
    if (!a.inputs.empty() && !restore_in) {
      const auto sources = ports_for(r_.capture, JackPortIsOutput);
      if (sources.size() < a.inputs.size()) {
        log_line("coord", a.name + ": only " + std::to_string(sources.size()) + " capture ports match '" + r_.capture + "' for " +
                              std::to_string(a.inputs.size()) + " inputs");
      }
      for (size_t k = 0; k < a.inputs.size() && k < sources.size(); ++k) {
        const std::string err = masa::live::jack_connect_ports(jack_, sources[k], a.inputs[k]);
        log_line("coord", err.empty() ? "connected " + sources[k] + " -> " + a.inputs[k] : err);
      }
    }
    const bool plays = std::find(r_.play_agents.begin(), r_.play_agents.end(), a.type) != r_.play_agents.end();
    if (plays && !a.outputs.empty() && !restore_out) {
      const auto sinks = ports_for(r_.playback, JackPortIsInput);
      for (size_t k = 0; k < a.outputs.size() && k < sinks.size(); ++k) {
        const std::string err = masa::live::jack_connect_ports(jack_, a.outputs[k], sinks[k]);
        log_line("coord", err.empty() ? "connected " + a.outputs[k] + " -> " + sinks[k] : err);
      }
    }
  }

  void stop_all() {
    stopping_ = true;
    stop_agents();
    log_line("coord", "all agents stopped");
  }

  // SIGTERM to every agent (last started first), SIGKILL to any still running after 5 s.
  void stop_agents() {
    for (auto it = agents_.rbegin(); it != agents_.rend(); ++it)
      if (it->pid > 0) kill(it->pid, SIGTERM);
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < deadline) {
      bool any = false;
      for (auto& a : agents_) any = any || a.pid > 0;
      if (!any) break;
      poll_once(50);
      reap();
    }
    for (auto& a : agents_) {
      if (a.pid > 0) {
        log_line("coord", a.name + " did not stop within 5 s; killing it");
        kill(a.pid, SIGKILL);
        waitpid(a.pid, nullptr, 0);
        a.pid = -1;
      }
    }
  }

  CoordRequest r_;
  rt::SetConfig set_;
  std::vector<AgentProc> agents_;
  jack_client_t* jack_ = nullptr;
  std::unique_ptr<masa::cli::TmuxPanes> tmux_;
  int sigfd_ = -1;
  int wake_fd_ = -1;  // eventfd: JACK's threads wake poll() through it
  std::atomic<bool> jack_lost_{false}, ports_changed_{false};
  bool jack_down_ = false;
  Clock::time_point next_jack_try_;
  int exit_code_ = masa::cli::kExitOk;
  int control_fd_ = -1;
  fs::path control_path_;
  std::string control_partial_;
  bool stopping_ = false;
};

int send_restart(const CoordRequest& r) {
  if (r.args.size() != 2) {
    std::fprintf(stderr, "usage: masa coord restart AGENT\n");
    return masa::cli::kExitUsage;
  }
  const fs::path path = r.control.empty() ? default_control_path() : fs::path(r.control);
  const int fd = open(path.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd < 0) throw rt::ConfigError("no coordinator is running (control FIFO " + path.string() + " not open)");
  const std::string line = "restart " + r.args[1] + "\n";
  const bool ok = write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  close(fd);
  if (!ok) throw rt::ConfigError("cannot write to " + path.string());
  std::printf("asked the coordinator to restart %s\n", r.args[1].c_str());
  return masa::cli::kExitOk;
}

std::function<int()> add_coord(CLI::App& app) {
  auto r = std::make_shared<CoordRequest>();
  app.add_option("args", r->args, "SET (a name from configs/sets/ or a YAML path), or: restart AGENT")->required()->expected(1, 2);
  app.add_option("--set", r->overrides, "override a parameter: AGENT.PARAM=VALUE (repeatable)");
  app.add_option("--capture", r->capture, "JACK ports feeding each agent's input_1..K: 'physical' or a port regex (e.g. '^masa_play:')");
  app.add_option("--playback", r->playback, "JACK ports the playing agents' outputs go to: 'physical' or a regex");
  app.add_option("--play-agent", r->play_agents, "agent types whose outputs are connected to playback (default jack_write)");
  app.add_option("--control", r->control, "control FIFO (default $XDG_RUNTIME_DIR/masa-coord-UID.fifo)");
  app.add_option("--ready-timeout", r->ready_timeout, "seconds an agent may take to report ready")->check(CLI::PositiveNumber);
  app.add_option("--duration", r->duration, "stop everything after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-restarts", r->max_restarts, "crashes within 60 s after which an agent stays down")->check(CLI::NonNegativeNumber);
  app.add_flag("--no-restart", r->no_restart, "do not restart agents that crash");
  app.add_option("--jack-lost", r->jack_lost,
                 "when the JACK server stops: 'wait' (stop the set, start it again when the server is back) or 'exit' "
                 "(stop the set and exit with code 1)")
      ->check(CLI::IsMember({"wait", "exit"}))
      ->capture_default_str();
  app.add_option("--secure", r->secure,
                 "DDS Security for every agent and the dashboard with this keystore (masa keystore DIR): participants "
                 "without it can neither read nor inject");
  app.add_flag("--no-jack", r->no_jack, "run the agents without JACK (message-only sets)");
  app.add_flag("--tmux", r->tmux, "one tmux pane per agent (session masa-SET) instead of [agent]-prefixed lines");
  app.add_option("--tmux-socket", r->tmux_socket, "tmux server socket name (tmux -L), e.g. to keep it apart from yours");
  auto dashboard = std::make_shared<bool>(false);
  auto dashboard_port = std::make_shared<int>(8765);
  app.add_flag("--dashboard", *dashboard, "also serve the live browser view (the set's topics over DDS)");
  app.add_option("--dashboard-port", *dashboard_port, "port of the dashboard (0 = any free port)");
  app.footer("Logs of every agent appear on stdout prefixed with [agent]; the coordinator's own as [coord].");
  return [r, dashboard, dashboard_port] {
    if (r->args.front() == "restart") return send_restart(*r);
    if (r->args.size() != 1) {
      std::fprintf(stderr, "usage: masa coord SET (or: masa coord restart AGENT)\n");
      return masa::cli::kExitUsage;
    }
    const fs::path data_dir = rt::default_data_dir();
    rt::SetConfig set = rt::load_set(r->args.front(), data_dir);
    // Validate the whole set (types, parameters, overrides) before starting anything.
    rt::GraphOptions gopt;
    gopt.data_dir = data_dir;
    for (const auto& o : r->overrides) gopt.overrides.push_back(rt::parse_override(o));
    if (!set.array.empty()) gopt.input_channels = rt::load_array(set.array, data_dir).mic_count();
    (void)rt::build_graph(set, gopt);
    if (set.source.empty() || !fs::exists(set.source)) throw rt::ConfigError("set " + set.name + ": the coordinator needs a set file");
    set.source = fs::absolute(set.source);
    if (!r->secure.empty()) {
      // The agents (children) and the dashboard's transport read it from the environment.
      const fs::path keys = fs::absolute(r->secure);
      try {
        masa::dds::check_keystore(keys);
      } catch (const std::runtime_error& e) {
        throw rt::ConfigError(std::string("--secure: ") + e.what());
      }
      setenv("MASA_DDS_SECURITY", keys.c_str(), 1);
    }
    Coordinator::block_handled_signals();
    Coordinator c(*r, std::move(set));
    std::unique_ptr<masa::dashboard::LiveDashboard> dash;
    if (*dashboard) {
      dash = std::make_unique<masa::dashboard::LiveDashboard>("127.0.0.1", *dashboard_port);
      dash->start();
      std::printf("[coord] dashboard: %s\n", dash->url().c_str());
      std::fflush(stdout);
    }
    const int rc = c.run();
    if (dash) dash->stop();
    return rc;
  };
}

}  // namespace

MASA_REGISTER_COMMAND("coord", "start a set's agents as processes, connect JACK, restart, stop (masa coord restart AGENT)", add_coord)
