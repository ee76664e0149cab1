#include "masa/localization/doa_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "masa/core/angles.hpp"

namespace masa::localization {

void DoaTracker::configure(const TrackerParams& params) {
  if (params.max_sources < 1 || params.history_length < 1 || params.min_cluster_size < 1) {
    throw std::invalid_argument("max_sources, history_length and min_cluster_size must be positive");
  }
  params_ = params;
  cos_radius_ = std::cos(deg_to_rad(params.cluster_radius_deg));
  const auto h = static_cast<size_t>(params.history_length);
  angle_.assign(h, 0.0);
  ux_.assign(h, 0.0);
  uy_.assign(h, 0.0);
  time_.assign(h, 0.0);
  label_.assign(h, -1);
  // Room for the clusters plus as many held tracks again (at least 4).
  const size_t slots = static_cast<size_t>(params.max_sources + std::max(4, params.max_sources));
  slots_.assign(slots, TrackSlot{});
  active_.assign(slots, ActiveView{});
  sx_.assign(slots, 0.0);
  sy_.assign(slots, 0.0);
  n_.assign(slots, 0);
  reset();
}

void DoaTracker::reset() {
  head_ = 0;
  count_ = 0;
  for (auto& s : slots_) s = TrackSlot{};
  next_id_ = 1;
}

int DoaTracker::active_count() const {
  int n = 0;
  for (const auto& s : slots_) n += s.state == TrackSlot::State::Active;
  return n;
}

void DoaTracker::expire_history(double t) {
  while (count_ > 0 && t - time_[head_] > params_.history_max_age_s) {
    head_ = (head_ + 1) % static_cast<size_t>(params_.history_length);
    --count_;
  }
}

void DoaTracker::add(double azimuth_deg, double t) {
  expire_history(t);
  if (count_ == params_.history_length) {  // full: the oldest entry leaves
    head_ = (head_ + 1) % static_cast<size_t>(params_.history_length);
    --count_;
  }
  const size_t i = index(count_);
  const double a = deg_to_rad(azimuth_deg);
  angle_[i] = wrap180(azimuth_deg);
  ux_[i] = std::cos(a);
  uy_[i] = std::sin(a);
  time_[i] = t;
  label_[i] = -1;
  ++count_;
  cluster(t);
  // The newest DOA drives the Kalman filter of the cluster it joined.
  const int owner = label_[i];
  if (owner >= 0) slots_[static_cast<size_t>(owner)].filter.update(angle_[i], t);
  advance(t);
}

void DoaTracker::advance(double t) {
  const int before = count_;
  expire_history(t);
  bool stale = false;
  for (const auto& s : slots_) stale |= s.state == TrackSlot::State::Active && t - s.newest_s > params_.max_silence_s;
  if (count_ != before || stale) cluster(t);
  for (auto& s : slots_) {
    if (s.state == TrackSlot::State::Held && t - s.held_since_s > params_.hold_time_s) s.state = TrackSlot::State::Free;
  }
}

bool DoaTracker::assign() {
  // Unit vectors of every active cluster's centroid and filter azimuth, once per pass.
  int na = 0;
  for (size_t s = 0; s < slots_.size(); ++s) {
    if (slots_[s].state != TrackSlot::State::Active) continue;
    const double c = deg_to_rad(slots_[s].centroid_deg);
    const double f = deg_to_rad(slots_[s].azimuth_deg());
    active_[static_cast<size_t>(na)] = {static_cast<int>(s), std::cos(c), std::sin(c), std::cos(f), std::sin(f)};
    ++na;
  }
  bool changed = false;
  for (int k = 0; k < count_; ++k) {
    const size_t i = index(k);
    int best = -1;
    double best_dot = cos_radius_;
    for (int a = 0; a < na; ++a) {
      const auto& v = active_[static_cast<size_t>(a)];
      const int s = v.slot;
      const double dot = std::max(ux_[i] * v.cx + uy_[i] * v.cy, ux_[i] * v.fx + uy_[i] * v.fy);
      if (dot >= best_dot) {
        best_dot = dot;
        best = s;
      }
    }
    if (label_[i] != best) changed = true;
    label_[i] = best;
  }
  return changed;
}

void DoaTracker::update_centroids() {
  std::fill(sx_.begin(), sx_.end(), 0.0);
  std::fill(sy_.begin(), sy_.end(), 0.0);
  std::fill(n_.begin(), n_.end(), 0);
  for (auto& s : slots_) s.newest_s = -1e300;
  for (int k = 0; k < count_; ++k) {
    const size_t i = index(k);
    if (label_[i] < 0) continue;
    const auto s = static_cast<size_t>(label_[i]);
    sx_[s] += ux_[i];
    sy_[s] += uy_[i];
    ++n_[s];
    slots_[s].newest_s = std::max(slots_[s].newest_s, time_[i]);
  }
  for (size_t s = 0; s < slots_.size(); ++s) {
    if (slots_[s].state != TrackSlot::State::Active) continue;
    slots_[s].size = n_[s];
    if (n_[s] > 0) slots_[s].centroid_deg = wrap180(rad_to_deg(std::atan2(sy_[s], sx_[s])));
  }
}

void DoaTracker::make_active(int slot, double centroid_deg, double t) {
  auto& s = slots_[static_cast<size_t>(slot)];
  if (s.state == TrackSlot::State::Free) {
    s.id = next_id_++;
    s.born_s = t;
  }
  s.state = TrackSlot::State::Active;
  s.centroid_deg = centroid_deg;
  s.size = 0;
  // A revived track restarts its filter where the source now is, without old velocity.
  s.filter.init(params_.kalman, centroid_deg, t);
}

void DoaTracker::hold(int slot, double t) {
  auto& s = slots_[static_cast<size_t>(slot)];
  s.state = TrackSlot::State::Held;
  s.held_since_s = t;
  s.size = 0;
}

bool DoaTracker::seed(double t) {
  if (active_count() >= params_.max_sources) return false;
  // The densest group of outliers: the outlier with most outliers within the radius.
  int best = -1, best_n = 0;
  for (int k = 0; k < count_; ++k) {
    const size_t i = index(k);
    if (label_[i] >= 0 || t - time_[i] > params_.max_silence_s) continue;  // seeds are recent
    int n = 0;
    for (int m = 0; m < count_; ++m) {
      const size_t j = index(m);
      if (label_[j] < 0 && ux_[i] * ux_[j] + uy_[i] * uy_[j] >= cos_radius_) ++n;
    }
    if (n > best_n) {
      best_n = n;
      best = static_cast<int>(i);
    }
  }
  if (best < 0 || best_n < params_.min_cluster_size) return false;
  double sx = 0.0, sy = 0.0;
  for (int m = 0; m < count_; ++m) {
    const size_t j = index(m);
    if (label_[j] < 0 && ux_[best] * ux_[j] + uy_[best] * uy_[j] >= cos_radius_) {
      sx += ux_[j];
      sy += uy_[j];
    }
  }
  const double centroid = wrap180(rad_to_deg(std::atan2(sy, sx)));
  // A held track close by takes the cluster (same id); else a free slot; else the oldest held.
  int slot = -1;
  double nearest = params_.cluster_radius_deg;
  for (size_t s = 0; s < slots_.size(); ++s) {
    if (slots_[s].state != TrackSlot::State::Held) continue;
    const double d = angular_distance(slots_[s].azimuth_deg(), centroid);
    if (d <= nearest) {
      nearest = d;
      slot = static_cast<int>(s);
    }
  }
  if (slot < 0) {
    for (size_t s = 0; s < slots_.size() && slot < 0; ++s)
      if (slots_[s].state == TrackSlot::State::Free) slot = static_cast<int>(s);
  }
  if (slot < 0) {
    double oldest = 1e300;
    for (size_t s = 0; s < slots_.size(); ++s) {
      if (slots_[s].state == TrackSlot::State::Held && slots_[s].held_since_s < oldest) {
        oldest = slots_[s].held_since_s;
        slot = static_cast<int>(s);
      }
    }
    if (slot >= 0) slots_[static_cast<size_t>(slot)].state = TrackSlot::State::Free;  // its id is gone
  }
  if (slot < 0) return false;
  make_active(slot, centroid, t);
  return true;
}

void DoaTracker::cluster(double t) {
  for (int round = 0; round < 2 * params_.max_sources + 4; ++round) {
    // k-means to convergence from the current centroids.
    for (int it = 0; it < 50; ++it) {
      const bool changed = assign();
      update_centroids();
      if (!changed && it > 0) break;
    }
    bool structure_changed = false;
    // Clusters too small to be a source dissolve.
    for (size_t s = 0; s < slots_.size(); ++s) {
      if (slots_[s].state == TrackSlot::State::Active &&
          (slots_[s].size < params_.min_cluster_size || t - slots_[s].newest_s > params_.max_silence_s)) {
        hold(static_cast<int>(s), t);
        structure_changed = true;
      }
    }
    // Clusters that converged onto one source merge; the older track survives.
    for (size_t a = 0; a < slots_.size(); ++a) {
      if (slots_[a].state != TrackSlot::State::Active) continue;
      for (size_t b = a + 1; b < slots_.size(); ++b) {
        if (slots_[b].state != TrackSlot::State::Active) continue;
        if (angular_distance(slots_[a].centroid_deg, slots_[b].centroid_deg) < params_.merge_distance_deg) {
          const bool a_older = slots_[a].born_s < slots_[b].born_s ||
                               (slots_[a].born_s == slots_[b].born_s && slots_[a].id < slots_[b].id);
          hold(static_cast<int>(a_older ? b : a), t);
          structure_changed = true;
          if (!a_older) break;
        }
      }
    }
    if (structure_changed) {
      assign();
      update_centroids();
    }
    if (seed(t)) structure_changed = true;
    if (!structure_changed) break;
  }
  assign();
  update_centroids();
}

}  // namespace masa::localization
