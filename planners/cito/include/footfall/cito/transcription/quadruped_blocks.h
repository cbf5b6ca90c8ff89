#pragma once
/// @file quadruped_blocks.h
/// @brief The constraint and cost functors of the single-rigid-body quadruped's transcription
/// (quadruped_problem.h), one small function per concern with its local variables listed, as
/// cito_blocks.h has them for the planar models. Each is wrapped by MakeAutoDiff, which
/// differentiates it with jets.
///
/// Discretization (step k -> k+1 of length h; impulses F_i, N s, act at the end of the step,
/// where the contact's gap and frame are evaluated, Posa 2014 / 59.4):
///   m (v_{k+1} - v_k) = m g h + sum_i F_i                       (LinearMomentum)
///   tau = sum_i (p_i,k+1 - r_{k+1}) x F_i                        (ContactTorque, world frame)
///   I (w_{k+1} - w_k) + h w_{k+1} x I w_{k+1} = R_{k+1}^T tau    (AngularMomentum, body frame)
///   r_{k+1} = r_k + h (v_k + v_{k+1}) / 2                        (PositionStep)
///   R_{k+1} = R_k Exp(h (w_k + w_{k+1}) / 2)                     (OrientationStep, so3.h)
/// The pose moves by the trapezoidal rule: exact for the base under forces held over the step, as
/// the legs of a robot (and the MuJoCo referee) apply F / h, where the Euler rule r_{k+1} = r_k +
/// h v_{k+1} is h^2 a / 2 off (1.25 cm per 0.05 s step at 10 m/s^2; the 1 m walk's one-step
/// defects were 1.3 cm with it). The gyroscopic term is implicit, so a free rotation does not gain
/// energy: with tau = 0, |w_{k+1}|_I^2 = <w_{k+1}, w_k>_I <= |w_{k+1}|_I |w_k|_I.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross
#include <algorithm>
#include <array>
#include <cmath>

#include "footfall/cito/models/single_rigid_body.h"
#include "footfall/cito/nlp/autodiff.h"
#include "footfall/cito/models/so3.h"
#include "footfall/cito/terrain/terrain3d.h"

namespace footfall::cito::quadruped {

inline constexpr double kGravity = 9.81;

template <class T>
so3::Vec3<T> Vec(const T* x) {
  return so3::Vec3<T>(x[0], x[1], x[2]);
}

/// Exp(u), u = sum_m c_m x[o_m .. o_m + 2] a linear combination of disjoint blocks of a
/// functor's own local variables (a rotation vector, or -h (w_k + w_{k+1}) / 2). On a jet it runs
/// on a jet over u's three directions and is lifted by the chain rule (u is linear: its second
/// derivatives vanish): Exp on 16-direction second-order jets was 14 % of a given trot's solve.
template <class T, size_t M>
so3::Mat3<T> ExpOfLinearImpl(const T* x, const std::array<int, M>& o, const std::array<double, M>& c) {
  so3::Vec3<T> u = Vec(x + o[0]) * T(c[0]);
  for (size_t m = 1; m < M; ++m) u += Vec(x + o[m]) * T(c[m]);
  return so3::Exp(u);
}
template <int N, int Order, size_t M>
so3::Mat3<Jet<N, Order>> ExpOfLinearImpl(const Jet<N, Order>* x, const std::array<int, M>& o,
                                         const std::array<double, M>& c) {
  using J3 = Jet<3, Order>;
  so3::Vec3<J3> u;
  for (int a = 0; a < 3; ++a) {
    double value = 0.0;
    for (size_t m = 0; m < M; ++m) value += c[m] * x[o[m] + a].value;
    u[a] = J3::Variable(value, a);
  }
  const so3::Mat3<J3> E = so3::Exp(u);
  so3::Mat3<Jet<N, Order>> R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const J3& e = E(i, j);
      Jet<N, Order>& r = R(i, j);
      r = Jet<N, Order>(e.value);
      for (size_t m = 0; m < M; ++m)
        for (int a = 0; a < 3; ++a) r.grad[o[m] + a] += c[m] * e.grad[a];
      if constexpr (Order == 2)
        for (size_t m = 0; m < M; ++m)
          for (int a = 0; a < 3; ++a)
            for (size_t n = 0; n < M; ++n)
              for (int b = 0; b < 3; ++b) {
                const int p = o[m] + a, q = o[n] + b;
                if (p <= q)
                  r.hess[Jet<N, 2>::PackedIndex(p, q)] +=
                      c[m] * c[n] * e.hess[J3::PackedIndex(std::min(a, b), std::max(a, b))];
              }
    }
  return R;
}

