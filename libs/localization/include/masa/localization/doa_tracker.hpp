#pragma once
// From coherent DOAs to tracks: a history of recent DOAs, circular k-means on it, one Kalman
// filter per cluster, persistent track ids.
//
//  * History: the last `history_length` coherent DOAs, none older than `history_max_age_s`.
//  * Circular k-means (angles as unit vectors, centroid = circular mean), iterated to
//    convergence, started from the previous centroids so clusters keep their identity. Up to
//    `max_sources` clusters. A DOA farther than `cluster_radius_deg` from every centroid belongs
//    to none (an outlier). A cluster is seeded where at least `min_cluster_size` outliers lie
//    within the radius of one another (densest first); a cluster that falls below that size
//    dissolves; two clusters closer than `merge_distance_deg` merge (the older survives). So
//    the number of clusters follows the number of sources, at most max_sources. A DOA also
//    belongs to a cluster when it is within the radius of the cluster's Kalman azimuth (the
//    head of a moving source, ahead of the centroid of its trail). A cluster whose newest
//    member is older than `max_silence_s` dissolves, and none is seeded from such old DOAs,
//    so the trail a moving source leaves in the history never becomes a ghost track.
//  * Each cluster owns a track: a CircularKalman fed the newest DOA each time one joins the
//    cluster (real elapsed time). The track's azimuth is the filter's, its confidence the
//    cluster size (number of history entries).
//  * A track whose cluster dissolves is held, unpublished, for `hold_time_s`; a cluster that
//    appears within `cluster_radius_deg` of a held track takes over its id. So ids survive
//    pauses of a few seconds.
// configure() allocates; add(), advance() and everything else do not.
#include <cstdint>
#include <span>
#include <vector>

#include "masa/localization/circular_kalman.hpp"

namespace masa::localization {

struct TrackerParams {
  int max_sources = 3;
  int history_length = 200;
  double history_max_age_s = 4.0;
  int min_cluster_size = 5;
  double cluster_radius_deg = 20.0;
  double merge_distance_deg = 10.0;
  double hold_time_s = 3.0;
  double max_silence_s = 2.0;  // a cluster whose newest member is older than this dissolves
  KalmanParams kalman;
};

struct TrackSlot {
  enum class State : uint8_t { Free, Active, Held };
  State state = State::Free;
  uint32_t id = 0;
  double centroid_deg = 0.0;  // k-means centroid (circular mean of its members)
  int size = 0;               // members in the history = confidence
  double newest_s = 0.0;      // time of its newest member
  double born_s = 0.0;
  double held_since_s = 0.0;
  CircularKalman filter;
  double azimuth_deg() const { return filter.azimuth_deg(); }
};

class DoaTracker {
 public:
  void configure(const TrackerParams& params);
  void reset();
  // A coherent DOA measured at time t (seconds; non-decreasing).
  void add(double azimuth_deg, double t);
  // Time passes: old history entries leave, held tracks expire.
  void advance(double t);

  std::span<const TrackSlot> slots() const { return slots_; }
  int active_count() const;
  int history_size() const { return count_; }
  const TrackerParams& params() const { return params_; }

 private:
  void expire_history(double t);
  void cluster(double t);
  bool assign();  // one k-means assignment; true when a label changed
  void update_centroids();
  bool seed(double t);
  void make_active(int slot, double centroid_deg, double t);
  void hold(int slot, double t);
  size_t index(int k) const { return (head_ + static_cast<size_t>(k)) % static_cast<size_t>(params_.history_length); }

  TrackerParams params_;
  double cos_radius_ = 0.0;
  // History ring: k = 0 is the oldest entry.
  std::vector<double> angle_, ux_, uy_, time_;
  std::vector<int> label_;
  size_t head_ = 0;
  int count_ = 0;
  std::vector<TrackSlot> slots_;
  struct ActiveView {
    int slot = 0;
    double cx = 0, cy = 0, fx = 0, fy = 0;  // centroid and filter azimuth as unit vectors
  };
  std::vector<ActiveView> active_;  // scratch of assign()
  std::vector<double> sx_, sy_;  // per slot, k-means sums
  std::vector<int> n_;
  uint32_t next_id_ = 1;
};

}  // namespace masa::localization
