/// @file planar_rigid_body_test.cc
/// @brief Tests of the planar rigid-body dynamics (planar_rigid_body.h): CRBA vs kinetic
/// energy, RNEA vs the Lagrangian form, energy conservation, Jacobians and autodiff.

#include "footfall/cito/models/planar_rigid_body.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "footfall/cito/nlp/autodiff.h"

namespace footfall::cito {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::VectorXd;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------
// Models

/// Hopper: base + revolute thigh + prismatic shank along the thigh's -z axis.
PlanarRigidBodyModel MakeHopper() {
  PlanarRigidBodyModel model(10.0, Vector2d(0, 0), 0.4);
  PlanarBody thigh;
  thigh.name = "thigh";
  thigh.parent = -1;
  thigh.joint = PlanarJoint::kRevolute;
  thigh.joint_origin = Vector2d(0, 0);
  thigh.mass = 1.0;
  thigh.com = Vector2d(0, -0.2);
  thigh.inertia = 0.02;
  const int i_thigh = model.AddBody(thigh);
  PlanarBody shank;
  shank.name = "shank";
  shank.parent = i_thigh;
  shank.joint = PlanarJoint::kPrismatic;
  shank.prismatic_axis = Vector2d(0, -1);
  shank.mass = 0.5;
  shank.com = Vector2d(0, 0);
  shank.inertia = 0.005;
  model.AddBody(shank);
  return model;
}

PlanarBody Revolute(const std::string& name, int parent, Vector2d origin, double mass,
                    Vector2d com, double inertia) {
  PlanarBody b;
  b.name = name;
  b.parent = parent;
  b.joint = PlanarJoint::kRevolute;
  b.joint_origin = origin;
  b.mass = mass;
  b.com = com;
  b.inertia = inertia;
  return b;
}

/// Floating base + 3-link serial chain of revolute joints, all COMs off-axis.
PlanarRigidBodyModel MakeChain3() {
  PlanarRigidBodyModel model(2.0, Vector2d(0.05, -0.02), 0.1);
  const int l1 = model.AddBody(
      Revolute("link1", -1, Vector2d(0.1, 0.0), 1.0, Vector2d(0.02, -0.15), 0.01));
  const int l2 = model.AddBody(
      Revolute("link2", l1, Vector2d(0.0, -0.3), 0.7, Vector2d(-0.01, -0.12), 0.008));
  model.AddBody(Revolute("link3", l2, Vector2d(0.01, -0.25), 0.3, Vector2d(0.05, -0.05), 0.002));
  return model;
}

/// Tree: base + two legs (one revolute–revolute, one revolute–prismatic on a slanted axis).
PlanarRigidBodyModel MakeBipedTree() {
  PlanarRigidBodyModel model(8.0, Vector2d(0.0, 0.1), 0.3);
  const int lt = model.AddBody(
      Revolute("l_thigh", -1, Vector2d(0.1, -0.1), 1.2, Vector2d(0.01, -0.2), 0.03));
  model.AddBody(Revolute("l_shank", lt, Vector2d(0.0, -0.4), 0.6, Vector2d(0.0, -0.2), 0.01));
  const int rt = model.AddBody(
      Revolute("r_thigh", -1, Vector2d(-0.1, -0.1), 1.2, Vector2d(-0.01, -0.2), 0.03));
  PlanarBody rs;
  rs.name = "r_shank";
  rs.parent = rt;
  rs.joint = PlanarJoint::kPrismatic;
  rs.joint_origin = Vector2d(0.0, -0.2);
  rs.prismatic_axis = Vector2d(0.6, -0.8);
  rs.mass = 0.6;
  rs.com = Vector2d(0.02, -0.1);
  rs.inertia = 0.01;
  model.AddBody(rs);
  return model;
}

struct NamedModel {
  std::string name;
  PlanarRigidBodyModel model;
};

std::vector<NamedModel> AllModels() {
  return {{"hopper", MakeHopper()}, {"chain3", MakeChain3()}, {"biped_tree", MakeBipedTree()}};
}

// ---------------------------------------------------------------------------------------
// Helpers

/// Random configuration: base near z = 1, any pitch, joint coordinates in a sane range.
VectorXd RandomQ(const PlanarRigidBodyModel& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VectorXd q(model.nq());
  q(0) = u(rng);
  q(1) = 1.0 + 0.5 * u(rng);
  q(2) = kPi * u(rng);
  for (int i = 0; i < model.num_bodies(); ++i) {
    q(3 + i) = model.body(i).joint == PlanarJoint::kPrismatic ? 0.4 + 0.2 * u(rng)
                                                                : 1.5 * u(rng);
  }
  return q;
}

VectorXd RandomV(const PlanarRigidBodyModel& model, std::mt19937& rng, double scale = 2.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VectorXd v(model.nv());
  for (int i = 0; i < v.size(); ++i) v(i) = u(rng);
  return v;
}

MatrixXd Mass(const PlanarRigidBodyModel& model, const VectorXd& q) {
  MatrixXd M;
  model.MassMatrix(q, M);
  return M;
}

VectorXd BiasD(const PlanarRigidBodyModel& model, const VectorXd& q, const VectorXd& v) {
  VectorXd h;
  model.Bias(q, v, h);
  return h;
}

VectorXd InvDyn(const PlanarRigidBodyModel& model, const VectorXd& q, const VectorXd& v,
                const VectorXd& a) {
  VectorXd tau;
  model.InverseDynamics(q, v, a, tau);
  return tau;
}

/// Forward dynamics without inputs: M^{-1}(-h).
VectorXd FreeAcceleration(const PlanarRigidBodyModel& model, const VectorXd& q,
                          const VectorXd& v) {
  return Mass(model, q).ldlt().solve(-BiasD(model, q, v));
}

double TotalEnergy(const PlanarRigidBodyModel& model, const VectorXd& q, const VectorXd& v) {
  return model.KineticEnergy<double>(q, v) + model.PotentialEnergy<double>(q);
}

/// ‖a − b‖ relative to max(1, ‖b‖).
double RelErr(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

/// Central finite-difference Jacobian of f: R^n -> R^m.
MatrixXd FdJacobian(const std::function<VectorXd(const VectorXd&)>& f, const VectorXd& x,
                    double step = 1e-6) {
  const VectorXd f0 = f(x);
  MatrixXd J(f0.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    VectorXd xp = x, xm = x;
    xp(i) += step;
    xm(i) -= step;
    J.col(i) = (f(xp) - f(xm)) / (2 * step);
  }
  return J;
}

/// AD1 vector with values x and derivative vectors of size n, seeded at offset..offset+size.
Eigen::VectorX<AD1> SeedAD1(const VectorXd& x, int offset, int n) {
  Eigen::VectorX<AD1> y(x.size());
  for (int i = 0; i < x.size(); ++i) y(i) = AD1(x(i), n, offset + i);
  return y;
}

/// AD2 variable number i of n (first and second order seeds).
AD2 MakeAD2(double x, int i, int n) {
  DerivativeVector2 d(n);
  for (int j = 0; j < n; ++j) d(j) = AD1(j == i ? 1.0 : 0.0, DerivativeVector::Zero(n));
  return AD2(AD1(x, n, i), d);
}

Eigen::VectorX<AD2> SeedAD2(const VectorXd& x, int offset, int n) {
  Eigen::VectorX<AD2> y(x.size());
  for (int i = 0; i < x.size(); ++i) y(i) = MakeAD2(x(i), offset + i, n);
  return y;
}

/// Constants (no derivatives) of type T.
template <class T>
Eigen::VectorX<T> Constant(const VectorXd& x) {
  Eigen::VectorX<T> y(x.size());
  for (int i = 0; i < x.size(); ++i) y(i) = T(x(i));
  return y;
}

VectorXd Gradient(const AD1& f, int n) {
  VectorXd g = VectorXd::Zero(n);
  if (f.derivatives().size() > 0) g = f.derivatives();
  return g;
}

MatrixXd HessianOf(const AD2& f, int n) {
  MatrixXd H = MatrixXd::Zero(n, n);
  for (int i = 0; i < f.derivatives().size(); ++i) {
    const AD1& di = f.derivatives()(i);
    for (int j = 0; j < di.derivatives().size(); ++j) H(i, j) = di.derivatives()(j);
  }
  return H;
}

constexpr int kSamples = 5;

// ---------------------------------------------------------------------------------------
// 1. Mass matrix

TEST(PlanarRigidBody, ModelDimensions) {
  const PlanarRigidBodyModel hopper = MakeHopper();
  EXPECT_EQ(hopper.nq(), 5);
  EXPECT_EQ(hopper.nv(), 5);
  EXPECT_EQ(hopper.num_bodies(), 2);
  EXPECT_DOUBLE_EQ(hopper.total_mass(), 11.5);
  EXPECT_EQ(MakeChain3().nq(), 6);
  EXPECT_DOUBLE_EQ(MakeBipedTree().total_mass(), 11.6);
}

TEST(PlanarRigidBody, InvalidInputsThrow) {
  PlanarRigidBodyModel model = MakeHopper();
  PlanarBody bad = Revolute("bad", 5, Vector2d(0, 0), 1.0, Vector2d(0, 0), 0.1);
  EXPECT_THROW(model.AddBody(bad), std::invalid_argument);
  EXPECT_THROW(PlanarRigidBodyModel(0.0, Vector2d(0, 0), 0.1), std::invalid_argument);
  EXPECT_THROW(model.PointPosition<double>(VectorXd::Zero(5), 2, Vector2d(0, 0)),
               std::out_of_range);
  MatrixXd M;
  EXPECT_THROW(model.MassMatrix(VectorXd::Zero(4), M), std::invalid_argument);
}

TEST(PlanarRigidBody, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937 rng(1);
  for (const NamedModel& nm : AllModels()) {
    for (int s = 0; s < kSamples; ++s) {
      const VectorXd q = RandomQ(nm.model, rng);
      const MatrixXd M = Mass(nm.model, q);
      ASSERT_EQ(M.rows(), nm.model.nq());
      ASSERT_EQ(M.cols(), nm.model.nq());
      EXPECT_LT((M - M.transpose()).norm(), 1e-14 * M.norm()) << nm.name;
      const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(M);
      EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-6) << nm.name;
      // Base translation block is m_total * I (the COM moves with the base translation).
      EXPECT_NEAR(M(0, 0), nm.model.total_mass(), 1e-12) << nm.name;
      EXPECT_NEAR(M(1, 1), nm.model.total_mass(), 1e-12) << nm.name;
      EXPECT_NEAR(M(0, 1), 0.0, 1e-12) << nm.name;
    }
  }
}

TEST(PlanarRigidBody, MassMatrixIsZeroBetweenBranches) {
  // Biped tree: joint coordinates 3,4 (left leg) and 5,6 (right leg) do not couple.
  const PlanarRigidBodyModel model = MakeBipedTree();
  std::mt19937 rng(2);
  const MatrixXd M = Mass(model, RandomQ(model, rng));
  EXPECT_EQ(M.block(3, 5, 2, 2).norm(), 0.0);
  EXPECT_EQ(M.block(5, 3, 2, 2).norm(), 0.0);
  EXPECT_GT(std::abs(M(3, 4)), 1e-3);
}

TEST(PlanarRigidBody, MassMatrixEqualsKineticEnergyHessian) {
  std::mt19937 rng(3);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    for (int s = 0; s < kSamples; ++s) {
      const VectorXd q = RandomQ(model, rng);
      const VectorXd v = RandomV(model, rng);
      const MatrixXd M = Mass(model, q);
      // KE = ½ vᵀ M v.
      EXPECT_NEAR(model.KineticEnergy<double>(q, v), 0.5 * v.dot(M * v),
                  1e-12 * (1 + v.dot(M * v)))
          << nm.name;
      // Hessian w.r.t. v by AD2 (q passed as derivative-free constants).
      const AD2 ke = model.KineticEnergy<AD2>(Constant<AD2>(q), SeedAD2(v, 0, n));
      EXPECT_LT(RelErr(HessianOf(ke, n), M), 1e-12) << nm.name;
      // Hessian w.r.t. v by finite differences (exact up to round-off: KE is quadratic).
      const double hs = 1e-3;
      MatrixXd H(n, n);
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          auto ke_at = [&](double di, double dj) {
            VectorXd w = v;
            w(i) += di;
            w(j) += dj;
            return model.KineticEnergy<double>(q, w);
          };
          H(i, j) = (ke_at(hs, hs) - ke_at(hs, -hs) - ke_at(-hs, hs) + ke_at(-hs, -hs)) /
                    (4 * hs * hs);
        }
      }
      EXPECT_LT(RelErr(H, M), 1e-7) << nm.name;
    }
  }
}

