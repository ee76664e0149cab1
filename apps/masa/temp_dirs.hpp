#pragma once
// Result directories are written beside their destination and renamed into place when complete
// (so a failed command leaves the old result, or nothing). TempDirBeside owns one such directory:
// it is removed when the command fails (the destructor) and also when the process is stopped by
// SIGINT or SIGTERM (a watcher thread removes every directory still held, then lets the signal
// end the process as it would have).
#include <filesystem>

namespace masa::cli {

class TempDirBeside {
 public:
  // Creates DEST's parent if needed and a fresh ".NAME.partial-PID-N" directory in it.
  explicit TempDirBeside(const std::filesystem::path& dest);
  ~TempDirBeside();
  TempDirBeside(const TempDirBeside&) = delete;
  TempDirBeside& operator=(const TempDirBeside&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Renames the directory to dest (replacing it when overwrite; ConfigError when it exists
  // otherwise); the directory is then no longer removed.
  void commit(const std::filesystem::path& dest, bool overwrite);

 private:
  std::filesystem::path path_;
  bool committed_ = false;
};

}  // namespace masa::cli
