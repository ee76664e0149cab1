#pragma once
// One Kalman filter per tracked source: the direction as a point on the unit circle,
// (x, y) = (cos theta, sin theta), with a velocity, driven by white acceleration noise (the
// paper's "circular accelerated motion"). T is the real time between two steps.
//
//   F = [I  T·I; 0  I],  Q = sa2 · [T^4/4·I  T^3/2·I; T^3/2·I  T^2·I],  H = [I 0],  R = r·I.
// The reference's constants are sa2 = 1, r = 0.005 (tuned here on reverberant scenes to
// sa2 = 0.1, r = 0.02: reverberant DOAs scatter by several degrees); unlike the reference, P starts at
// diag(r, r, v0, v0) instead of 0 and every step uses its own elapsed time.
//
// Robust update (huber_deg > 0): a measurement whose innovation (its angle from the predicted
// direction) exceeds huber_deg counts with R scaled by |innovation| / huber_deg, the Huber
// weight. In a room a talker's DOAs scatter about the direct path with a tail towards strong
// reflections and the other talkers; the plain update follows the mean of that skewed
// scatter, the Huber one stays near its centre.
namespace masa::localization {

struct KalmanParams {
  double acceleration_var = 0.1;   // sa2, (unit circle / s^2)^2 (reference: 1.0)
  double measurement_var = 0.02;   // r, (unit circle)^2 (reference: 0.005)
  double initial_velocity_var = 0.05;
  double huber_deg = 3.0;          // 0: plain Kalman update
};

class CircularKalman {
 public:
  void init(const KalmanParams& p, double azimuth_deg, double t);
  // Predicts to time t (no-op if t <= last time), then corrects with a measured azimuth.
  void update(double azimuth_deg, double t);
  void predict_to(double t);
  double azimuth_deg() const;   // (-180, 180]
  double angular_speed_deg_s() const;
  double time() const { return t_; }

 private:
  KalmanParams p_;
  double x_[4] = {1, 0, 0, 0};
  double P_[4][4] = {};
  double t_ = 0.0;
};

}  // namespace masa::localization
