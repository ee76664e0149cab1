#pragma once
// Result directories are written beside their destination and renamed into place when complete
// (so a failed command leaves the old result, or nothing): the destination is checked first, the
// directory made beside it (same filesystem, so the rename is atomic) and committed at the end.
// TempDirBeside owns one such directory:
// it is removed when the command fails (the destructor) and also when the process is stopped by
// SIGINT or SIGTERM (a watcher thread removes every directory still held, then lets the signal
// end the process as it would have).
#include <filesystem>
#include <string>

namespace masa::scenes {

// Replaces `dest` by the completed directory `tmp` (refusing when dest exists unless overwrite).
void commit_directory(const std::filesystem::path& tmp, const std::filesystem::path& dest, bool overwrite);
// A fresh temporary directory beside `dest`.
std::filesystem::path make_temp_dir_beside(const std::filesystem::path& dest);
// Fails early when dest exists and may not be replaced.
void check_destination(const std::filesystem::path& dest, bool overwrite);
// Refuses (ConfigError) an output directory that is, or contains, an input: replacing it would
// delete the input ("--out" names the option in the message, `what` the input).
void check_destination_spares(const std::filesystem::path& dest, const std::filesystem::path& input,
                              const std::string& what);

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

}  // namespace masa::scenes