/// Exp(theta), theta = x[o .. o + 2].
template <class T>
so3::Mat3<T> ExpOf(const T* x, int o) {
  return ExpOfLinearImpl(x, std::array<int, 1>{o}, std::array<double, 1>{1.0});
}
/// Exp(c (x[o0 .. o0 + 2] + x[o1 .. o1 + 2])).
template <class T>
so3::Mat3<T> ExpOfSum(const T* x, int o0, int o1, double c) {
  return ExpOfLinearImpl(x, std::array<int, 2>{o0, o1}, std::array<double, 2>{c, c});
}


/// The tangential part a - (n . a) n of a, for a unit normal n.
template <class T>
so3::Vec3<T> Tangential(const so3::Vec3<T>& a, const so3::Vec3<T>& n) {
  return a - n * n.dot(a);
}

/// Two unit tangents t1, t2 with (t1, t2, n) right-handed: t1 = a x n / |a x n|, t2 = n x t1, with
/// a = e_y (t1 = e_x, t2 = e_y on flat ground), or e_x on faces whose normal is nearly e_y
/// (branch on values).
template <class T>
void TangentBasis(const so3::Vec3<T>& n, so3::Vec3<T>& t1, so3::Vec3<T>& t2) {
  using std::sqrt;
  const T zero = T(0.0) * n[0];
  const so3::Vec3<T> a = std::abs(ValueOf(n[1])) < 0.9 ? so3::Vec3<T>(zero, zero + 1.0, zero)
                                                              : so3::Vec3<T>(zero + 1.0, zero, zero);
  t1 = a.cross(n);
  t1 = t1 / sqrt(t1.squaredNorm());
  t2 = n.cross(t1);
}

/// The frame of the terrain feature closest to p: its normal n and the tangents of TangentBasis.
template <class T>
void TerrainFrame(const Terrain3d& terrain, const T* p, so3::Vec3<T>& n, so3::Vec3<T>& t1, so3::Vec3<T>& t2) {
  terrain.Distance(p, n.data());
  TangentBasis(n, t1, t2);
}

/// m (v_{k+1} - v_k) - sum_i F_i = (0, 0, -m g h). Local variables: v_k, v_{k+1}, F_0..F_3 (18).
struct LinearMomentum {
  static constexpr bool kAffine = true;
  static constexpr int kMaxVars = 18;
  double mass;
  template <class T>
  void operator()(const T* x, T* y) const {
    for (int j = 0; j < 3; ++j) {
      y[j] = mass * (x[3 + j] - x[j]);
      for (int i = 0; i < SingleRigidBodyQuadruped::kFeet; ++i) y[j] = y[j] - x[6 + 3 * i + j];
    }
  }
};

/// tau - sum_i (p_i - r) x F_i = 0. Local variables: tau, r_{k+1}, p_0..p_3 at k+1, F_0..F_3 (30).
struct ContactTorque {
  static constexpr int kMaxVars = 32;
  template <class T>
  void operator()(const T* x, T* y) const {
    so3::Vec3<T> tau = Vec(x);
    const so3::Vec3<T> r = Vec(x + 3);
    for (int i = 0; i < SingleRigidBodyQuadruped::kFeet; ++i)
      tau = tau - (Vec(x + 6 + 3 * i) - r).cross(Vec(x + 18 + 3 * i));
    for (int j = 0; j < 3; ++j) y[j] = tau[j];
  }
};

/// I (w_{k+1} - w_k) + h w_{k+1} x I w_{k+1} - R(theta_{k+1})^T tau = 0 (body frame). Local
/// variables: w_k, w_{k+1}, theta_{k+1}, tau (12).
struct AngularMomentum {
  static constexpr int kMaxVars = 16;
  Eigen::Matrix3d inertia;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    const so3::Vec3<T> w0 = Vec(x), w1 = Vec(x + 3);
    const so3::Mat3<T> I = inertia.cast<T>();
    const so3::Vec3<T> Iw1 = I * w1;
    const so3::Vec3<T> r =
        I * (w1 - w0) + w1.cross(Iw1) * T(dt) - ExpOf(x, 6).transpose() * Vec(x + 9);
    for (int j = 0; j < 3; ++j) y[j] = r[j];
  }
};

