#pragma once
// What a window of speech must pass before a quality model is asked about it, and how the
// estimates are smoothed: onlinesqa and onlinesqa_brute share these (docs/quality_estimation.md §4).
#include <cstdint>
#include <span>

namespace masa::quality {

struct WindowCheckParams {
  double silence_db = -60.0;         // RMS below this: silence
  double clip_level = 0.99;          // |x| at or above this is clipped
  double max_clipped_share = 0.001;  // more clipped samples than this share: not assessed
};

enum class WindowVerdict { Assess, NonFinite, Silent, Clipped };

// The level checks of one window (in any order of its samples: only sums and counts).
// Real-time safe.
WindowVerdict check_window_levels(std::span<const float> window, const WindowCheckParams& p);

// Q_k ← α·Q_new + (1 − α)·Q_{k−1} for STOI and SI-SDR, each with its own α; the first estimate
// starts the smoothing. (The reference weights the previous value by smooth_weight w, i.e.
// α = 1 − w.)
class QualitySmoother {
 public:
  void configure(double stoi_alpha, double sdr_alpha) {
    stoi_alpha_ = stoi_alpha;
    sdr_alpha_ = sdr_alpha;
    reset();
  }
  void reset() { have_ = false, stoi_ = sdr_ = 0.0; }
  void update(double stoi, double sdr) {
    if (!have_) {
      stoi_ = stoi, sdr_ = sdr, have_ = true;
      return;
    }
    stoi_ = stoi_alpha_ * stoi + (1.0 - stoi_alpha_) * stoi_;
    sdr_ = sdr_alpha_ * sdr + (1.0 - sdr_alpha_) * sdr_;
  }
  double stoi() const { return stoi_; }
  double sdr() const { return sdr_; }

 private:
  double stoi_alpha_ = 1.0, sdr_alpha_ = 1.0;
  bool have_ = false;
  double stoi_ = 0.0, sdr_ = 0.0;
};

}  // namespace masa::quality
