#pragma once
// Running other programs. Every call takes an argument vector and hands it to the kernel as it
// is (argv[0] looked up in PATH unless it holds a '/'): no shell ever parses a command line, so
// no path or argument needs quoting and none can inject one. The child's stdin is /dev/null and
// its signal mask is cleared (a caller that blocks signals for a signalfd does not pass that on).
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace masa::subprocess {

struct RunOptions {
  std::filesystem::path working_dir;  // empty: the caller's
  bool merge_stderr = false;          // true: stderr joins stdout in `out`
  bool capture = true;                // false: stdout and stderr go where the caller's go
};

struct RunResult {
  bool started = false;  // false: the program could not be run at all (`error` says why)
  std::string error;     // why it could not start (strerror text)
  int exit_code = -1;    // its exit status; -1 when a signal ended it
  int signal = 0;        // the signal that ended it, or 0
  std::string out;       // what it wrote on stdout (and stderr when merged)
  std::string err;       // what it wrote on stderr (not merged)
  bool ok() const { return started && exit_code == 0; }
  // "exit status N", "killed by signal N" or "could not start: ...", for messages.
  std::string describe() const;
};

// Runs the program to its end and returns how it ended and what it wrote.
RunResult run(const std::vector<std::string>& argv, const RunOptions& options = {});

struct SpawnOptions {
  bool die_with_parent = true;  // SIGTERM to the child when the caller dies, however it dies
};

struct Spawned {
  pid_t pid = -1;
  int output_fd = -1;  // read end of the child's stdout and stderr (non-blocking, close-on-exec)
};

// Starts the program without waiting (a supervisor's children). Throws std::runtime_error when
// it cannot be started; the caller reaps it (waitpid) and closes output_fd.
Spawned spawn(const std::vector<std::string>& argv, const SpawnOptions& options = {});

}  // namespace masa::subprocess
