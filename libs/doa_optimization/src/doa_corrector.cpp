#include "masa/doa_optimization/doa_corrector.hpp"

#include <cmath>
#include <stdexcept>

namespace masa::doaopt {

std::string CorrectorParams::validate() const {
  if (auto e = optimizer.validate(); !e.empty()) return e;
  if (!(std::isfinite(window_s) && window_s > 0.0)) return "window_s (t_h) must be a positive number of seconds";
  if (initial_doa && !(std::isfinite(*initial_doa) && std::abs(*initial_doa) <= 180.0)) {
    return "initial_doa must be in [-180, 180] degrees";
  }
  if (waiting_doa && !(std::isfinite(*waiting_doa) && std::abs(*waiting_doa) <= 180.0)) {
    return "waiting_doa must be in [-180, 180] degrees";
  }
  if (!(intake.first_max_abs_deg > 0.0)) return "intake.first_max_abs_deg must be positive";
  if (!(intake.max_jump_deg > 0.0)) return "intake.max_jump_deg must be positive";
  if (!std::isfinite(intake.min_confidence)) return "intake.min_confidence must be finite";
  return {};
}

void DoaCorrector::configure(const CorrectorParams& p) {
  if (auto e = p.validate(); !e.empty()) throw std::invalid_argument("doa corrector: " + e);
  p_ = p;
  opt_.configure(p.optimizer);
  reset();
}

std::optional<double> DoaCorrector::reset(double now_s) {
  opt_.reset();
  c_ = CorrectorCounters{};
  last_window_s_ = now_s;
  reset_s_ = started_s_ = now_s;
  published_since_tick_ = false;
  if (!p_.initial_doa) return p_.waiting_doa;
  opt_.start(*p_.initial_doa);
  return published();
}

double DoaCorrector::published() {
  published_since_tick_ = true;
  return opt_.theta();
}

std::optional<double> DoaCorrector::on_estimates(std::span<const float> doas, std::span<const float> confs, double now_s) {
  const bool first = !opt_.started();
  const IntakeResult r = first ? pick_first_estimate(doas, confs, p_.intake)
                               : pick_tracking_estimate(doas, confs, opt_.theta(), p_.intake);
  c_.estimates_non_finite += static_cast<uint64_t>(r.non_finite);
  if (!r.theta) {
    ++c_.estimates_rejected;
    return std::nullopt;
  }
  ++c_.estimates_accepted;
  opt_.add_estimate(*r.theta);
  if (!first) return std::nullopt;
  opt_.start(*r.theta);
  last_window_s_ = started_s_ = now_s;
  return published();
}

std::optional<double> DoaCorrector::on_quality(double quality, double now_s) {
  if (!std::isfinite(quality)) {
    ++c_.quality_non_finite;
    return std::nullopt;
  }
  if (!opt_.started()) {
    ++c_.quality_before_doa;
    return std::nullopt;
  }
  if (now_s - last_window_s_ < 0.5 * p_.window_s) {
    ++c_.quality_early;
    return std::nullopt;
  }
  ++c_.windows;
  last_window_s_ = now_s;
  opt_.update(quality);
  return published();
}

std::optional<double> DoaCorrector::tick(double /*now_s: the decision needs no clock*/) {
  // Republish unless θ_corr went out since the previous tick (timers fire on block
  // boundaries, so comparing elapsed times with t_h would skip every other tick).
  if (!opt_.started()) {
    if (p_.waiting_doa) ++c_.waiting;
    return p_.waiting_doa;
  }
  if (published_since_tick_) {
    published_since_tick_ = false;
    return std::nullopt;
  }
  ++c_.republished;
  return opt_.theta();
}

}  // namespace masa::doaopt