// ---------------------------------------------------------------------------------------
// 2. Bias vs Lagrangian form

TEST(PlanarRigidBody, BiasMatchesLagrangianForm) {
  std::mt19937 rng(4);
  const double eps = 1e-6;
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    for (int s = 0; s < kSamples; ++s) {
      const VectorXd q = RandomQ(model, rng);
      const VectorXd v = RandomV(model, rng);
      // dM/dt = Σ_k ∂M/∂q_k v_k: central difference along v.
      const MatrixXd Mdot = (Mass(model, q + eps * v) - Mass(model, q - eps * v)) / (2 * eps);
      VectorXd dT(n), dV(n);
      for (int i = 0; i < n; ++i) {
        VectorXd qp = q, qm = q;
        qp(i) += eps;
        qm(i) -= eps;
        dT(i) = (model.KineticEnergy<double>(qp, v) - model.KineticEnergy<double>(qm, v)) /
                (2 * eps);
        dV(i) = (model.PotentialEnergy<double>(qp) - model.PotentialEnergy<double>(qm)) /
                (2 * eps);
      }
      const VectorXd h_lagrange = Mdot * v - dT + dV;
      const VectorXd h = BiasD(model, q, v);
      EXPECT_LT(RelErr(h, h_lagrange), 1e-6) << nm.name << "\nh = " << h.transpose()
                                              << "\nLagrange = " << h_lagrange.transpose();
      // Gravity part alone: h(q, 0) = ∂V/∂q.
      EXPECT_LT(RelErr(BiasD(model, q, VectorXd::Zero(n)), dV), 1e-6) << nm.name;
    }
  }
}

