#include "closed_loop.hpp"

#include <cmath>
#include <random>

#include "masa/core/angles.hpp"

namespace masa::doaopt::test {

double Landscape::value(double error_deg) const {
  if (!table_error_deg.empty()) {
    const auto& x = table_error_deg;
    const auto& y = table_value;
    if (error_deg <= x.front()) return y.front();
    if (error_deg >= x.back()) return y.back();
    size_t i = 1;
    while (x[i] < error_deg) ++i;
    const double f = (error_deg - x[i - 1]) / (x[i] - x[i - 1]);
    return y[i - 1] + f * (y[i] - y[i - 1]);
  }
  const double e = std::min(std::abs(error_deg), plateau_deg);
  return floor + (peak - floor) * std::exp(-0.5 * (e / width_deg) * (e / width_deg));
}

namespace {
// docs/results/beamform.md, "Two talkers and the steering-error curve", speech, beamformphase.
const std::vector<double> kErrors = {-30, -25, -20, -15, -10, -5, 0, 5, 10, 15, 20, 25, 30};
const std::vector<double> kGainDb = {1.84, 4.03, 6.95, 8.25, 9.51, 10.89, 11.45, 10.41, 8.84, 7.25, 6.11, 3.59, 1.29};
constexpr double kBaselineDb = -0.97;
}  // namespace

Landscape sdr_landscape() {
  Landscape l;
  l.noise = 1.0;
  l.table_error_deg = kErrors;
  for (double g : kGainDb) l.table_value.push_back(g + kBaselineDb);
  l.peak = 11.45 + kBaselineDb;
  l.floor = 1.29 + kBaselineDb;
  return l;
}

Landscape stoi_landscape() {
  Landscape l;
  l.noise = 0.006;
  l.table_error_deg = kErrors;
  const double lo = 1.29, hi = 11.45;
  for (double g : kGainDb) l.table_value.push_back(0.72 + 0.16 * (g - lo) / (hi - lo));
  l.peak = 0.88;
  l.floor = 0.72;
  return l;
}

Landscape gaussian_stoi_landscape() { return Landscape{}; }

ClosedLoopResult run_closed_loop(const ClosedLoopConfig& c) {
  constexpr double kBlock = 1024.0 / 48000.0;
  std::mt19937_64 rng(c.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 1.0);

  CorrectorParams p;
  p.optimizer.eta = c.eta;
  p.optimizer.q_max = quality_max(c.type);
  p.optimizer.merge = c.merge;
  p.optimizer.opt_correction = c.opt_correction;
  p.optimizer.reset_windows = c.reset_windows;
  p.optimizer.keep_best_quality_on_reset = c.keep_best_quality_on_reset;
  p.optimizer.best_is_measured_theta = c.best_is_measured_theta;
  p.window_s = c.t_h;
  DoaCorrector corr;
  corr.configure(p);
  corr.reset(0.0);

  ClosedLoopResult r;
  const int blocks = static_cast<int>(c.duration_s / kBlock);
  const int window_blocks = static_cast<int>(std::lround(c.sqa_window_s / kBlock));
  std::vector<double> steered_quality(static_cast<size_t>(blocks), 0.0);  // per block, noiseless
  // Soundloc reports from a random phase; onlinesqa's first sample needs a full window.
  double next_est = phase(rng) / c.est_rate_hz;
  double next_q = c.sqa_window_s + phase(rng) * c.t_h;
  double next_tick = c.t_h;
  bool have_smoothed = false;
  double smoothed = 0.0;
  std::optional<double> steering;

  auto on_publish = [&](std::optional<double> theta, double t) {
    if (!theta) return;
    steering = *theta;
    r.publish_t.push_back(t);
    r.theta_corr.push_back(*theta);
    r.states.push_back(corr.optimizer().state());
  };
  for (int k = 0; k < blocks; ++k) {
    const double t = k * kBlock;
    while (next_est <= t) {
      const double est = c.est_override ? c.est_override(next_est, steering.value_or(0.0))
                                        : c.truth(next_est) + c.est_error_deg + c.est_jitter_deg * unit(rng);
      if (c.est_stream || !corr.started()) {
        const float doa = static_cast<float>(wrap180(est));
        const float conf = static_cast<float>(c.est_confidence);
        on_publish(corr.on_estimates({&doa, 1}, {&conf, 1}, t), t);
      }
      next_est += 1.0 / c.est_rate_hz;
    }
    while (next_q <= t) {
      // Mean of the quality the enhancer reached over onlinesqa's window, plus noise, smoothed.
      double sum = 0.0;
      int n = 0;
      for (int j = std::max(0, k - window_blocks); j < k; ++j, ++n) sum += steered_quality[static_cast<size_t>(j)];
      const double raw = (n > 0 ? sum / n : c.landscape.value(180.0)) + c.landscape.noise * unit(rng);
      smoothed = have_smoothed ? c.smooth_alpha * raw + (1.0 - c.smooth_alpha) * smoothed : raw;
      have_smoothed = true;
      r.quality_t.push_back(t);
      r.quality.push_back(smoothed);
      on_publish(corr.on_quality(smoothed, t), t);
      next_q += c.t_h;
    }
    while (next_tick <= t) {
      on_publish(corr.tick(t), t);
      next_tick += c.t_h;
    }
    // This block is enhanced with the direction steered now (the beamformer's start value
    // before the first θ_corr is soundloc's first report).
    const double st = steering ? *steering : c.truth(t) + c.est_error_deg;
    steered_quality[static_cast<size_t>(k)] = c.landscape.value(angular_difference(st, c.truth(t)));
  }
  const size_t n = r.theta_corr.size();
  const size_t from = n / 4;
  double s = 0.0;
  for (size_t i = from; i < n; ++i) {
    const double e = angular_difference(r.theta_corr[i], c.truth(r.publish_t[i]));
    s += e * e;
  }
  r.rms_last_3_4 = n > from ? std::sqrt(s / static_cast<double>(n - from)) : 1e9;
  r.good = r.rms_last_3_4 <= 5.0;
  r.counters = corr.counters();
  r.final_state = corr.optimizer().state();
  r.excitements = r.final_state.excitements;
  r.resets = r.final_state.resets;
  return r;
}

}  // namespace masa::doaopt::test
