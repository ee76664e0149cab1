#pragma once
// The paper's protocol for the DOA optimizer on the synthetic closed loop: initial θ_est errors
// {1, 5, 10, 15, 20, 25}°, 10 runs each (5 with the error on either side, each with its own
// noise seed and phases); a run is good when the RMS error of the last 3/4 of its θ_corr is
// within ±5°.
#include <array>
#include <string>

#include "closed_loop.hpp"

namespace masa::doaopt::test {

inline constexpr std::array<double, 6> kProtocolErrors = {1, 5, 10, 15, 20, 25};
inline constexpr int kRunsPerError = 10;

struct ProtocolRow {
  std::array<int, 6> good{};         // good runs per error
  std::array<double, 6> mean_rms{};  // mean RMS error per error (deg)
  double average_good() const;
};

// `base` supplies everything but the error, its sign and the seed.
ProtocolRow run_protocol(const ClosedLoopConfig& base, uint64_t seed_base = 1000);

// The whole report (markdown): default parameters for both qualities, the (t_h, η) sweep and
// the variants. `quick` runs only the default rows.
std::string protocol_report(bool quick);

}  // namespace masa::doaopt::test
