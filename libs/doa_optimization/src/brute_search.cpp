#include "masa/doa_optimization/brute_search.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "masa/core/angles.hpp"
#include "history.hpp"
#include "masa/doa_optimization/merge_statistics.hpp"

namespace masa::doaopt {

void BruteSearch::configure(const BruteSearchParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(p.range_initial_deg) || p.range_initial_deg > 90.0)
    throw std::invalid_argument("range_initial: must be in (0, 90] degrees");
  if (!positive(p.range_final_deg) || p.range_final_deg > p.range_initial_deg)
    throw std::invalid_argument("range_final: must be in (0, range_initial] degrees");
  if (p.steps < 1 || p.steps > 31) throw std::invalid_argument("steps: must be 1 to 31");
  if (p.max_iterations < 0) throw std::invalid_argument("max_iterations: must not be negative");
  if (p.history_length < 2 || p.history_length > 100) throw std::invalid_argument("history_length: must be 2 to 100");
  if (!positive(p.answer_timeout_s)) throw std::invalid_argument("answer_timeout: must be positive");
  if (p.initial_doa && !std::isfinite(*p.initial_doa)) throw std::invalid_argument("initial_doa: must be finite");
  p_ = p;
  if (p_.steps % 2 == 0) ++p_.steps;  // the reference's rule: the centre is always a candidate
  const size_t h = static_cast<size_t>(p_.history_length);
  est_hist_.assign(h, 0.0);
  brute_hist_.assign(h, 0.0);
  weights_.assign(h, 0.0);
  scratch_.assign(h, 0.0);
  reset();
}

void BruteSearch::reset() {
  current_.reset();
  if (p_.initial_doa) current_ = wrap180(*p_.initial_doa);
  brute_ = current_.value_or(0.0);
  iteration_ = 0;
  awaited_ = 0;
  asked_at_ = 0.0;
  est_n_ = brute_n_ = 0;
  counters_ = {};
}

double BruteSearch::range_deg() const {
  if (p_.max_iterations <= 1 || p_.range_final_deg == p_.range_initial_deg) return p_.range_initial_deg;
  const double f = static_cast<double>(iteration_ % p_.max_iterations) / static_cast<double>(p_.max_iterations - 1);
  return p_.range_initial_deg * std::pow(p_.range_final_deg / p_.range_initial_deg, f);
}

std::optional<double> BruteSearch::on_estimates(std::span<const float> doas, std::span<const float> confs) {
  const IntakeResult r = current_ ? pick_tracking_estimate(doas, confs, *current_, p_.intake) : pick_first_estimate(doas, confs, p_.intake);
  counters_.non_finite += static_cast<uint64_t>(r.non_finite);
  if (!r.theta) {
    ++counters_.estimates_rejected;
    return std::nullopt;
  }
  detail::push_back_shift(est_hist_, est_n_, *r.theta);
  if (current_) return std::nullopt;
  current_ = *r.theta;
  brute_ = *r.theta;
  return current_;
}

std::optional<BruteRequestOut> BruteSearch::next_request(double now_s) {
  if (!current_) return std::nullopt;
  if (awaited_ != 0) {
    if (now_s - asked_at_ < p_.answer_timeout_s) return std::nullopt;
    ++counters_.timeouts;
  }
  BruteRequestOut r;
  r.id = next_id_++;
  if (next_id_ == 0) next_id_ = 1;  // 0 means "none awaited"
  r.theta_deg = *current_;
  r.range_deg = p_.steps == 1 ? 0.0 : range_deg();
  r.steps = p_.steps;
  awaited_ = r.id;
  asked_at_ = now_s;
  ++counters_.requests;
  return r;
}

double BruteSearch::merged(double brute) {
  if (!p_.merge || est_n_ < 2 || brute_n_ < 2) return brute;
  const auto est = detail::valid_tail(est_hist_, est_n_), hist = detail::valid_tail(brute_hist_, brute_n_);
  // (merge_statistics.hpp unwraps each history around its first entry itself.)
  sigmoid_weights({weights_.data(), est.size()});
  const double sigma_est = detrended_weighted_std(est, {weights_.data(), est.size()}, {scratch_.data(), est.size()});
  const double w_est = merge_weight(sample_std(hist), sigma_est);
  const double mean_est = circular_mean(est);
  return wrap180(mean_est + (1.0 - w_est) * angular_difference(brute, mean_est));
}

std::optional<double> BruteSearch::on_answer(uint32_t id, std::span<const float> thetas, std::span<const float> quality) {
  if (id == 0 || id != awaited_) {
    ++counters_.stale_answers;
    return std::nullopt;
  }
  awaited_ = 0;
  ++counters_.answers;
  const size_t n = std::min(thetas.size(), quality.size());
  int best = -1;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(thetas[i]) || !std::isfinite(quality[i])) {
      ++counters_.non_finite;
      continue;
    }
    if (best < 0 || quality[i] > quality[static_cast<size_t>(best)]) best = static_cast<int>(i);
  }
  if (best < 0) {
    ++counters_.empty_answers;
    return std::nullopt;
  }
  brute_ = wrap180(thetas[static_cast<size_t>(best)]);
  detail::push_back_shift(brute_hist_, brute_n_, brute_);
  ++iteration_;
  current_ = merged(brute_);
  return current_;
}

}  // namespace masa::doaopt
