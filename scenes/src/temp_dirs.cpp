#include "masa/scenes/temp_dirs.hpp"

#include <signal.h>
#include <unistd.h>

#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>

#include "masa/runtime/agent.hpp"

namespace fs = std::filesystem;

namespace masa::scenes {

void check_destination(const fs::path& dest, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dest, ec) && !overwrite) {
    throw rt::ConfigError(dest.string() + ": already exists; choose another --out or pass --overwrite");
  }
  if (fs::exists(dest, ec) && !fs::is_directory(dest, ec)) {
    throw rt::ConfigError(dest.string() + ": exists and is not a directory");
  }
}

void check_destination_spares(const fs::path& dest, const fs::path& input, const std::string& what) {
  std::error_code ec;
  const fs::path d = fs::weakly_canonical(fs::absolute(dest, ec), ec);
  const fs::path in = fs::weakly_canonical(fs::absolute(input, ec), ec);
  // Component-wise prefix: /a/b contains /a/b/c but not /a/bc.
  auto di = d.begin(), ii = in.begin();
  for (; di != d.end() && ii != in.end() && *di == *ii; ++di, ++ii) {
  }
  const bool inside = di == d.end() || (std::next(di) == d.end() && di->empty());
  if (inside) {
    throw rt::ConfigError("--out " + dest.string() + ": contains the " + what + " " + input.string() +
                          ", which replacing it would delete; choose another --out");
  }
}

fs::path make_temp_dir_beside(const fs::path& dest) {
  fs::path parent = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  fs::create_directories(parent);
  std::random_device rd;
  for (int i = 0; i < 100; ++i) {
    // Built piecewise: GCC 12 gives a false -Wrestrict on a chained string concatenation here.
    std::string name = ".";
    name.append(dest.filename().string()).append(".partial-").append(std::to_string(::getpid()));
    name.append("-").append(std::to_string(rd() % 100000));
    fs::path p = parent / name;
    std::error_code ec;
    if (fs::create_directory(p, ec)) return p;
  }
  throw rt::ConfigError(parent.string() + ": cannot create a temporary directory");
}

void commit_directory(const fs::path& tmp, const fs::path& dest, bool overwrite) {
  std::error_code ec;
  if (fs::exists(dest, ec)) {
    if (!overwrite) throw rt::ConfigError(dest.string() + ": already exists");
    fs::path old = make_temp_dir_beside(dest);
    fs::remove(old);
    fs::rename(dest, old);
    fs::rename(tmp, dest);
    fs::remove_all(old, ec);
    return;
  }
  fs::rename(tmp, dest);
}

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

}  // namespace masa::scenes
