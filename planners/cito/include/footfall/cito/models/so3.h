#pragma once
/// @file so3.h
/// @brief Rotations on SO(3) through the exponential map (59.5: orientation is a Lie group;
/// adding to quaternions or Euler angles leaves the group or meets gimbal lock).
///
/// A rotation is stored as its rotation vector theta (axis times angle, |theta| < pi for the
/// motions planned here), R = Exp(theta); an angular velocity omega (body frame) moves it by
/// R_{k+1} = R_k Exp(h omega_{k+1}), the group's own integrator (Iserles et al., "Lie-group
/// methods", Acta Numerica 2000), exact for a constant omega.
///
/// Templates over the scalar T (double, AD1, AD2, jets). Exp is written in s = |theta|^2, with a
/// series below s = 1e-2, so that it and its first and second derivatives are smooth at
/// theta = 0, where |theta| itself is not differentiable.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross
#include <algorithm>
#include <cmath>

namespace footfall::cito::so3 {

template <class T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <class T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

/// hat(w) v = w x v.
template <class T>
Mat3<T> Hat(const Vec3<T>& w) {
  const T z = T(0.0) * w[0];
  Mat3<T> K;
  K << z, -w[2], w[1], w[2], z, -w[0], -w[1], w[0], z;
  return K;
}

/// The inverse of Hat on the skew-symmetric part: vee((M - M^T) / 2).
template <class T>
Vec3<T> VeeSkew(const Mat3<T>& M) {
  return Vec3<T>(0.5 * (M(2, 1) - M(1, 2)), 0.5 * (M(0, 2) - M(2, 0)), 0.5 * (M(1, 0) - M(0, 1)));
}

/// Rodrigues' coefficients a = sin|theta| / |theta|, b = (1 - cos|theta|) / |theta|^2 as
/// functions of s = |theta|^2 (Taylor series to s^3 below 1e-2: error < 1e-14).
template <class T>
void ExpCoefficients(const T& s, T& a, T& b) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (s < 1e-2) {
    a = 1.0 - s * (1.0 / 6.0 - s * (1.0 / 120.0 - s * (1.0 / 5040.0)));
    b = 0.5 - s * (1.0 / 24.0 - s * (1.0 / 720.0 - s * (1.0 / 40320.0)));
    return;
  }
  const T angle = sqrt(s);
  a = sin(angle) / angle;
  b = (1.0 - cos(angle)) / s;
}

/// Exp(theta) = I + a hat(theta) + b hat(theta)^2 (Rodrigues).
template <class T>
Mat3<T> Exp(const Vec3<T>& theta) {
  T a, b;
  ExpCoefficients(theta.squaredNorm(), a, b);
  const Mat3<T> K = Hat(theta);
  Mat3<T> R = a * K + b * (K * K);
  for (int i = 0; i < 3; ++i) R(i, i) += 1.0;
  return R;
}

/// Log(R) for doubles: the rotation vector with |theta| <= pi (the inverse of Exp there).
inline Eigen::Vector3d Log(const Eigen::Matrix3d& R) {
  const double c = std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0);
  const double angle = std::acos(c);
  const Eigen::Vector3d w = VeeSkew<double>(R);  // sin(angle) * axis
  if (angle < 1e-6) return w;                    // sin(angle) = angle to 1e-13
  if (M_PI - angle > 1e-6) return angle / std::sin(angle) * w;
  // Near pi the skew part vanishes: the axis is the column of R + I of largest norm.
  const Eigen::Matrix3d S = R + Eigen::Matrix3d::Identity();
  int j = 0;
  S.colwise().norm().maxCoeff(&j);
  return angle * S.col(j).normalized();
}

/// The residual of one exponential-map step, zero exactly when R(theta1) = R(theta0) Exp(h w)
/// (for rotation errors below pi): VeeSkew(R0^T R1 Exp(-h w)), whose derivative at the solution
/// is the rotation error itself, so the rows are as well conditioned as theta.
template <class T>
Vec3<T> ExpMapStepResidual(const Vec3<T>& theta0, const Vec3<T>& theta1, const Vec3<T>& omega, double h) {
  const Mat3<T> E = Exp(theta0).transpose() * Exp(theta1) * Exp<T>(Vec3<T>(omega * T(-h)));
  return VeeSkew(E);
}

}  // namespace footfall::cito::so3
