#pragma once
// What the Demucs engine tests share: configs of any size, random weight files written to a
// scratch folder of the process, and seeded noise.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "masa/enhancement/demucs.hpp"
#include "masa/nn/safetensors.hpp"

namespace masa::test {

inline enhancement::DemucsConfig demucs_config(int H = 8, int L = 4, int R = 1, bool normalize = true) {
  enhancement::DemucsConfig c;
  c.hidden = H;
  c.depth = L;
  c.resample = R;
  c.normalize = normalize;
  return c;
}

inline std::filesystem::path enhancement_scratch(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("masa_enh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d / name;
}

inline std::vector<float> noise(size_t n, uint32_t seed, float scale = 0.2f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, scale);
  std::vector<float> x(n);
  for (auto& v : x) v = g(rng);
  return x;
}

// A random Demucs ("demucs") or DemucsMix ("demucsmix") written as NAME and loaded back.
inline nn::SafeTensors random_demucs_file(const enhancement::DemucsConfig& c, const std::string& arch,
                                          const std::string& name, uint64_t seed = 42) {
  auto meta = c.to_metadata();
  meta["architecture"] = arch;
  nn::write_safetensors(enhancement_scratch(name), enhancement::demucs_random_state(c, arch, seed), meta);
  return nn::SafeTensors::load(enhancement_scratch(name));
}

}  // namespace masa::test
