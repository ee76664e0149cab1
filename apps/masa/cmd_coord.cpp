// masa coord SET: the set's agents as processes (`masa agent NAME --in-set SET`), started in the
// set's order, each awaited until it prints its MASA_READY line (no fixed sleeps). Then the JACK
// inputs are connected explicitly (docs/decisions.md D1), logs are multiplexed with "[agent]" prefixes, a
// crashed agent is restarted, `masa coord restart AGENT` restarts one by hand, and SIGINT/SIGTERM
// stop every agent (children also get PDEATHSIG, so none outlives a killed coordinator).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <iostream>
#include <regex>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "command_registry.hpp"
#include "dashboard_server.hpp"
#include "tmux_panes.hpp"
#include "live_host.hpp"
#include "masa/live/jack_session.hpp"
#include "masa/runtime/array_config.hpp"
#include "masa/runtime/graph.hpp"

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
  std::vector<std::string> inputs, outputs;
  std::string client;
  std::deque<Clock::time_point> crashes;
};

void log_line(const std::string& who, const std::string& text) {
  std::printf("[%s] %s\n", who.c_str(), text.c_str());
  std::fflush(stdout);
}

pid_t spawn(AgentProc& a) {
  int p[2];
  if (pipe(p) != 0) throw std::runtime_error("pipe failed");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // Dies with the coordinator, however the coordinator ends.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    sigset_t none;
    sigemptyset(&none);
    pthread_sigmask(SIG_SETMASK, &none, nullptr);
    dup2(p[1], 1);
    dup2(p[1], 2);
    close(p[0]);
    close(p[1]);
    std::vector<char*> args;
    for (auto& s : a.argv) args.push_back(s.data());
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(p[1]);
  fcntl(p[0], F_SETFL, O_NONBLOCK);
  fcntl(p[0], F_SETFD, FD_CLOEXEC);
  a.pid = pid;
  a.fd = p[0];
  a.ready = false;
  a.partial.clear();
  return pid;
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
    open_control();
    if (!r_.no_jack) jack_ = masa::live::open_jack_client("masa_coord");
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
    // Start in order; each must be ready before the next starts.
    for (auto& a : agents_) {
      spawn(a);
      log_line("coord", "started " + a.name + " (pid " + std::to_string(a.pid) + ")");
      const auto deadline = Clock::now() + std::chrono::duration<double>(r_.ready_timeout);
      while (!a.ready && !stopping_) {
        if (Clock::now() > deadline) {
          log_line("coord", a.name + " did not report ready within " + std::to_string(static_cast<int>(r_.ready_timeout)) + " s; stopping");
          stop_all();
          return masa::cli::kExitBadInput;
        }
        if (a.pid < 0) {
          log_line("coord", a.name + " exited before it was ready; stopping");
          stop_all();
          return masa::cli::kExitBadInput;
        }
        poll_once(100);
      }
      if (stopping_) break;
    }
    if (!stopping_) log_line("coord", "all agents ready");
    const auto t0 = Clock::now();
    while (!stopping_) {
      poll_once(100);
      if (r_.duration > 0 && Clock::now() - t0 > std::chrono::duration<double>(r_.duration)) stopping_ = true;
    }
    stop_all();
    return masa::cli::kExitOk;
  }

  ~Coordinator() {
    if (jack_ != nullptr) jack_client_close(jack_);
    if (control_fd_ >= 0) {
      close(control_fd_);
      unlink(control_path_.c_str());
    }
  }

 private:
  void open_control() {
    control_path_ = r_.control.empty() ? default_control_path() : fs::path(r_.control);
    unlink(control_path_.c_str());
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
        if (stopping_) break;
        const bool asked = a.restart_requested;
        a.restart_requested = false;
        if (!asked && r_.no_restart) break;
        if (!asked) {
          a.crashes.push_back(Clock::now());
          while (!a.crashes.empty() && Clock::now() - a.crashes.front() > std::chrono::seconds(60)) a.crashes.pop_front();
          if (static_cast<int>(a.crashes.size()) > r_.max_restarts) {
            log_line("coord", a.name + " crashed " + std::to_string(a.crashes.size()) + " times within 60 s; not restarting it");
            a.gave_up = true;
            break;
          }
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
    if (!a.inputs.empty()) {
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
    if (plays && !a.outputs.empty()) {
      const auto sinks = ports_for(r_.playback, JackPortIsInput);
      for (size_t k = 0; k < a.outputs.size() && k < sinks.size(); ++k) {
        const std::string err = masa::live::jack_connect_ports(jack_, a.outputs[k], sinks[k]);
        log_line("coord", err.empty() ? "connected " + a.outputs[k] + " -> " + sinks[k] : err);
      }
    }
  }

  void stop_all() {
    stopping_ = true;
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
    log_line("coord", "all agents stopped");
  }

  CoordRequest r_;
  rt::SetConfig set_;
  std::vector<AgentProc> agents_;
  jack_client_t* jack_ = nullptr;
  std::unique_ptr<masa::cli::TmuxPanes> tmux_;
  int sigfd_ = -1;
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
    Coordinator::block_handled_signals();
    Coordinator c(*r, std::move(set));
    std::unique_ptr<masa::cli::LiveDashboard> dash;
    if (*dashboard) {
      dash = std::make_unique<masa::cli::LiveDashboard>("127.0.0.1", *dashboard_port);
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
