#include "masa/doa_optimization/doa_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "masa/core/angles.hpp"
#include "history.hpp"
#include "masa/doa_optimization/merge_statistics.hpp"

namespace masa::doaopt {

using detail::push_back_shift;
using detail::valid_tail;

double quality_max(QualityType t) { return t == QualityType::Sdr ? 100.0 : 1.0; }

std::string OptimizerParams::validate() const {
  auto finite_pos = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!finite_pos(eta)) return "eta must be a positive number";
  if (!std::isfinite(q_max)) return "q_max must be finite";
  if (!(beta_m >= 0.0 && beta_m < 1.0)) return "beta_m must be in [0, 1)";
  if (!(beta_v >= 0.0 && beta_v < 1.0)) return "beta_v must be in [0, 1)";
  if (!finite_pos(epsilon)) return "epsilon must be a positive number";
  if (history_length < 2 || history_length > 1000) return "history_length must be in [2, 1000]";
  if (warmup_windows < 0 || warmup_windows > 1000) return "warmup_windows must be in [0, 1000] (0 = history_length)";
  if (reset_windows < 1) return "reset_windows must be at least 1";
  if (estimate_history_length < 2 || estimate_history_length > 1000) return "estimate_history_length must be in [2, 1000]";
  if (bored_windows < 0) return "bored_windows must not be negative";
  if (!(sigma_est_bored >= 0.0) || !std::isfinite(sigma_est_bored)) return "sigma_est_bored must be a non-negative number";
  if (!(sigma_corr_bored >= 0.0) || !std::isfinite(sigma_corr_bored)) return "sigma_corr_bored must be a non-negative number";
  if (!(probe_start_deg >= 0.0 && probe_start_deg <= 30.0)) return "probe_start_deg must be in [0, 30] degrees";
  return {};
}

void DoaOptimizer::configure(const OptimizerParams& p) {
  if (auto err = p.validate(); !err.empty()) throw std::invalid_argument("doa optimizer: " + err);
  p_ = p;
  hist_.assign(static_cast<size_t>(p.history_length), 0.0);
  est_hist_.assign(static_cast<size_t>(p.estimate_history_length), 0.0);
  est_weights_.assign(static_cast<size_t>(p.estimate_history_length), 0.0);
  sigmoid_weights(est_weights_);
  scratch_.assign(static_cast<size_t>(p.estimate_history_length), 0.0);
  reset();
}

void DoaOptimizer::reset() {
  // "All variables are initialised at 0, unless stated otherwise": Q_best ← Q_MAX, θ_best ← None.
  s_ = OptimizerState{};
  s_.q_best = p_.q_max;
  s_.q_best_set = true;
  s_.alg1_active = p_.opt_correction;
  std::fill(hist_.begin(), hist_.end(), 0.0);
  hist_n_ = 0;
  std::fill(est_hist_.begin(), est_hist_.end(), 0.0);
  est_n_ = 0;
  started_ = false;
  theta_of_q_best_.reset();
}

double DoaOptimizer::start(double theta0_deg) {
  started_ = true;
  s_.theta_c = wrap180(theta0_deg);
  s_.probe_pending = p_.probe_start_deg > 0.0;
  loop_top();
  return s_.theta_c;
}

void DoaOptimizer::add_estimate(double theta_est_deg) { push_back_shift(est_hist_, est_n_, wrap180(theta_est_deg)); }

double DoaOptimizer::update(double quality) {
  if (!started_) return s_.theta_c;
  ++s_.windows;
  // Q_p ← Q_c; Q_c ← quality_norm(Q).
  s_.q_p = s_.q_c;
  s_.q_c = p_.q_max - quality;
  if (s_.probe_pending) {
    // The start point is measured: step aside by the probe; the next window's gradient is
    // then (Q(θ_c) − Q(θ_p)) / (θ_c − θ_p) between two measured points.
    s_.probe_pending = false;
    s_.gradient = 0.0;
    s_.theta_p = s_.theta_c;
    s_.theta_c = wrap180(s_.theta_c + p_.probe_start_deg);
    loop_top();
    return s_.theta_c;
  }
  // ∇Q = (Q_c − Q_p) / (θ_c − θ_p + ε); the angle difference is circular.
  const double den = angular_difference(s_.theta_c, s_.theta_p) + p_.epsilon;
  double g = den != 0.0 ? (s_.q_c - s_.q_p) / den : 0.0;
  if (!std::isfinite(g)) g = 0.0;
  s_.gradient = g;
  s_.m = p_.beta_m * s_.m + (1.0 - p_.beta_m) * g;
  s_.v = p_.beta_v * s_.v + (1.0 - p_.beta_v) * g * g;
  s_.theta_p = s_.theta_c;
  const double step = p_.eta * s_.m / (std::sqrt(s_.v) + p_.epsilon);
  if (std::isfinite(step)) s_.theta_c = wrap180(s_.theta_c - step);
  loop_top();
  return s_.theta_c;
}