// ---------------------------------------------------------------------------------------
// 3. CRBA vs RNEA

TEST(PlanarRigidBody, CrbaMatchesRnea) {
  std::mt19937 rng(5);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    for (int s = 0; s < kSamples; ++s) {
      const VectorXd q = RandomQ(model, rng);
      const VectorXd zero = VectorXd::Zero(n);
      const MatrixXd M = Mass(model, q);
      const VectorXd tau0 = InvDyn(model, q, zero, zero);
      for (int j = 0; j < n; ++j) {
        const VectorXd col = InvDyn(model, q, zero, VectorXd::Unit(n, j)) - tau0;
        EXPECT_LT(RelErr(col, M.col(j)), 1e-12) << nm.name << " column " << j;
      }
      // General inverse dynamics = M a + h.
      const VectorXd v = RandomV(model, rng);
      const VectorXd a = RandomV(model, rng, 5.0);
      EXPECT_LT(RelErr(InvDyn(model, q, v, a), M * a + BiasD(model, q, v)), 1e-12) << nm.name;
    }
  }
}

TEST(PlanarRigidBody, MassMatrixAndBiasMatchesSeparateCalls) {
  std::mt19937 rng(12);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    const VectorXd q = RandomQ(model, rng);
    const VectorXd v = RandomV(model, rng);
    MatrixXd M;
    VectorXd h;
    model.MassMatrixAndBias(q, v, M, h);
    EXPECT_LT(RelErr(M, Mass(model, q)), 1e-15) << nm.name;
    EXPECT_LT(RelErr(h, BiasD(model, q, v)), 1e-15) << nm.name;
    // Same with AD1, derivatives included.
    Eigen::MatrixX<AD1> M1, M1s;
    Eigen::VectorX<AD1> h1, h1s;
    const Eigen::VectorX<AD1> qa = SeedAD1(q, 0, 2 * n), va = SeedAD1(v, n, 2 * n);
    model.MassMatrixAndBias(qa, va, M1, h1);
    model.MassMatrix(qa, M1s);
    model.Bias(qa, va, h1s);
    for (int i = 0; i < n; ++i) {
      EXPECT_LT((Gradient(h1(i), 2 * n) - Gradient(h1s(i), 2 * n)).norm(), 1e-13) << nm.name;
      for (int j = 0; j < n; ++j) {
        EXPECT_LT((Gradient(M1(i, j), 2 * n) - Gradient(M1s(i, j), 2 * n)).norm(), 1e-13)
            << nm.name;
      }
    }
  }
}

