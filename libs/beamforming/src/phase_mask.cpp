#include "masa/beamforming/phase_mask.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::beamforming {

inline constexpr int kMaxMaskMics = 64;

namespace {

// |arg(re + j·im)| in [0, π] from a 7th-order minimax arctangent on [0, 1] (error below
// 1e-5 rad = 0.0006°, far under any min_phase): std::atan2 per mic pair and bin was most of the
// phase mask's time.
inline float abs_angle(float re, float im) {
  const float ax = std::abs(re), ay = std::abs(im);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0.0f) return 0.0f;
  const float a = lo / hi;
  const float s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  if (ay > ax) r = 1.57079637f - r;
  if (re < 0.0f) r = 3.14159274f - r;
  return r;
}

// |z| without std::abs's hypot (overflow-safe and slow); spectra are far from float's limits.
inline float magnitude(std::complex<float> z) { return std::sqrt(z.real() * z.real() + z.imag() * z.imag()); }

}  // namespace

std::optional<std::string> validate(const PhaseMaskParams& p) {
  if (!(p.min_phase_deg > 0.0 && p.min_phase_deg <= 180.0)) return "min_phase must be in (0, 180] degrees";
  if (!(p.mag_mult >= 0.0 && p.mag_mult <= 1.0)) return "mag_mult must be in [0, 1]";
  if (!(p.mag_threshold >= 0.0 && std::isfinite(p.mag_threshold))) return "mag_threshold must be finite and >= 0";
  return std::nullopt;
}

int phase_mask_spectra(std::span<const std::complex<float>> spectra, const SteeringTable& steering, int fft_size,
                       const PhaseMaskParams& params, std::span<std::complex<float>> target,
                       std::span<std::complex<float>> interference, InterferenceRule rule) {
  const int M = steering.mics();
  const size_t B = static_cast<size_t>(steering.bins());
  const bool mix = !interference.empty();
  const float inv_m = 1.0f / static_cast<float>(M);
  const float inv_pairs = 2.0f / static_cast<float>(M * (M - 1));
  // Compare against the summed pairwise differences: one multiply less per bin.
  const float limit_sum = static_cast<float>(deg_to_rad(params.min_phase_deg)) / inv_pairs;
  const float threshold = static_cast<float>(params.mag_threshold * fft_size);
  const float reject = static_cast<float>(params.mag_mult);
  std::array<std::complex<float>, kMaxMaskMics> u{};

  target[0] = spectra[0];
  if (mix) interference[0] = rule == InterferenceRule::Complement ? std::complex<float>{} : spectra[0];
  int accepted = 0;
  for (size_t k = 1; k < B; ++k) {
    float mbar = 0.0f;
    for (int m = 0; m < M; ++m) mbar += magnitude(spectra[static_cast<size_t>(m) * B + k]);
    mbar *= inv_m;
    const std::complex<float> x0 = spectra[k];
    bool accept = false;
    if (mbar > threshold) {
      for (int m = 0; m < M; ++m) u[static_cast<size_t>(m)] = std::conj(steering.weights(m)[k]) * spectra[static_cast<size_t>(m) * B + k];
      // |wrap(ψa − ψb)| = |arg(ua · conj(ub))|: the fold of docs/design.md §10.2 without wrapping
      // by hand.
      float sum = 0.0f;
      for (int a = 0; a < M && sum < limit_sum; ++a) {
        for (int b = a + 1; b < M; ++b) {
          const std::complex<float> d = u[static_cast<size_t>(a)] * std::conj(u[static_cast<size_t>(b)]);
          sum += abs_angle(d.real(), d.imag());
        }
      }
      accept = sum < limit_sum;
    }
    const float g = accept ? 1.0f : reject;
    accepted += accept ? 1 : 0;
    const float a0 = magnitude(x0);
    const std::complex<float> y = a0 > 0.0f ? x0 * (g * mbar / a0) : std::complex<float>{g * mbar, 0.0f};
    target[k] = y;
    if (mix) {
      if (rule == InterferenceRule::Complement) {
        interference[k] = x0 - y;
      } else {
        interference[k] = accept ? std::complex<float>{} : x0;
      }
    }
  }
  return accepted;
}

}  // namespace masa::beamforming
