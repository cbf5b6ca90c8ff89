#pragma once
/// @file planar_hopper.h
/// @brief Planar one-legged hopper (exercises 59.2a and 59.X): floating body
/// (x, z, pitch), a hip (revolute, leg angle) and a prismatic leg, driven by a
/// hip torque and a leg force, with one foot contact point.
///
/// q = (x, z, pitch, hip, leg) (m, m, rad, rad, m); u = (hip torque N m, leg force N).
/// The foot is at base + R(pitch + hip) (0, -leg): standing upright, z = leg.

#include <map>
#include <string>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/models/planar_rigid_body.h"

namespace footfall::cito {

/// @brief One-legged hopper on the planar rigid-body module.
class PlanarHopper final : public ContactModelBase<PlanarHopper> {
 public:
  struct Parameters {
    double body_mass = 10.0;      ///< kg
    double body_inertia = 0.4;    ///< kg m^2 about the body COM
    double thigh_mass = 1.0;      ///< kg, rotates with the hip
    double thigh_com = 0.15;      ///< m below the hip
    double thigh_inertia = 0.02;  ///< kg m^2
    double foot_mass = 0.5;       ///< kg, slides with the leg
    double foot_inertia = 0.002;  ///< kg m^2
    double leg_min = 0.35, leg_max = 0.75;   ///< m
    double hip_min = -1.2, hip_max = 1.2;    ///< rad
    double pitch_min = -1.0, pitch_max = 1.0;  ///< rad (no somersaults)
    double hip_torque_max = 60.0;  ///< N m
    double leg_force_max = 600.0;  ///< N
    double gravity = 9.81;
  };
  /// Compile-time sizes: the jets of the fast derivative paths (cito_blocks.h) need them.
  static constexpr int kNq = 5, kNu = 2, kNc = 1;

  explicit PlanarHopper(Parameters p);

  std::string name() const override { return "planar_hopper"; }
  int nq() const override { return kNq; }
  int nu() const override { return kNu; }
  int num_contacts() const override { return kNc; }
  std::vector<std::string> coordinate_names() const override { return {"x", "z", "pitch", "hip", "leg"}; }
  std::vector<std::string> input_names() const override { return {"hip_torque", "leg_force"}; }
  Eigen::MatrixXd InputMatrix() const override;
  Eigen::VectorXd q_lower() const override;
  Eigen::VectorXd q_upper() const override;
  Eigen::VectorXd u_lower() const override;
  Eigen::VectorXd u_upper() const override;
  double total_mass() const override { return rbd_.total_mass(); }
  std::vector<Segment> Draw(const double* q) const override;
  const Parameters& parameters() const { return p_; }
  const PlanarRigidBodyModel& rigid_body_model() const { return rbd_; }

  // The terms, for any scalar type (double, AD1, AD2 and the jets of autodiff.h).
  template <class T>
  void MassMatrixT(const T* q, MatX<T>& M) const {
    rbd_.MassMatrix<T>(Eigen::Map<const VecX<T>>(q, kNq), M);
  }
  template <class T>
  void BiasT(const T* q, const T* v, VecX<T>& h) const {
    rbd_.Bias<T>(Eigen::Map<const VecX<T>>(q, kNq), Eigen::Map<const VecX<T>>(v, kNq), h);
  }
  /// Point 0 is the foot (the contact); 1..kNcol are collision points (num_collision_points).
  template <class T>
  void ContactPointT(const T* q, int c, T* p) const {
    const Eigen::Matrix<T, 2, 1> f = rbd_.PointPosition<T>(Eigen::Map<const VecX<T>>(q, kNq), body_of(c), local(c));
    p[0] = f[0];
    p[1] = f[1];
  }
  template <class T>
  void ContactJacobianT(const T* q, int c, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const {
    rbd_.PointJacobian<T>(Eigen::Map<const VecX<T>>(q, kNq), body_of(c), local(c), J);
  }
  // Beyond ContactModelBase, for the structured derivatives of cito_blocks.h.
  /// ContactPointT and ContactJacobianT in one pass over the kinematic chain.
  template <class T>
  void ContactPointAndJacobianT(const T* q, int c, T* p, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const {
    Eigen::Matrix<T, 2, 1> f;
    rbd_.PointJacobian<T>(Eigen::Map<const VecX<T>>(q, kNq), body_of(c), local(c), J, &f);
    p[0] = f[0];
    p[1] = f[1];
  }
  /// Collision points: two on the leg above the foot (always below the hip, leg >= leg_min),
  /// the hip, and the body's two bottom corners.
  static constexpr int kNcol = 5;
  int num_collision_points() const override { return kNcol; }
  std::vector<Segment> CollisionSegments(const double* q) const override;
  /// Half extents of the body box (m), as drawn and collision-checked.
  static constexpr double kBodyHalfWidth = 0.18, kBodyHalfHeight = 0.07;
  /// Kinetic and potential energy (J), for the variational integrator and energy reports.
  template <class T>
  T KineticEnergyT(const T* q, const T* v) const {
    return rbd_.KineticEnergy<T>(Eigen::Map<const VecX<T>>(q, kNq), Eigen::Map<const VecX<T>>(v, kNq));
  }
  template <class T>
  T PotentialEnergyT(const T* q) const {
    return rbd_.PotentialEnergy<T>(Eigen::Map<const VecX<T>>(q, kNq));
  }
  double Energy(const double* q, const double* v) const override {
    return KineticEnergyT<double>(q, v) + PotentialEnergyT<double>(q);
  }
  /// tau = M(q) a + h(q, v) in one RNEA pass.
  template <class T>
  void InverseDynamicsT(const T* q, const T* v, const T* a, VecX<T>& tau) const {
    rbd_.InverseDynamics<T>(Eigen::Map<const VecX<T>>(q, kNq), Eigen::Map<const VecX<T>>(v, kNq),
                            Eigen::Map<const VecX<T>>(a, kNq), tau);
  }

 private:
  Parameters p_;
  PlanarRigidBodyModel rbd_;
  int thigh_ = -1, foot_ = -1;
  // Body and body-frame point of contact / collision point c.
  int body_of(int c) const { return c <= 2 ? foot_ : -1; }
  Eigen::Vector2d local(int c) const {
    switch (c) {
      case 0: return {0.0, 0.0};
      case 1: return {0.0, 0.4 * p_.leg_min};
      case 2: return {0.0, 0.8 * p_.leg_min};
      case 3: return {0.0, 0.0};
      case 4: return {-kBodyHalfWidth, -kBodyHalfHeight};
      default: return {kBodyHalfWidth, -kBodyHalfHeight};
    }
  }
};

}  // namespace footfall::cito