TEST(PlanarRigidBody, AutoDiffAcceptsConstantInputs) {
  // Constants (empty derivative vectors) mixed with seeded variables: q and a constant,
  // v seeded. Every output must carry nd derivatives; d tau / d v must match FD.
  std::mt19937 rng(13);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    const VectorXd q = RandomQ(model, rng);
    const VectorXd v = RandomV(model, rng);
    const VectorXd a = RandomV(model, rng);
    Eigen::VectorX<AD1> tau;
    model.InverseDynamics(Constant<AD1>(q), SeedAD1(v, 0, n), Constant<AD1>(a), tau);
    MatrixXd J_ad(n, n);
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(tau(i).derivatives().size(), n);
      J_ad.row(i) = tau(i).derivatives().transpose();
    }
    const MatrixXd J_fd = FdJacobian(
        [&](const VectorXd& w) -> VectorXd { return InvDyn(model, q, w, a); }, v);
    EXPECT_LT(RelErr(J_ad, J_fd), 1e-7) << nm.name;
    // All-constant q: nd = 0, outputs carry no derivatives.
    Eigen::MatrixX<AD1> M;
    model.MassMatrix(Constant<AD1>(q), M);
    EXPECT_EQ(M(0, n - 1).derivatives().size(), 0);
    // A partly seeded q (only the base pitch is a variable).
    Eigen::VectorX<AD1> qp = Constant<AD1>(q);
    qp(2) = AD1(q(2), 3, 1);
    const Eigen::Matrix<AD1, 2, 1> p = model.PointPosition<AD1>(qp, model.num_bodies() - 1,
                                                                Vector2d(0.1, -0.2));
    ASSERT_EQ(p(0).derivatives().size(), 3);
    const MatrixXd J = model.PointJacobian<double>(q, model.num_bodies() - 1, Vector2d(0.1, -0.2));
    EXPECT_NEAR(p(0).derivatives()(1), J(0, 2), 1e-14);
    EXPECT_NEAR(p(1).derivatives()(1), J(1, 2), 1e-14);
    EXPECT_EQ(p(0).derivatives()(0), 0.0);
  }
}