/// r_{k+1} - r_k - h (v_k + v_{k+1}) / 2 = 0. Local variables: r_k, r_{k+1}, v_k, v_{k+1} (12).
struct PositionStep {
  static constexpr bool kAffine = true;
  static constexpr int kMaxVars = 16;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    for (int j = 0; j < 3; ++j) y[j] = x[3 + j] - x[j] - (0.5 * dt) * (x[6 + j] + x[9 + j]);
  }
};

/// R_{k+1} = R_k Exp(h (w_k + w_{k+1}) / 2) as so3::ExpMapStepResidual. Local variables: theta_k,
/// theta_{k+1}, w_k, w_{k+1} (12).
struct OrientationStep {
  static constexpr int kMaxVars = 16;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    // so3::ExpMapStepResidual(theta_k, theta_{k+1}, (w_k + w_{k+1}) / 2, h), its three
    // exponentials on small jets (ExpOfLinearImpl).
    const so3::Mat3<T> E = ExpOf(x, 0).transpose() * ExpOf(x, 3) *
                           ExpOfSum(x, 6, 9, -0.5 * dt);
    const so3::Vec3<T> r = so3::VeeSkew(E);
    for (int j = 0; j < 3; ++j) y[j] = r[j];
  }
};

/// R(theta)^T (p_i - r): the foot in the base frame, bounded to its kinematic box. Local
/// variables: theta, r, p_i (9).
struct KinematicBox {
  static constexpr int kMaxVars = 16;
  template <class T>
  void operator()(const T* x, T* y) const {
    const so3::Vec3<T> b = ExpOf(x, 0).transpose() * (Vec(x + 6) - Vec(x + 3));
    for (int j = 0; j < 3; ++j) y[j] = b[j];
  }
};

/// p_{k+1} - p_k, bounded by the foot's speed limit. Local variables: p_k, p_{k+1} (6).
struct FootStep {
  static constexpr bool kAffine = true;
  static constexpr int kMaxVars = 8;
  template <class T>
  void operator()(const T* x, T* y) const {
    for (int j = 0; j < 3; ++j) y[j] = x[3 + j] - x[j];
  }
};

/// phi(p): the foot's signed distance to the terrain. Local variables: p (3).
struct FootGap {
  static constexpr int kMaxVars = 4;
  const Terrain3d* terrain;
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = terrain->Distance(x);
  }
};

/// phi(p_k + s (p_{k+1} - p_k)) >= 0: a point of the step's chord (the path the check samples
/// between knots and the referee's feet track) outside the terrain, so a foot does not cut a box's
/// edge between two knots. Local variables: p_k, p_{k+1} (6).
struct ChordGap3d {
  static constexpr int kMaxVars = 8;
  const Terrain3d* terrain;
  double s;
  template <class T>
  void operator()(const T* x, T* y) const {
    T q[3];
    for (int j = 0; j < 3; ++j) q[j] = x[j] + s * (x[3 + j] - x[j]);
    y[0] = terrain->Distance(q);
  }
};

/// eta - psi(p_{k+1}) >= 0, psi the foothold distance (Terrain3d::FootholdDistance): eta, which
/// must vanish while the foot pushes, bounds how far the foot is from where it may push (a box's
/// top `margin` from its edges, or the ground an edge radius off every box). The first form, eta >= 1 - n_z on boxes shrunk
/// by the margin, was identically 0 on every flat top: a stance foot's row sat at its bound with
/// a zero gradient, its multiplier undetermined, and Ipopt, near the solution, saw its dual
/// infeasibility jump to 1e3 and ran to its iteration limit (a 0.15 m gap; the box step-up from
/// other starts). Local variables: p_{k+1}, eta (4).
struct FootholdDistance {
  static constexpr int kMaxVars = 4;
  const Terrain3d* terrain;
  double margin;
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[3] - terrain->FootholdDistance(x, margin);
  }
};

/// n(p_{k+1}) . F: the normal impulse in the frame of the feature the foot touches at the end
/// of the step. Local variables: p_{k+1}, F (6).
struct NormalImpulse {
  static constexpr int kMaxVars = 8;
  const Terrain3d* terrain;
  template <class T>
  void operator()(const T* x, T* y) const {
    T n[3];
    terrain->Distance(x, n);
    y[0] = n[0] * x[3] + n[1] * x[4] + n[2] * x[5];
  }
};

