#pragma once
/// @file planar_tree_model.h
/// @brief A ContactModel whose dynamics are a PlanarRigidBodyModel tree and whose contact and
/// collision points are fixed points of its bodies: the terms of every planar legged model
/// (hopper, biped), written once.
///
/// Derived supplies `Site site(int c) const`: the body and body-frame point of contact c
/// (0 .. kNc-1) or collision point c (kNc .. kNc + num_collision_points() - 1). The templates
/// below are what ContactModelBase and the jet paths of cito_blocks.h (VisitJetModel) need.

#include <Eigen/Core>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/models/planar_rigid_body.h"

namespace footfall::cito {

template <class Derived>
class PlanarTreeModel : public ContactModelBase<Derived> {
 public:
  /// A point fixed to a body: body -1 is the floating base.
  struct Site {
    int body = -1;
    Eigen::Vector2d local{0.0, 0.0};
  };

  explicit PlanarTreeModel(PlanarRigidBodyModel tree) : rbd_(std::move(tree)) {}

  double total_mass() const override { return rbd_.total_mass(); }
  const PlanarRigidBodyModel& rigid_body_model() const { return rbd_; }

  // The terms, for any scalar type (double, AD1, AD2 and the jets of autodiff.h).
  template <class T>
  void MassMatrixT(const T* q, MatX<T>& M) const {
    rbd_.MassMatrix<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), M);
  }
  template <class T>
  void BiasT(const T* q, const T* v, VecX<T>& h) const {
    rbd_.Bias<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), Eigen::Map<const VecX<T>>(v, Derived::kNq), h);
  }
  template <class T>
  void ContactPointT(const T* q, int c, T* p) const {
    const Site s = self().site(c);
    const Eigen::Matrix<T, 2, 1> f = rbd_.PointPosition<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), s.body, s.local);
    p[0] = f[0];
    p[1] = f[1];
  }
  template <class T>
  void ContactJacobianT(const T* q, int c, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const {
    const Site s = self().site(c);
    rbd_.PointJacobian<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), s.body, s.local, J);
  }
  /// ContactPointT and ContactJacobianT in one pass over the kinematic chain.
  template <class T>
  void ContactPointAndJacobianT(const T* q, int c, T* p, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) const {
    const Site s = self().site(c);
    Eigen::Matrix<T, 2, 1> f;
    rbd_.PointJacobian<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), s.body, s.local, J, &f);
    p[0] = f[0];
    p[1] = f[1];
  }
  /// Kinetic and potential energy (J), for the variational integrator and energy reports.
  template <class T>
  T KineticEnergyT(const T* q, const T* v) const {
    return rbd_.KineticEnergy<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), Eigen::Map<const VecX<T>>(v, Derived::kNq));
  }
  template <class T>
  T PotentialEnergyT(const T* q) const {
    return rbd_.PotentialEnergy<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq));
  }
  /// L = KineticEnergyT − PotentialEnergyT at z = (q, v) (2 nq values) as a jet over z, the
  /// same numbers as with every term on that jet: the kinematics, a function of q alone, run on
  /// jets over q's nq directions and are embedded (the variational integrator's hot loop).
  template <int Order>
  auto LagrangianJet(const double* z) const {  // a Jet<2 nq, Order>
    constexpr int nq = Derived::kNq;
    using Q = Jet<nq, Order>;
    using Z = Jet<2 * nq, Order>;
    Q q[nq];
    Z v[nq];
    for (int i = 0; i < nq; ++i) {
      q[i] = Q::Variable(z[i], i);
      v[i] = Z::Variable(z[nq + i], nq + i);
    }
    return rbd_.template Lagrangian<Z, Q>(Eigen::Map<const VecX<Q>>(q, nq), Eigen::Map<const VecX<Z>>(v, nq),
                                 [](const Q& a) { return Embedded<2 * nq>(a); });
  }
  double Energy(const double* q, const double* v) const override {
    return KineticEnergyT<double>(q, v) + PotentialEnergyT<double>(q);
  }
  /// tau = M(q) a + h(q, v) in one RNEA pass.
  template <class T>
  void InverseDynamicsT(const T* q, const T* v, const T* a, VecX<T>& tau) const {
    rbd_.InverseDynamics<T>(Eigen::Map<const VecX<T>>(q, Derived::kNq), Eigen::Map<const VecX<T>>(v, Derived::kNq),
                            Eigen::Map<const VecX<T>>(a, Derived::kNq), tau);
  }

 protected:
  PlanarRigidBodyModel rbd_;

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace footfall::cito