// ---------------------------------------------------------------------------------------
// 4. Energy conservation

TEST(PlanarRigidBody, EnergyConservedInFreeFlight) {
  std::mt19937 rng(6);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    VectorXd q = RandomQ(model, rng);
    VectorXd v = RandomV(model, rng);
    v(2) = 6.0;  // spinning base
    const double e0 = TotalEnergy(model, q, v);
    const double scale = model.KineticEnergy<double>(q, v) + std::abs(model.PotentialEnergy<double>(q));
    const double px0 = Mass(model, q).row(0).dot(v);  // horizontal momentum
    const double dt = 1e-4;
    double max_drift = 0;
    for (int step = 0; step < 10000; ++step) {
      const VectorXd k1q = v;
      const VectorXd k1v = FreeAcceleration(model, q, v);
      const VectorXd k2q = v + 0.5 * dt * k1v;
      const VectorXd k2v = FreeAcceleration(model, q + 0.5 * dt * k1q, k2q);
      const VectorXd k3q = v + 0.5 * dt * k2v;
      const VectorXd k3v = FreeAcceleration(model, q + 0.5 * dt * k2q, k3q);
      const VectorXd k4q = v + dt * k3v;
      const VectorXd k4v = FreeAcceleration(model, q + dt * k3q, k4q);
      q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      max_drift = std::max(max_drift, std::abs(TotalEnergy(model, q, v) - e0));
    }
    EXPECT_LT(max_drift, 1e-6 * scale) << nm.name;
    // Free fall: the base fell (gravity acts), the horizontal momentum is conserved.
    EXPECT_NEAR(Mass(model, q).row(0).dot(v), px0, 1e-6 * (1 + std::abs(px0))) << nm.name;
  }
}

