#pragma once
/// @file bouncing_ball.h
/// @brief A 2D ball (point mass of radius r, coordinates x, z), unactuated.
/// It is thrown: the initial velocity is a decision variable, and the
/// optimizer discovers when it lands and how it slides (Posa 2014's falling
/// bodies, 59.4). Time stepping is inelastic (no restitution, 59.2.2).

#include <map>
#include <string>

#include "footfall/cito/models/contact_model.h"

namespace footfall::cito {

/// @brief Point-mass ball with one contact: a sphere of radius r at its centre (its gap is
/// the centre's distance to the terrain minus r, so it rolls over an edge as a ball does).
class BouncingBall final : public ContactModelBase<BouncingBall> {
 public:
  struct Parameters {
    double mass = 1.0;    ///< kg
    double radius = 0.1;  ///< m
    double gravity = 9.81;
  };
  explicit BouncingBall(Parameters p) : p_(p) {}

  std::string name() const override { return "bouncing_ball"; }
  int nq() const override { return 2; }
  int nu() const override { return 0; }
  int num_contacts() const override { return 1; }
  std::vector<std::string> coordinate_names() const override { return {"x", "z"}; }
  std::vector<std::string> input_names() const override { return {}; }
  Eigen::MatrixXd InputMatrix() const override { return Eigen::MatrixXd::Zero(2, 0); }
  Eigen::VectorXd q_lower() const override { return Eigen::Vector2d(-1e3, -1e3); }
  Eigen::VectorXd q_upper() const override { return Eigen::Vector2d(1e3, 1e3); }
  Eigen::VectorXd u_lower() const override { return Eigen::VectorXd(0); }
  Eigen::VectorXd u_upper() const override { return Eigen::VectorXd(0); }
  double total_mass() const override { return p_.mass; }
  double contact_radius(int) const override { return p_.radius; }
  std::vector<Segment> Draw(const double* q) const override;
  const Parameters& parameters() const { return p_; }

  template <class T>
  void MassMatrixT(const T*, MatX<T>& M) const {
    M = MatX<T>::Zero(2, 2);
    M(0, 0) = p_.mass;
    M(1, 1) = p_.mass;
  }
  template <class T>
  void BiasT(const T*, const T*, VecX<T>& h) const {
    h = VecX<T>::Zero(2);
    h[1] = p_.mass * p_.gravity;
  }
  template <class T>
  void ContactPointT(const T* q, int, T* p) const {
    p[0] = q[0];
    p[1] = q[1];
  }
  template <class T>
  void ContactJacobianT(const T*, int, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const {
    J = Eigen::Matrix<T, 2, Eigen::Dynamic>::Zero(2, 2);
    J(0, 0) = 1.0;
    J(1, 1) = 1.0;
  }
  // A "jet model" (cito_blocks.h VisitJetModel): sizes at compile time and the fused terms.
  static constexpr int kNq = 2, kNu = 0, kNc = 1;
  template <class T>
  void ContactPointAndJacobianT(const T* q, int c, T* p, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const {
    ContactPointT(q, c, p);
    ContactJacobianT(q, c, J);
  }
  template <class T>
  void InverseDynamicsT(const T*, const T*, const T* a, VecX<T>& tau) const {
    tau.resize(2);
    tau[0] = p_.mass * a[0];
    tau[1] = p_.mass * a[1] + p_.mass * p_.gravity;
  }
  template <class T>
  T KineticEnergyT(const T*, const T* v) const {
    return 0.5 * p_.mass * (v[0] * v[0] + v[1] * v[1]);
  }
  template <class T>
  T PotentialEnergyT(const T* q) const {
    return p_.mass * p_.gravity * q[1];
  }
  double Energy(const double* q, const double* v) const override {
    return KineticEnergyT<double>(q, v) + PotentialEnergyT<double>(q);
  }

 private:
  Parameters p_;
};

}  // namespace footfall::cito