/// The friction cone |F_t| <= mu lambda_n (59.2.4) as a scaled disc: F_t = lambda_n u with the
/// friction direction u (2, in the tangent basis of TangentBasis) in the disc |u| <= mu
/// (FrictionDisc) or, for the 4-sided pyramid inscribed in the cone, in the square |u_j| <=
/// mu / sqrt(2) (bounds on u). Exact, and regular where the cone's apex is not: a foot in swing
/// has lambda_n = 0, so F_t = 0, and the rows' gradients t_j - u_j n stay independent there,
/// where mu lambda_n - |F_t| has no gradient and a smoothed norm shifts the cone by its
/// smoothing (1e-4 N s measured). Rows: t_j . F - (n . F) u_j, j = 1, 2. Local variables:
/// p_{k+1}, F, u (8).
struct FrictionCone3d {
  static constexpr int kMaxVars = 8;
  const Terrain3d* terrain;
  template <class T>
  void operator()(const T* x, T* y) const {
    so3::Vec3<T> n, t1, t2;
    TerrainFrame(*terrain, x, n, t1, t2);
    const so3::Vec3<T> F = Vec(x + 3);
    const T lambda_n = n.dot(F);
    y[0] = t1.dot(F) - lambda_n * x[6];
    y[1] = t2.dot(F) - lambda_n * x[7];
  }
};

/// mu^2 - |u|^2 >= 0: the friction direction in the cone's disc. Local variables: u (2).
struct FrictionDisc {
  static constexpr int kMaxVars = 2;
  double mu;
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = mu * mu - x[0] * x[0] - x[1] * x[1];
  }
};

/// gamma -+ t_j . d / h >= 0 (j = 1, 2; four rows), d = p_{k+1} - p_k, t_j the tangents of the
/// terrain at p_{k+1} (TangentBasis): gamma bounds the foot's slip speed along each tangent, and
/// the contact pair makes gamma 0 while the foot pushes (TOWR's stance: the foot stays where it
/// is). Rows linear in d, as the planar gamma >= +-v_t: a bound gamma >= |d_t| / h has no
/// gradient at d_t = 0, exactly where it is active in stance, and Ipopt then crawled (the 0.1 m
/// quadruped shuffle: 2000 iterations without converging). Local variables: p_k, p_{k+1}, gamma (7).
struct SlipSpeed {
  static constexpr int kMaxVars = 8;
  const Terrain3d* terrain;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    so3::Vec3<T> n, t1, t2;
    TerrainFrame(*terrain, x + 3, n, t1, t2);
    const so3::Vec3<T> d = Vec(x + 3) - Vec(x);
    const T a = t1.dot(d) / dt, b = t2.dot(d) / dt;
    y[0] = x[6] - a;
    y[1] = x[6] + a;
    y[2] = x[6] - b;
    y[3] = x[6] + b;
  }
};

/// t_j . (p_{k+1} - p_k) = 0 in the terrain frame at p_{k+1}: a foot in a given stance does not
/// slide (it may close its gap along the normal as it lands). Local variables: p_k, p_{k+1} (6).
struct StanceSlip {
  static constexpr int kMaxVars = 8;
  const Terrain3d* terrain;
  template <class T>
  void operator()(const T* x, T* y) const {
    so3::Vec3<T> n, t1, t2;
    TerrainFrame(*terrain, x + 3, n, t1, t2);
    const so3::Vec3<T> d = Vec(x + 3) - Vec(x);
    y[0] = t1.dot(d);
    y[1] = t2.dot(d);
  }
};

/// e - phi(p_k) >= -h v_max: the touchdown excess e >= 0 bounds the gap the foot closes in the
/// step before it pushes, so that it lands at most v_max fast. Local variables: p_k, e (4).
struct TouchdownGap3d {
  static constexpr int kMaxVars = 4;
  const Terrain3d* terrain;
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[3] - terrain->Distance(x);
  }
};

/// phi(p_{k+1}) - c d^2 / (d^2 + delta^2) >= 0, d = |d_t| as in SlipSpeed, delta = 0.5 m/s h: a
/// foot that moves along the terrain is above it (cito_blocks.h SwingClearance, in 3-D). Local
/// variables: p_k, p_{k+1} (6).
struct SwingClearance3d {
  static constexpr int kMaxVars = 8;
  static constexpr double kSpeed = 0.5;  ///< m/s
  const Terrain3d* terrain;
  double clearance;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    so3::Vec3<T> n;
    const T phi = terrain->Distance(x + 3, n.data());
    const T d2 = Tangential<T>(Vec(x + 3) - Vec(x), n).squaredNorm();
    const double delta = kSpeed * dt;
    y[0] = phi - clearance * d2 / (d2 + delta * delta);
  }
};

}  // namespace footfall::cito::quadruped
