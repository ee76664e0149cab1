#pragma once
// Test helpers for the live and DDS tests: child processes with a line reader, a private JACK
// dummy server, loopback-only DDS settings. Header-only; used by tests/live and tests/dds.
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/file.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <jack/jack.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <functional>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace masa::testing {

// A DDS domain no other test process on this machine holds: the first free one of 1..200 from
// a start drawn from the pid, held by an flock on /tmp/masa-test-dds-domain-N.lock for the
// life of this process (pid % 200 alone let two concurrent tests share a domain).
inline int reserve_dds_domain() {
  static const int domain = [] {
    for (int i = 0; i < 200; ++i) {
      const int d = 1 + (static_cast<int>(getpid()) + i) % 200;
      const std::string path = "/tmp/masa-test-dds-domain-" + std::to_string(d) + ".lock";
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open: the lock lives with us
      ::close(fd);
    }
    return 1 + static_cast<int>(getpid()) % 200;
  }();
  return domain;
}

// DDS only on 127.0.0.1 (no multicast), and a domain of this test process's own so parallel
// test runs do not meet. Children inherit the environment.
inline void use_loopback_dds() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>",
         1);
  setenv("ROS_DOMAIN_ID", std::to_string(reserve_dds_domain()).c_str(), 1);
}

// Polls f until it holds or `seconds` pass (for states another process or thread reaches,
// such as a DDS match); returns its last value.
inline bool wait_until(const std::function<bool()>& f, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return f();
}

class Child {
 public:
  Child() = default;
  explicit Child(const std::vector<std::string>& argv) { start(argv); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (fd_ >= 0) close(fd_);
  }

  void start(const std::vector<std::string>& argv) {
    if (fd_ >= 0) close(fd_);  // a Child may be started again once the last one ended
    fd_ = -1;
    int p[2];
    if (pipe(p) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(p[1], 1);
      dup2(p[1], 2);
      close(p[0]);
      close(p[1]);
      // Own process group: a test that fails cannot leave grandchildren behind (coord).
      setpgid(0, 0);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    close(p[1]);
    fd_ = p[0];
    fcntl(fd_, F_SETFL, O_NONBLOCK);
  }

  pid_t pid() const { return pid_; }
  bool running() const { return pid_ > 0; }

  // Next whole line within `seconds`; false on timeout or end of output.
  bool read_line(std::string& line, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      const auto nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        all_ += line + "\n";
        return true;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0 || fd_ < 0) return false;
      pollfd pfd{fd_, POLLIN, 0};
      if (poll(&pfd, 1, static_cast<int>(left)) <= 0) continue;
      char buf[4096];
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n == 0) {
        close(fd_);
        fd_ = -1;
        if (!buffer_.empty()) {
          line = buffer_;
          all_ += buffer_;
          buffer_.clear();
          return true;
        }
        return false;
      }
      if (n > 0) buffer_.append(buf, static_cast<size_t>(n));
    }
  }

  // Reads lines until one starts with `prefix` (returned without it).
  bool wait_for(const std::string& prefix, std::string& rest, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    std::string line;
    for (;;) {
      const double left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0 || !read_line(line, left)) return false;
      if (line.rfind(prefix, 0) == 0) {
        rest = line.substr(prefix.size());
        return true;
      }
    }
  }

  // Everything until the child closes its output (or `seconds`).
  std::string read_rest(double seconds) {
    std::string line;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (read_line(line, std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count())) {
    }
    return all_;
  }
  const std::string& output() const { return all_; }

  void signal(int sig) {
    if (pid_ > 0) kill(pid_, sig);
  }
  // Exit code (128+signal when killed), or -1 if it did not end within `seconds`.
  int wait(double seconds) {
    if (pid_ <= 0) return exit_code_;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        exit_code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return exit_code_;
      }
      if (std::chrono::steady_clock::now() > end) return -1;
      // Keep the pipe drained so a chatty child never blocks on write.
      std::string line;
      read_line(line, 0.02);
    }
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  int exit_code_ = -1;
  std::string buffer_, all_;
};

// Whether this process may schedule a thread SCHED_FIFO (root, CAP_SYS_NICE or an rtprio limit).
inline bool realtime_scheduling_allowed() {
  bool ok = false;
  std::thread([&ok] {
    sched_param p{};
    p.sched_priority = 1;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  }).join();
  return ok;
}

// `jackd -d dummy -r 48000 -p 1024` on a private server name (JACK_DEFAULT_SERVER, set for this
// process and its children); stopped by the destructor. Real-time (-R) where the machine allows
// it: then the server's and the clients' process threads run SCHED_FIFO and other work on a
// 2-core machine does not make the dummy driver miss periods; else -r.
class JackDummyServer {
 public:
  JackDummyServer() {
    static int count = 0;
    name_ = "masa-test-" + std::to_string(getpid()) + "-" + std::to_string(count++);
    setenv("JACK_DEFAULT_SERVER", name_.c_str(), 1);
    setenv("JACK_NO_AUDIO_RESERVATION", "1", 1);
    start();
  }
  ~JackDummyServer() { stop(); }
  // The server of the same name again (after stop()); true once a client can connect.
  bool start() {
    static const bool realtime = realtime_scheduling_allowed();
    server_.start({"jackd", realtime ? "-R" : "-r", "-d", "dummy", "-r", "48000", "-p", "1024", "-C", "3", "-P", "2"});
    ready_ = false;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < end) {
      jack_status_t st{};
      jack_client_t* c = jack_client_open("masa-test-probe", JackNoStartServer, &st);
      if (c != nullptr) {
        jack_client_close(c);
        ready_ = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return ready_;
  }
  // Stops the server (as a crash of jackd would, for its clients).
  void stop() {
    if (!server_.running()) return;
    server_.signal(SIGTERM);
    if (server_.wait(5) < 0) {
      server_.signal(SIGKILL);
      server_.wait(5);
    }
    ready_ = false;
  }
  bool ready() const { return ready_; }
  const std::string& name() const { return name_; }
  std::string log() { return server_.read_rest(0.1); }

 private:
  std::string name_;
  Child server_;
  bool ready_ = false;
};

// CPU time of a process over its life so far, as a share of one core (/proc/PID/stat).
inline double cpu_share(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close_paren = stat.rfind(')');
  if (close_paren == std::string::npos) return NAN;
  std::istringstream f(stat.substr(close_paren + 2));
  std::vector<std::string> fields{std::istream_iterator<std::string>(f), std::istream_iterator<std::string>()};
  // Fields after the name, from "state" (field 3): utime 14, stime 15, starttime 22.
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  const double cpu = (std::stod(fields[14 - 3]) + std::stod(fields[15 - 3])) / ticks;
  const double start = std::stod(fields[22 - 3]) / ticks;
  std::ifstream up("/proc/uptime");
  double uptime = 0;
  up >> uptime;
  return cpu / std::max(1e-3, uptime - start);
}

}  // namespace masa::testing