// ---------------------------------------------------------------------------------------
// 5. Point kinematics

TEST(PlanarRigidBody, PointPositionFollowsConvention) {
  const PlanarRigidBodyModel hopper = MakeHopper();
  VectorXd q(5);
  q << 1.0, 2.0, 0.3, 0.2, 0.5;  // x, z, pitch, hip angle, leg extension
  // Base point: R(θ)·p with R = [[c, s], [-s, c]].
  const Vector2d pb = hopper.PointPosition<double>(q, -1, Vector2d(0.1, 0.0));
  EXPECT_NEAR(pb(0), 1.0 + 0.1 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(pb(1), 2.0 - 0.1 * std::sin(0.3), 1e-15);
  // Foot (shank origin): base + R(0.3 + 0.2)·(0, -0.5).
  const Vector2d foot = hopper.PointPosition<double>(q, 1, Vector2d(0, 0));
  EXPECT_NEAR(foot(0), 1.0 - 0.5 * std::sin(0.5), 1e-15);
  EXPECT_NEAR(foot(1), 2.0 - 0.5 * std::cos(0.5), 1e-15);
  // Body poses for drawing.
  const auto poses = hopper.BodyPoses(q);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_LT((poses[0] - Eigen::Vector3d(1.0, 2.0, 0.3)).norm(), 1e-15);
  EXPECT_LT((poses[1] - Eigen::Vector3d(1.0, 2.0, 0.5)).norm(), 1e-15);
  EXPECT_LT((poses[2] - Eigen::Vector3d(foot(0), foot(1), 0.5)).norm(), 1e-15);
  // Potential energy of the hopper.
  const double thigh_com_z = 2.0 - 0.2 * std::cos(0.5);
  EXPECT_NEAR(hopper.PotentialEnergy<double>(q),
              9.81 * (10.0 * 2.0 + 1.0 * thigh_com_z + 0.5 * foot(1)), 1e-12);
}

TEST(PlanarRigidBody, PointJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  const Vector2d p_body(0.03, -0.07);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    for (int s = 0; s < kSamples; ++s) {
      const VectorXd q = RandomQ(model, rng);
      for (int body = -1; body < model.num_bodies(); ++body) {
        const MatrixXd J = model.PointJacobian<double>(q, body, p_body);
        ASSERT_EQ(J.rows(), 2);
        ASSERT_EQ(J.cols(), model.nq());
        const MatrixXd J_fd = FdJacobian(
            [&](const VectorXd& x) -> VectorXd {
              return model.PointPosition<double>(x, body, p_body);
            },
            q);
        EXPECT_LT((J - J_fd).norm(), 1e-8) << nm.name << " body " << body;
      }
    }
  }
}