void DoaOptimizer::loop_top() {
  // shift θ_hist one position; θ_hist[0] ← θ_c (here: the back is the newest).
  push_back_shift(hist_, hist_n_, s_.theta_c);
  if (s_.alg1_active) {
    const int warmup = p_.warmup_windows > 0 ? p_.warmup_windows : p_.history_length;
    s_.i_calc = std::min(s_.i_calc + 1, warmup);
    if (s_.i_calc >= warmup) {
      if (!s_.q_best_set || s_.q_c < s_.q_best) {
        s_.q_best = s_.q_c;
        s_.q_best_set = true;
        s_.theta_best = p_.best_is_measured_theta ? s_.theta_p : s_.theta_c;
        theta_of_q_best_ = s_.theta_best;
        s_.i_nocorr = 0;  // "none of the *recent* θ_corr": the count is of consecutive windows
      } else if (++s_.i_nocorr >= p_.reset_windows) {
        ++s_.resets;
        // θ_c ← θ_best. Only the literal reading (Q_best kept) can get here without a θ_best
        // since the last reset; the paper's text says it "reverts back to the θ_corr value
        // that provided" Q_best, which is used then.
        reset_to(s_.theta_best ? *s_.theta_best : theta_of_q_best_.value_or(s_.theta_c));
      }
    }
  }
  if (p_.merge) s_.theta_c = merge_theta();
}

void DoaOptimizer::reset_to(double theta) {
  s_.theta_c = theta;
  s_.theta_p = 0.0;
  std::fill(hist_.begin(), hist_.end(), 0.0);
  hist_n_ = 0;
  // The paper's listing sets θ_best ← None but keeps Q_best, so θ_best might never be set
  // again and the next reset would be undefined. The reference code forgets the best quality
  // as well: the next evaluated window becomes the best. That is the default; the literal
  // reading is kept as an option.
  s_.theta_best.reset();
  if (!p_.keep_best_quality_on_reset) s_.q_best_set = false;
  s_.q_p = 0.0;
  s_.q_c = 0.0;
  s_.i_nocorr = 0;
  s_.i_calc = 0;
  if (p_.reset_moments) {
    s_.m = 0.0;
    s_.v = 0.0;
  }
  s_.probe_pending = p_.probe_start_deg > 0.0;
}

double DoaOptimizer::merge_theta() {
  const double theta_c = s_.theta_c;
  if (est_n_ < p_.estimate_history_length) return theta_c;  // no σ_est before θ_est_hist is full
  s_.sigma_est = detrended_weighted_std(est_hist_, est_weights_, scratch_);
  if (s_.i_bored >= p_.bored_windows) {
    s_.bored = true;
    if (s_.sigma_est > p_.sigma_est_bored) {
      s_.i_bored = 0;  // excited: start using θ_est
      s_.bored = false;
      ++s_.excitements;
      s_.alg1_active = false;  // suspend Algorithm 1 (its best/reset bookkeeping)
    } else if (!s_.alg1_active) {
      // bored: restart Algorithm 1 from the current DOA
      ++s_.restarts;
      s_.alg1_active = true;
      reset_to(theta_c);
    }
    return theta_c;  // θ_corr ← θ_hist[newest]
  }
  s_.bored = false;
  if (hist_n_ < p_.history_length) return theta_c;  // σ_hist over placeholders is meaningless
  const auto hist = valid_tail(hist_, hist_n_);
  s_.sigma_hist = sample_std(hist);
  s_.w_est = merge_weight(s_.sigma_hist, s_.sigma_est);
  const double est_mean = circular_mean(valid_tail(est_hist_, est_n_));
  const double theta_corr = wrap180(theta_c + s_.w_est * angular_difference(est_mean, theta_c));
  if (s_.sigma_hist > p_.sigma_corr_bored) {
    s_.i_bored = 0;  // keep being excited
  } else {
    ++s_.i_bored;  // starting to get bored
  }
  return theta_corr;
}

}  // namespace masa::doaopt
