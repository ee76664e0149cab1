#pragma once
// What every fuzz target shares: the parsers under test read files, so each input is written to
// a file of this process's own (replaced on every call, removed at exit).
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace masa::fuzz {

inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("masa-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(std::filesystem::temp_directory_path() / ("masa-fuzz-" + std::to_string(getpid())), ec);
    });
    return d;
  }();
  return dir;
}

// The input as a file named input<extension>.
inline std::filesystem::path input_file(const uint8_t* data, size_t size, const std::string& extension) {
  const auto path = scratch_dir() / ("input" + extension);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace masa::fuzz
