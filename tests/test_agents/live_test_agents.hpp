#pragma once
// Test agents for the live and DDS runtimes that a test reads back directly.
#include <vector>

#include "masa/runtime/registry.hpp"

namespace masa::test {

// Records the first (most confident first as published) DOA of every /theta_est message.
class DoaRecorder : public rt::Agent {
 public:
  void declare(rt::Declaration& d) override;
  void configure(const rt::ConfigureContext&) override { first_doa.reserve(1 << 14); }
  std::vector<float> first_doa;
  std::vector<int64_t> stamp;
};

}  // namespace masa::test
