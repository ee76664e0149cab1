#include "masa/sim/rt60_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace masa::sim {

namespace {

WallArray absorption_for(double s, const WallArray& weights) {
  WallArray a{};
  for (size_t w = 0; w < a.size(); ++w) a[w] = std::min(0.999, 1.0 - std::exp(-s * weights[w]));
  return a;
}

// The s whose area-weighted mean absorption is `mean` (bisection: the mean grows with s).
double s_for_mean(const std::array<double, 3>& size, const WallArray& weights, double mean) {
  double lo = 0.0, hi = 1.0;
  ShoeboxRoom r{size, {}};
  for (int i = 0; i < 60; ++i) {
    r.absorption = absorption_for(hi, weights);
    if (mean_absorption(r) >= mean) break;
    hi *= 2.0;
  }
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    r.absorption = absorption_for(mid, weights);
    (mean_absorption(r) < mean ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

std::vector<double> probe_energy(const ShoeboxRoom& room, std::span<const Vec3> sources, Vec3 mic,
                                 const ImageSourceOptions& options) {
  const Vec3 mics[1] = {mic};
  ImageSourceOptions o = options;
  o.length_s = static_cast<double>(rir_length_samples(room, sources, mics, options)) / options.sample_rate;
  std::vector<double> e;
  for (const Vec3& s : sources) {
    const auto rirs = image_source_rirs(room, s, mics, o);
    if (e.empty()) e.assign(rirs[0].size(), 0.0);
    for (size_t i = 0; i < rirs[0].size() && i < e.size(); ++i) e[i] += static_cast<double>(rirs[0][i]) * rirs[0][i];
  }
  return e;
}

Rt60Fit fit_absorption_to_rt60(const std::array<double, 3>& size, double target, std::span<const Vec3> probes,
                               Vec3 probe_mic, const ImageSourceOptions& options, const Rt60FitOptions& fit) {
  if (!std::isfinite(target) || target <= 0.0)
    throw SceneError(fmt("rt60 must be a positive time in seconds, got %g", target));
  if (probes.empty()) throw SceneError("rt60 fit: no probe source");
  for (double w : fit.weights)
    if (!std::isfinite(w) || w <= 0.0) throw SceneError("absorption_weights must be positive");
  if (options.anechoic) throw SceneError("an anechoic room has no reverberation time to fit");
  Rt60Fit out;
  out.sabine_absorption = sabine_absorption(size, target, options.speed_of_sound);
  const double t_min = target * out.sabine_absorption;  // Sabine RT60 with fully absorbing walls
  if (out.sabine_absorption >= 1.0) {
    throw SceneError(
        fmt("target RT60 %.3g s is unreachable in this room: Sabine's formula needs a mean absorption of %.2f "
            "(above 1); the shortest it allows is %.3g s. Ask for more, or make the room larger",
            target, out.sabine_absorption, t_min));
  }
  const double s_max = -std::log(1.0 - 0.999) / *std::min_element(fit.weights.begin(), fit.weights.end());
  double s = s_for_mean(size, fit.weights, out.sabine_absorption);
  const double s_min = s / 20.0;  // keeps the responses (and the cost) bounded
  double best_err = INFINITY;
  double direct = 0.0;
  for (const Vec3& p : probes) direct = std::max(direct, norm(p - probe_mic) / options.speed_of_sound);
  ImageSourceOptions probe = options;
  double span = 1.6 * target;  // response length after the direct sound
  for (int it = 1; it <= fit.max_iterations; ++it) {
    ShoeboxRoom room{size, absorption_for(s, fit.weights)};
    if (options.length_s <= 0.0) probe.length_s = direct + span;
    const auto energy = probe_energy(room, probes, probe_mic, probe);
    DecayMeasurement m = measure_decay_energy(energy, options.sample_rate);
    if (!std::isfinite(m.t30) && std::isfinite(m.t20) && options.length_s <= 0.0 && span < 4.0 * target) {
      // The decay outlasted the response: measure again on a longer one.
      span *= 1.6;
      --it;
      continue;
    }
    const double t = m.rt60();
    if (!std::isfinite(t)) {
      throw SceneError(
          fmt("target RT60 %.3g s: the simulated response decays too little to measure (%.0f dB of range); "
              "check max_order",
              target, m.dynamic_range_db));
    }
    const double err = std::abs(t - target) / target;
    if (err < best_err) {
      best_err = err;
      out.absorption = room.absorption;
      out.measured = m;
      out.iterations = it;
    }
    if (err <= fit.aim) break;
    // The image-source decay behaves like Eyring's: T is inversely proportional to
    // s = -ln(1 - alpha).
    const double next = std::clamp(s * t / target, s_min, s_max);
    if (next == s) break;  // pinned at a limit
    s = next;
  }
  if (best_err > fit.tolerance) {
    throw SceneError(
        fmt("target RT60 %.3g s is unreachable in this room with frequency-independent walls: the closest the "
            "simulated response came is %.3g s (%.1f %% off; ",
            target, out.measured.rt60(), 100.0 * best_err) +
        fmt("%.0f %% allowed). Check max_order and the room size", 100.0 * fit.tolerance));
  }
  return out;
}

}  // namespace masa::sim
