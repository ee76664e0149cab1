// libs/subprocess: argument vectors reach the program verbatim (no shell), output and exit
// status come back, failures say why.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "masa/subprocess/subprocess.hpp"

namespace sp = masa::subprocess;
namespace fs = std::filesystem;

TEST(Subprocess, ArgumentsReachTheProgramVerbatim) {
  // What a shell would expand, split or execute stays one literal argument each.
  const std::string nasty = "it's a \"path\" with spaces; $(echo no) `echo no` *";
  const auto r = sp::run({"printf", "%s|%s", nasty, "x y"});
  ASSERT_TRUE(r.ok()) << r.describe();
  EXPECT_EQ(r.out, nasty + "|x y");
  EXPECT_TRUE(r.err.empty());
}

TEST(Subprocess, StdoutAndStderrSeparateOrMerged) {
  const std::vector<std::string> argv = {"sh", "-c", "echo out; echo err >&2; exit 3"};
  const auto r = sp::run(argv);
  EXPECT_TRUE(r.started);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_EQ(r.describe(), "exit status 3");
  const auto m = sp::run(argv, {.working_dir = {}, .merge_stderr = true, .capture = true});
  EXPECT_EQ(m.out, "out\nerr\n");
  EXPECT_TRUE(m.err.empty());
}

TEST(Subprocess, LargeOutputOnBothStreamsDoesNotDeadlock) {
  // More than a pipe holds (64 KiB) on stderr while stdout is also written.
  const auto r = sp::run({"sh", "-c", "head -c 300000 /dev/zero >&2; head -c 200000 /dev/zero"});
  ASSERT_TRUE(r.ok()) << r.describe();
  EXPECT_EQ(r.out.size(), 200000u);
  EXPECT_EQ(r.err.size(), 300000u);
}

TEST(Subprocess, WorkingDirectoryAndStdin) {
  const fs::path d = fs::temp_directory_path();
  const auto r = sp::run({"pwd"}, {.working_dir = d, .merge_stderr = false, .capture = true});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(fs::canonical(r.out.substr(0, r.out.size() - 1)), fs::canonical(d));
  const auto c = sp::run({"cat"});  // stdin is /dev/null: cat ends at once
  EXPECT_TRUE(c.ok());
  EXPECT_TRUE(c.out.empty());
}

TEST(Subprocess, MissingProgramAndSignalSayWhy) {
  const auto r = sp::run({"masa-no-such-program-here"});
  EXPECT_FALSE(r.started);
  EXPECT_NE(r.error.find("masa-no-such-program-here"), std::string::npos) << r.error;
  EXPECT_NE(r.describe().find("could not start"), std::string::npos);
  const auto k = sp::run({"sh", "-c", "kill -TERM $$"});
  EXPECT_TRUE(k.started);
  EXPECT_EQ(k.signal, SIGTERM);
  EXPECT_EQ(k.describe(), "killed by signal " + std::to_string(SIGTERM));
  EXPECT_FALSE(sp::run({}).started);
}

TEST(Subprocess, SpawnedChildWritesToItsPipeAndIsReaped) {
  const sp::Spawned c = sp::spawn({"sh", "-c", "echo hello; echo there >&2"});
  ASSERT_GT(c.pid, 0);
  std::string got;
  char buf[256];
  for (;;) {
    struct pollfd p = {c.output_fd, POLLIN, 0};
    ASSERT_GE(poll(&p, 1, 5000), 1);
    const ssize_t n = read(c.output_fd, buf, sizeof buf);
    if (n <= 0) break;
    got.append(buf, static_cast<size_t>(n));
  }
  close(c.output_fd);
  int status = 0;
  ASSERT_EQ(waitpid(c.pid, &status, 0), c.pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(got, "hello\nthere\n");
}
