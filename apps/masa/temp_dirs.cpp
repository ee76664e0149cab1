#include "temp_dirs.hpp"

#include <signal.h>
#include <unistd.h>

#include <mutex>
#include <set>
#include <thread>

#include "offline_run.hpp"

namespace fs = std::filesystem;

namespace masa::cli {

namespace {

// The directories held, and the self-pipe the signal handler writes the signal number into
// (write() is async-signal-safe; removing directories is not, so a thread does that).
struct Registry {
  std::mutex mutex;
  std::set<fs::path> dirs;
  int pipe_fds[2] = {-1, -1};
};

Registry& registry() {
  static Registry r;
  return r;
}

void on_signal(int sig) {
  const unsigned char s = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(registry().pipe_fds[1], &s, 1);
}

void watch() {
  Registry& r = registry();
  unsigned char sig = 0;
  while (::read(r.pipe_fds[0], &sig, 1) != 1) {
  }
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& d : r.dirs) {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
    r.dirs.clear();
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Installs the handlers once, and only over the default disposition: commands that handle the
// signals themselves (coord, live) keep theirs.
void install_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    Registry& r = registry();
    if (::pipe(r.pipe_fds) != 0) return;
    bool any = false;
    for (int sig : {SIGINT, SIGTERM}) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = on_signal;
      sigemptyset(&sa.sa_mask);
      ::sigaction(sig, &sa, nullptr);
      any = true;
    }
    if (any) std::thread(watch).detach();
  });
}

}  // namespace

TempDirBeside::TempDirBeside(const fs::path& dest) {
  install_once();
  path_ = make_temp_dir_beside(dest);
  std::lock_guard<std::mutex> lock(registry().mutex);
  registry().dirs.insert(path_);
}

TempDirBeside::~TempDirBeside() {
  {
    std::lock_guard<std::mutex> lock(registry().mutex);
    registry().dirs.erase(path_);
  }
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
}

void TempDirBeside::commit(const fs::path& dest, bool overwrite) {
  commit_directory(path_, dest, overwrite);
  committed_ = true;
}

}  // namespace masa::cli
