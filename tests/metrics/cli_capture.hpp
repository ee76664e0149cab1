#pragma once
// Runs the masa command line in-process with stdout and stderr captured (file descriptors
// redirected to temporary files), so tests can use test-only agents.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "command_registry.hpp"

namespace masa::test {

struct CliResult {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

inline CliResult run_masa(std::vector<std::string> args) {
  args.insert(args.begin(), "masa");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::cout.flush();
  std::fflush(stdout);
  std::fflush(stderr);
  FILE* fo = std::tmpfile();
  FILE* fe = std::tmpfile();
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  ::dup2(::fileno(fo), 1);
  ::dup2(::fileno(fe), 2);
  CliResult r;
  r.rc = masa::cli::run_cli(static_cast<int>(argv.size()), argv.data());
  std::cout.flush();
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(saved_out, 1);
  ::dup2(saved_err, 2);
  ::close(saved_out);
  ::close(saved_err);
  r.out = slurp(fo);
  r.err = slurp(fe);
  std::fclose(fo);
  std::fclose(fe);
  return r;
}

}  // namespace masa::test
