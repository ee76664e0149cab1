#include "masa/quality_estimation/window_checks.hpp"

#include <cmath>

namespace masa::quality {

WindowVerdict check_window_levels(std::span<const float> window, const WindowCheckParams& p) {
  double sum_sq = 0.0;
  int64_t clipped = 0;
  for (float v : window) {
    if (!std::isfinite(v)) return WindowVerdict::NonFinite;
    sum_sq += static_cast<double>(v) * v;
    if (std::abs(v) >= p.clip_level) ++clipped;
  }
  const double n = static_cast<double>(window.size());
  const double rms = window.empty() ? 0.0 : std::sqrt(sum_sq / n);
  if (!(rms > 0.0) || 20.0 * std::log10(rms) < p.silence_db) return WindowVerdict::Silent;
  if (static_cast<double>(clipped) > p.max_clipped_share * n) return WindowVerdict::Clipped;
  return WindowVerdict::Assess;
}

}  // namespace masa::quality