TEST(PlanarRigidBody, PointJacobianMatchesAutoDiff) {
  std::mt19937 rng(8);
  const Vector2d p_body(-0.02, 0.05);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    const VectorXd q = RandomQ(model, rng);
    for (int body = -1; body < model.num_bodies(); ++body) {
      const MatrixXd J = model.PointJacobian<double>(q, body, p_body);
      const Eigen::Matrix<AD1, 2, 1> p_ad = model.PointPosition<AD1>(SeedAD1(q, 0, n), body, p_body);
      MatrixXd J_ad(2, n);
      J_ad.row(0) = Gradient(p_ad(0), n).transpose();
      J_ad.row(1) = Gradient(p_ad(1), n).transpose();
      EXPECT_LT((J - J_ad).norm(), 1e-13) << nm.name << " body " << body;
      EXPECT_LT((model.PointPosition<double>(q, body, p_body) -
                 Vector2d(p_ad(0).value(), p_ad(1).value()))
                    .norm(),
                1e-15);
      // AD1 instantiation of the Jacobian itself has the same values.
      const Eigen::Matrix<AD1, 2, Eigen::Dynamic> J1 =
          model.PointJacobian<AD1>(SeedAD1(q, 0, n), body, p_body);
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < n; ++j) EXPECT_NEAR(J1(i, j).value(), J(i, j), 1e-15);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// 6. Free fall

TEST(PlanarRigidBody, FreeFallAtRest) {
  std::mt19937 rng(9);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    for (int s = 0; s < kSamples; ++s) {
      const VectorXd q = RandomQ(model, rng);
      const VectorXd ddq = FreeAcceleration(model, q, VectorXd::Zero(n));
      VectorXd expected = VectorXd::Zero(n);
      expected(1) = -model.gravity();
      EXPECT_LT((ddq - expected).norm(), 1e-10) << nm.name << ": " << ddq.transpose();
    }
  }
}

// ---------------------------------------------------------------------------------------
// Autodiff instantiations

TEST(PlanarRigidBody, FirstDerivativesWithAD1MatchFiniteDifferences) {
  std::mt19937 rng(10);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    const VectorXd q = RandomQ(model, rng);
    const VectorXd v = RandomV(model, rng);
    // Bias w.r.t. (q, v): derivative vector of size 2n.
    Eigen::VectorX<AD1> h_ad;
    model.Bias(SeedAD1(q, 0, 2 * n), SeedAD1(v, n, 2 * n), h_ad);
    MatrixXd J_ad(n, 2 * n);
    for (int i = 0; i < n; ++i) J_ad.row(i) = Gradient(h_ad(i), 2 * n).transpose();
    VectorXd x(2 * n);
    x << q, v;
    const MatrixXd J_fd = FdJacobian(
        [&](const VectorXd& y) -> VectorXd { return BiasD(model, y.head(n), y.tail(n)); }, x);
    EXPECT_LT(RelErr(J_ad, J_fd), 1e-7) << nm.name;
    // Mass matrix column derivative w.r.t. q.
    Eigen::MatrixX<AD1> M_ad;
    model.MassMatrix(SeedAD1(q, 0, n), M_ad);
    for (int j = 0; j < n; ++j) {
      MatrixXd dM_ad(n, n);
      for (int r = 0; r < n; ++r) dM_ad.row(r) = Gradient(M_ad(r, j), n).transpose();
      const MatrixXd dM_fd = FdJacobian(
          [&](const VectorXd& y) -> VectorXd { return Mass(model, y).col(j); }, q);
      EXPECT_LT(RelErr(dM_ad, dM_fd), 1e-7) << nm.name << " column " << j;
    }
  }
}

