#pragma once
// The fixed-length histories of the optimizers (θ_hist, θ_est_hist, the Brute search's), oldest
// first: storage allocated once, the newest pushed at the back.
#include <algorithm>
#include <span>
#include <vector>

namespace masa::doaopt::detail {

// Shifts `v` one place toward the front and puts x at the back; n counts the valid entries.
inline void push_back_shift(std::vector<double>& v, int& n, double x) {
  std::rotate(v.begin(), v.begin() + 1, v.end());
  v.back() = x;
  n = std::min(n + 1, static_cast<int>(v.size()));
}

// The n valid (newest) entries.
inline std::span<const double> valid_tail(const std::vector<double>& v, int n) {
  return std::span<const double>(v).subspan(v.size() - static_cast<size_t>(n));
}

}  // namespace masa::doaopt::detail
