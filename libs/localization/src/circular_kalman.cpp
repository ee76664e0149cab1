#include "masa/localization/circular_kalman.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "masa/core/angles.hpp"

namespace masa::localization {

namespace {
using M4 = Eigen::Matrix4d;
using V4 = Eigen::Vector4d;
}  // namespace

void CircularKalman::init(const KalmanParams& p, double azimuth_deg, double t) {
  p_ = p;
  const double a = deg_to_rad(azimuth_deg);
  x_[0] = std::cos(a);
  x_[1] = std::sin(a);
  x_[2] = x_[3] = 0.0;
  for (auto& row : P_)
    for (double& v : row) v = 0.0;
  P_[0][0] = P_[1][1] = p.measurement_var;
  P_[2][2] = P_[3][3] = p.initial_velocity_var;
  t_ = t;
}

void CircularKalman::predict_to(double t) {
  const double T = t - t_;
  if (!(T > 0.0)) return;
  Eigen::Map<V4> x(x_);
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> P(&P_[0][0]);
  M4 F = M4::Identity();
  F(0, 2) = F(1, 3) = T;
  const double q = p_.acceleration_var;
  M4 Q = M4::Zero();
  Q(0, 0) = Q(1, 1) = q * T * T * T * T / 4.0;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q * T * T * T / 2.0;
  Q(2, 2) = Q(3, 3) = q * T * T;
  x = F * x;
  const M4 Pn = F * P * F.transpose() + Q;
  P = Pn;
  t_ = t;
}

void CircularKalman::update(double azimuth_deg, double t) {
  predict_to(t);
  Eigen::Map<V4> x(x_);
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> P(&P_[0][0]);
  const double a = deg_to_rad(azimuth_deg);
  const Eigen::Vector2d y(std::cos(a) - x(0), std::sin(a) - x(1));
  double r = p_.measurement_var;
  if (p_.huber_deg > 0.0) {
    const double nu = std::abs(angular_difference(azimuth_deg, rad_to_deg(std::atan2(x(1), x(0)))));
    if (nu > p_.huber_deg) r *= nu / p_.huber_deg;
  }
  const Eigen::Matrix2d S = P.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 4, 2> K = P.leftCols<2>() * S.inverse();
  x += K * y;
  const M4 Pn = (M4::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity()) * P;
  P = Pn;
}

double CircularKalman::azimuth_deg() const { return wrap180(rad_to_deg(std::atan2(x_[1], x_[0]))); }

double CircularKalman::angular_speed_deg_s() const {
  const double r2 = x_[0] * x_[0] + x_[1] * x_[1];
  if (r2 < 1e-12) return 0.0;
  return rad_to_deg((x_[0] * x_[3] - x_[1] * x_[2]) / r2);
}

}  // namespace masa::localization