TEST(PlanarRigidBody, SecondDerivativesWithAD2MatchFiniteDifferences) {
  std::mt19937 rng(11);
  for (const NamedModel& nm : AllModels()) {
    const PlanarRigidBodyModel& model = nm.model;
    const int n = model.nq();
    const int nx = 2 * n;
    const VectorXd q = RandomQ(model, rng);
    const VectorXd v = RandomV(model, rng);
    VectorXd x(nx);
    x << q, v;
    // Gradient of an AD1-evaluated scalar function of x = (q, v).
    auto grad = [&](const std::function<AD1(const Eigen::VectorX<AD1>&,
                                            const Eigen::VectorX<AD1>&)>& f) {
      return [f, n, nx](const VectorXd& y) -> VectorXd {
        return Gradient(f(SeedAD1(y.head(n), 0, nx), SeedAD1(y.tail(n), n, nx)), nx);
      };
    };

    // Kinetic energy Hessian.
    const AD2 ke2 = model.KineticEnergy<AD2>(SeedAD2(q, 0, nx), SeedAD2(v, n, nx));
    EXPECT_NEAR(ke2.value().value(), model.KineticEnergy<double>(q, v), 1e-12);
    const auto ke_grad = grad([&](const Eigen::VectorX<AD1>& qa, const Eigen::VectorX<AD1>& va) {
      return model.KineticEnergy<AD1>(qa, va);
    });
    EXPECT_LT(RelErr(Gradient(ke2.value(), nx), ke_grad(x)), 1e-13) << nm.name;
    const MatrixXd H_ke = HessianOf(ke2, nx);
    EXPECT_LT((H_ke - H_ke.transpose()).norm(), 1e-12 * (1 + H_ke.norm())) << nm.name;
    EXPECT_LT(RelErr(H_ke, FdJacobian(ke_grad, x)), 1e-7) << nm.name;

    // Bias and mass matrix instantiated with AD2: Hessian of one component each.
    Eigen::VectorX<AD2> h2;
    model.Bias(SeedAD2(q, 0, nx), SeedAD2(v, n, nx), h2);
    Eigen::MatrixX<AD2> M2;
    model.MassMatrix(SeedAD2(q, 0, nx), M2);
    const VectorXd h = BiasD(model, q, v);
    const MatrixXd M = Mass(model, q);
    for (int i = 0; i < n; ++i) {
      EXPECT_NEAR(h2(i).value().value(), h(i), 1e-12);
      for (int j = 0; j < n; ++j) EXPECT_NEAR(M2(i, j).value().value(), M(i, j), 1e-12);
    }
    const int i_h = n - 1;  // last joint: depends on the whole chain
    const auto h_grad = grad([&](const Eigen::VectorX<AD1>& qa, const Eigen::VectorX<AD1>& va) {
      Eigen::VectorX<AD1> hh;
      model.Bias(qa, va, hh);
      return hh(i_h);
    });
    EXPECT_LT(RelErr(Gradient(h2(i_h).value(), nx), h_grad(x)), 1e-13) << nm.name;
    EXPECT_LT(RelErr(HessianOf(h2(i_h), nx), FdJacobian(h_grad, x)), 1e-7) << nm.name;
    const auto m_grad = grad([&](const Eigen::VectorX<AD1>& qa, const Eigen::VectorX<AD1>&) {
      Eigen::MatrixX<AD1> mm;
      model.MassMatrix(qa, mm);
      return AD1(mm(2, 3));
    });
    // M2 was seeded with nx derivatives for q only (v part of its derivatives is zero).
    EXPECT_LT(RelErr(HessianOf(M2(2, 3), nx), FdJacobian(m_grad, x)), 1e-7) << nm.name;
    EXPECT_GT(HessianOf(M2(2, 3), nx).norm(), 1e-3) << nm.name;  // non-trivial
  }
}

}  // namespace
}  // namespace footfall::cito
