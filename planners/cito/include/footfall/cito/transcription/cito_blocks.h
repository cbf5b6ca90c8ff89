#pragma once
/// @file cito_blocks.h
/// @brief The constraint and cost functors of the CITO transcription, one
/// physical idea each. Every functor is `template <class T> operator()(x, y)`
/// over its local variables, in the documented order, and is differentiated
/// by AutoDiffFunction (first and second order).
///
/// Derivatives. Functors of plain arithmetic are differentiated with the jets of
/// autodiff.h. Functors that need the model reach it through the virtual ContactModel
/// interface, which exists for double, AD1 and AD2 only, so their operator() is
/// constrained to those scalars (AutoDiffFunction then uses Eigen's AutoDiffScalar). For
/// "jet models" (VisitJetModel) they compute exact derivatives themselves: each model term
/// is differentiated with jets over its own arguments only (a function of q needs nq
/// directions, not one per local variable of the block) and the terms are combined by the
/// chain rule, using that the blocks are affine in most of their variables (interface
/// contraction, in AD terms).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <typeinfo>

#include "footfall/cito/nlp/autodiff.h"
#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/models/bouncing_ball.h"
#include "footfall/cito/models/planar_biped.h"
#include "footfall/cito/models/planar_hopper.h"
#include "footfall/cito/terrain/terrain.h"

namespace footfall::cito {

/// The scalar types of the virtual ContactModel interface.
template <class T>
concept ContactModelScalar = std::same_as<T, double> || std::same_as<T, AD1> || std::same_as<T, AD2>;

/// @brief Calls fn(m) with `model` as its concrete type D if that is a "jet model", and
/// returns whether it was one. Jets need the model terms as templates and the sizes at
/// compile time, so a jet model D is a ContactModelBase<D> that also has
///  - `static constexpr int kNq, kNu, kNc` (nq, nu, num_contacts),
///  - `ContactPointAndJacobianT<T>(q, c, p, J)`: ContactPointT and ContactJacobianT at once,
///  - `InverseDynamicsT<T>(q, v, a, tau)`: tau = M(q) a + h(q, v),
///  - `KineticEnergyT<T>(q, v)`, `PotentialEnergyT<T>(q)` (the variational integrator), and
///    optionally `LagrangianJet<Order>(z)`, their difference as a jet over z = (q, v).
template <class Fn>
bool VisitJetModel(const ContactModel* model, Fn&& fn) {
  // The models are final: a type comparison is exact and cheaper than dynamic_cast.
  if (typeid(*model) == typeid(PlanarHopper)) {
    fn(static_cast<const PlanarHopper&>(*model));
    return true;
  }
  if (typeid(*model) == typeid(PlanarBiped)) {
    fn(static_cast<const PlanarBiped&>(*model));
    return true;
  }
  if (typeid(*model) == typeid(BouncingBall)) {
    fn(static_cast<const BouncingBall&>(*model));
    return true;
  }
  return false;
}

namespace cito_blocks_detail {

// Contact terms for scalar T: ContactModel's virtual interface (double, AD1, AD2), or the
// templates of a jet model D (any scalar, no virtual call).
template <class T>
void ContactPoint(const ContactModel& m, const T* q, int c, T* p) {
  m.ContactPoint(q, c, p);
}
template <class D, class T>
void ContactPoint(const ContactModelBase<D>& m, const T* q, int c, T* p) {
  static_cast<const D&>(m).template ContactPointT<T>(q, c, p);
}
template <class T>
void ContactPointAndJacobian(const ContactModel& m, const T* q, int c, T* p, Eigen::Matrix<T, 2, Eigen::Dynamic>& J) {
  m.ContactPoint(q, c, p);
  m.ContactJacobian(q, c, J);
}
template <class D, class T>
void ContactPointAndJacobian(const ContactModelBase<D>& m, const T* q, int c, T* p,
                             Eigen::Matrix<T, 2, Eigen::Dynamic>& J) {
  static_cast<const D&>(m).template ContactPointAndJacobianT<T>(q, c, p, J);
}

/// Contact c's Jacobian J (2 x nq) and the terrain normal n and tangent t at its point.
template <class Model, class T>
void ContactFrame(const Model& m, const Terrain& terrain, const T* q, int c, Eigen::Matrix<T, 2, Eigen::Dynamic>& J,
                  T n[2], T t[2]) {
  T p[2];
  ContactPointAndJacobian(m, q, c, p, J);
  terrain.Frame(p[0], p[1], n[0], n[1], t[0], t[1]);
}

/// Generalized directions of contact c's terrain tangent and normal at q:
/// tangent = J_c(q)^T t(p_c), normal = J_c(q)^T n(p_c) (nq each; normal only if not null), so
/// that an impulse (lambda_n, lambda_t) acts on the coordinates as normal lambda_n + tangent lambda_t.
template <class Model, class T>
void ContactDirections(const Model& m, const Terrain& terrain, const T* q, int c, T* tangent, T* normal = nullptr) {
  thread_local Eigen::Matrix<T, 2, Eigen::Dynamic> J;  // per-thread scratch: no allocation per call
  T n[2], t[2];
  ContactFrame(m, terrain, q, c, J, n, t);
  for (int i = 0; i < m.nq(); ++i) {
    if (normal != nullptr) normal[i] = J(0, i) * n[0] + J(1, i) * n[1];
    tangent[i] = t[0] * J(0, i) + t[1] * J(1, i);
  }
}

/// Hooks for a scalar functor of `Configurations` configurations (nq locals each) and `Extra`
/// further scalars: y = f.Eval(m, x), the Jacobian by Jet<n, 1> and the Hessian by Jet<n, 2>
/// over all n = Configurations nq + Extra locals, on the concrete model.
template <int Configurations, int Extra, class F>
bool LocalJetJacobian(const F& f, const double* x, double* y, double* J) {
  return VisitJetModel(f.model, [&](const auto& m) {
    constexpr int n = Configurations * std::remove_cvref_t<decltype(m)>::kNq + Extra;
    JetJacobian<n>([&](const auto* xj, auto* yj) { f.Eval(m, xj, yj); }, n, 1, x, y, J);
  });
}
template <int Configurations, int Extra, class F>
bool LocalJetHessian(const F& f, const double* x, const double* w, double* H) {
  return VisitJetModel(f.model, [&](const auto& m) {
    constexpr int n = Configurations * std::remove_cvref_t<decltype(m)>::kNq + Extra;
    JetHessian<n>([&](const auto* xj, auto* yj) { f.Eval(m, xj, yj); }, n, 1, x, w, H);
  });
}
/// A functor of q alone (nq locals).
template <class F>
bool ConfigurationJacobian(const F& f, const double* q, double* y, double* J) {
  return LocalJetJacobian<1, 0>(f, q, y, J);
}
template <class F>
bool ConfigurationHessian(const F& f, const double* q, const double* w, double* H) {
  return LocalJetHessian<1, 0>(f, q, w, H);
}

/// How far contact c moved along the terrain over a step, x = (q_{k+1}, q_k):
/// t(p_c(q_{k+1})) . (p_c(q_{k+1}) - p_c(q_k)), with p1 = p_c(q_{k+1}).
template <class Model, class T>
T TangentialDisplacement(const Model& m, const Terrain& terrain, const T* x, int c, T* p1) {
  T p0[2], n[2], t[2];
  ContactPoint(m, x, c, p1);
  ContactPoint(m, x + m.nq(), c, p0);
  terrain.Frame(p1[0], p1[1], n[0], n[1], t[0], t[1]);
  return t[0] * (p1[0] - p0[0]) + t[1] * (p1[1] - p0[1]);
}

/// The terms of `model` at the K doubles `key`, as fill(value) computes them, remembered from
/// the last call per thread and call site (Fill is a lambda, one type per site). The
/// variational blocks are evaluated in order, start and end of each step, and neighbours share
/// terms: the start and end equations of a step need L(qm, vm), the end of step k and the start
/// of k + 1 M(q_{k+1}). The key is compared bit for bit, so a hit returns the same numbers.
template <class Value, int K, class Fill>
const Value& LastValue(const ContactModel& model, const double* key, Fill&& fill) {
  struct Memo {
    std::uint64_t id = 0;  // no model has id 0: the first call computes
    std::array<double, K> key;
    Value value;
  };
  thread_local Memo memo;
  if (memo.id != model.instance_id() || std::memcmp(memo.key.data(), key, sizeof memo.key) != 0) {
    memo.id = 0;  // until value is complete (fill may throw)
    fill(memo.value);
    std::memcpy(memo.key.data(), key, sizeof memo.key);
    memo.id = model.instance_id();
  }
  return memo.value;
}

/// jets[i] = independent variable i at x[i], for i < count.
template <int N, int Order>
void SeedJets(const double* x, int count, Jet<N, Order>* jets) {
  for (int i = 0; i < count; ++i) jets[i] = Jet<N, Order>::Variable(x[i], i);
}

/// ContactDirections as jets over q = x[0, nq) (seeded here).
template <class Q, class Model>
void ContactDirectionJets(const Model& m, const Terrain& terrain, const double* x, int c, Q* tangent,
                          Q* normal = nullptr) {
  Q q[Model::kNq];
  SeedJets(x, Model::kNq, q);
  ContactDirections(m, terrain, q, c, tangent, normal);
}

/// H(i, j) += value and H(j, i) += value (once on the diagonal); H is n x n column-major.
inline void AddSymmetric(double* H, int n, int i, int j, double value) {
  H[i + j * n] += value;
  if (i != j) H[j + i * n] += value;
}

/// y -= sum_c J_c(q1)^T (n_c lambda_n,c + t_c lambda_t,c): the contact impulses on the
/// coordinates, in the frame at q1 (generic scalars: the AD path).
template <class Model, class T>
void SubtractContactImpulses(const Model& m, const Terrain& terrain, const T* q1, const T* ln, const T* lt, T* y) {
  thread_local Eigen::Matrix<T, 2, Eigen::Dynamic> J;  // per-thread scratch: no allocation per call
  for (int c = 0; c < m.num_contacts(); ++c) {
    T n[2], t[2];
    ContactFrame(m, terrain, q1, c, J, n, t);
    const T fx = n[0] * ln[c] + t[0] * lt[c];
    const T fz = n[1] * ln[c] + t[1] * lt[c];
    for (int i = 0; i < m.nq(); ++i) y[i] -= J(0, i) * fx + J(1, i) * fz;
  }
}

/// The impulse term -sum_c (N_c(q1) lambda_n,c + T_c(q1) lambda_t,c) of a block's rows for the
/// structured derivatives: N_c = J_c^T n_c, T_c = J_c^T t_c as jets Q over q1 (the locals at
/// column `q1`), lambda_n and lambda_t at columns `ln`, `lt`.
template <class Q, int nq, int nc>
struct ContactImpulseJets {
  std::array<std::array<Q, nq>, nc> normal, tangent;
  int q1, ln, lt;

  template <class Model>
  ContactImpulseJets(const Model& m, const Terrain& terrain, const double* x, int q1_col, int ln_col, int lt_col)
      : q1(q1_col), ln(ln_col), lt(lt_col) {
    for (int c = 0; c < nc; ++c) ContactDirectionJets(m, terrain, x + q1, c, tangent[c].data(), normal[c].data());
  }
  /// Row i's term, and its Jacobian: the q1 columns are added to, the lambda columns set.
  template <class Jy>
  double Row(const double* x, int i, Jy&& jy) const {
    double r = 0.0;
    for (int c = 0; c < nc; ++c) {
      const double l_n = x[ln + c], l_t = x[lt + c];
      r -= normal[c][i].value * l_n + tangent[c][i].value * l_t;
      for (int a = 0; a < nq; ++a) jy(i, q1 + a) -= normal[c][i].grad[a] * l_n + tangent[c][i].grad[a] * l_t;
      jy(i, ln + c) = -normal[c][i].value;
      jy(i, lt + c) = -tangent[c][i].value;
    }
    return r;
  }
  /// Adds the Hessian of omega^T (the term) to H (n x n): the (q1, q1) block and the
  /// (q1, lambda) cross terms (needs Q of order 2).
  void AddHessian(const double* x, const double* omega, int n, double* H) const {
    double packed[Q::kPacked] = {};
    for (int i = 0; i < nq; ++i)
      for (int c = 0; c < nc; ++c) {
        const double sn = omega[i] * x[ln + c], st = omega[i] * x[lt + c];
        for (int k = 0; k < Q::kPacked; ++k) packed[k] -= sn * normal[c][i].hess[k] + st * tangent[c][i].hess[k];
      }
    for (int a = 0; a < nq; ++a)
      for (int b = a; b < nq; ++b) AddSymmetric(H, n, q1 + a, q1 + b, packed[Q::PackedIndex(a, b)]);
    for (int a = 0; a < nq; ++a)
      for (int c = 0; c < nc; ++c) {
        double sn = 0.0, st = 0.0;
        for (int i = 0; i < nq; ++i) {
          sn += omega[i] * normal[c][i].grad[a];
          st += omega[i] * tangent[c][i].grad[a];
        }
        AddSymmetric(H, n, q1 + a, ln + c, -sn);
        AddSymmetric(H, n, q1 + a, lt + c, -st);
      }
  }
};

}  // namespace cito_blocks_detail

/// @brief Velocity level of Stewart–Trinkle time stepping (59.2.2), nq rows:
///   M(q_k)(v_{k+1} - v_k) - h_s (B u_k - h(q_k, v_k)) - sum_c J_c(q_{k+1})^T (n_c lambda_n,c + t_c lambda_t,c)
/// with the contact frame (n_c, t_c) of the closest terrain feature at the contact's position
/// at q_{k+1}: the impulse acts where phi(q_{k+1}) and its complementarity are evaluated
/// (Posa 2014, 59.4.1). In the frame at q_k, a foot that reaches a wall within the step
/// would be pushed along the ground's normal, up, by a wall it does not press.
/// Local variables: q_k (nq), v_k (nq), v_{k+1} (nq), u_k (nu), lambda_n (nc), lambda_t (nc),
/// q_{k+1} (nq).
/// Impulses, not forces: lambda = h_s f for sustained contact (h_s = dt > 0).
///
/// Derivatives (jet models). With d = v_{k+1} - v_k, q = q_k, q' = q_{k+1} and the contact
/// directions N_c = J_c^T n_c, T_c = J_c^T t_c (functions of q'), the residual is
///   y = M(q) d + h_s h(q, v_k) - h_s B u - sum_c (N_c(q') lambda_n,c + T_c(q') lambda_t,c),
/// affine in (v_{k+1}, u, lambda), and M d + h_s h = h_s tau(q, v_k) for the inverse dynamics
/// tau = M(q) a + h(q, v) at the acceleration a = d / h_s. Jets differentiate tau over
/// (q, v_k) with a held fixed (one RNEA pass), M over q, and N_c, T_c over q'; the
/// dependence of a on (v_k, v_{k+1}) is added by hand:
///   dy/d(q, v_k) = h_s tau' - (0, M),  dy/dq' = - sum_c (N_c' lambda_n,c + T_c' lambda_t,c),
///   dy/dv_{k+1} = M,  dy/du = -h_s B,  dy/dlambda_n,c = -N_c,  dy/dlambda_t,c = -T_c;
/// and for L = w^T y, with psi = h_s w^T tau, phi = -sum_c w^T (N_c lambda_n,c + T_c lambda_t,c),
/// r = M w (M is symmetric), n_c = w^T N_c, t_c = w^T T_c:
///   H_((q,v_k),(q,v_k)) = psi'',  H_(q',q') = phi'',  H_(q,v_k) -= r',  H_(q,v_{k+1}) = r',
///   H_(q',lambda_n,c) = -n_c',  H_(q',lambda_t,c) = -t_c',  others 0.
/// That is one 2nq-direction jet and a few nq-direction ones instead of a jet over all
/// 3nq + nu + 2nc locals (bench/hessian_blocks.cc: ~30x faster Hessian for the hopper).
struct TimeSteppingDynamics {
  const ContactModel* model;
  const Terrain* terrain;
  Eigen::MatrixXd B;
  double dt;

  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    const int nq = model->nq(), nu = model->nu(), nc = model->num_contacts();
    const T* q = x;
    const T* v0 = x + nq;
    const T* v1 = x + 2 * nq;
    const T* u = x + 3 * nq;
    const T* ln = u + nu;
    const T* lt = ln + nc;
    const T* q1 = lt + nc;
    thread_local MatX<T> M;  // per-thread scratch: no allocation per call
    thread_local VecX<T> h;
    model->MassMatrix(q, M);
    model->Bias(q, v0, h);
    for (int i = 0; i < nq; ++i) {
      T r = dt * h[i];
      for (int j = 0; j < nq; ++j) r += M(i, j) * (v1[j] - v0[j]);
      for (int a = 0; a < nu; ++a)
        if (B(i, a) != 0.0) r -= dt * B(i, a) * u[a];
      y[i] = r;
    }
    cito_blocks_detail::SubtractContactImpulses(*model, *terrain, q1, ln, lt, y);
  }

  bool Jacobian(const double* x, double* y, double* J) const {
    return VisitJetModel(model, [&](const auto& m) { StructuredJacobian(m, x, y, J); });
  }
  bool Hessian(const double* x, const double* w, double* H) const {
    return VisitJetModel(model, [&](const auto& m) { StructuredHessian(m, x, w, H); });
  }

 private:
  // tau(q, v_k) at a = (v_{k+1} - v_k) / h_s as jets over (q, v_k); see the class comment.
  template <class Model, class X>
  void InverseDynamicsJets(const Model& m, const double* x, VecX<X>& tau) const {
    constexpr int nq = Model::kNq;
    X qv[2 * nq], a[nq];
    cito_blocks_detail::SeedJets(x, 2 * nq, qv);
    for (int j = 0; j < nq; ++j) a[j] = (x[2 * nq + j] - x[nq + j]) / dt;
    m.template InverseDynamicsT<X>(qv, qv + nq, a, tau);
  }

  // y and dy/dx from tau (Jet<2 nq, 1>), M (double), N_c and T_c (Jet<nq, 1>).
  template <class Model>
  void StructuredJacobian(const Model& m, const double* x, double* y, double* J) const {
    constexpr int nq = Model::kNq, nu = Model::kNu, nc = Model::kNc;
    using Q = Jet<nq, 1>;
    const double* u = x + 3 * nq;
    const int q1 = 3 * nq + nu + 2 * nc;  // column of q_{k+1}
    thread_local VecX<Jet<2 * nq, 1>> tau;  // per-thread scratch: no allocation per call
    thread_local MatX<double> M;
    InverseDynamicsJets(m, x, tau);
    m.template MassMatrixT<double>(x, M);
    const cito_blocks_detail::ContactImpulseJets<Q, nq, nc> impulse(m, *terrain, x, q1, 3 * nq + nu, 3 * nq + nu + nc);
    // Columns: q [0, nq), v_k [nq, 2nq), v_{k+1} [2nq, 3nq), u, lambda_n, lambda_t, q_{k+1}.
    auto Jy = [&](int i, int col) -> double& { return J[i + col * nq]; };
    for (int i = 0; i < nq; ++i) {
      double r = dt * tau[i].value;
      for (int a = 0; a < 2 * nq; ++a) Jy(i, a) = dt * tau[i].grad[a];
      for (int j = 0; j < nq; ++j) {
        Jy(i, nq + j) -= M(i, j);
        Jy(i, 2 * nq + j) = M(i, j);
        Jy(i, q1 + j) = 0.0;
      }
      for (int a = 0; a < nu; ++a) {
        if (B(i, a) != 0.0) r -= dt * B(i, a) * u[a];
        Jy(i, 3 * nq + a) = -dt * B(i, a);
      }
      y[i] = r + impulse.Row(x, i, Jy);
    }
  }

  // d^2 (w^T y) / dx^2 from tau (Jet<2 nq, 2>), M (Jet<nq, 1>), N_c and T_c (Jet<nq, 2>).
  template <class Model>
  void StructuredHessian(const Model& m, const double* x, const double* w, double* H) const {
    constexpr int nq = Model::kNq, nu = Model::kNu, nc = Model::kNc, n = 4 * nq + nu + 2 * nc;
    constexpr int q1 = 3 * nq + nu + 2 * nc;  // column of q_{k+1}
    using X = Jet<2 * nq, 2>;
    using Q = Jet<nq, 2>;
    using Q1 = Jet<nq, 1>;
    using cito_blocks_detail::AddSymmetric;
    thread_local VecX<X> tau;  // per-thread scratch: no allocation per call
    thread_local MatX<Q1> M;
    InverseDynamicsJets(m, x, tau);
    Q1 qk[nq];
    cito_blocks_detail::SeedJets(x, nq, qk);
    m.template MassMatrixT<Q1>(qk, M);
    std::fill(H, H + n * n, 0.0);
    double psi[X::kPacked] = {};  // packed over (q, v_k)
    for (int i = 0; i < nq; ++i) {
      const double s = dt * w[i];
      for (int k = 0; k < X::kPacked; ++k) psi[k] += s * tau[i].hess[k];
    }
    for (int a = 0; a < 2 * nq; ++a)
      for (int b = a; b < 2 * nq; ++b) AddSymmetric(H, n, a, b, psi[X::PackedIndex(a, b)]);
    cito_blocks_detail::ContactImpulseJets<Q, nq, nc>(m, *terrain, x, q1, 3 * nq + nu, 3 * nq + nu + nc)
        .AddHessian(x, w, n, H);
    // Cross terms of M's gradient with the velocities, which enter linearly.
    for (int a = 0; a < nq; ++a)
      for (int j = 0; j < nq; ++j) {
        double r = 0.0;
        for (int i = 0; i < nq; ++i) r += w[i] * M(i, j).grad[a];
        AddSymmetric(H, n, a, nq + j, -r);
        AddSymmetric(H, n, a, 2 * nq + j, r);
      }
  }
};

/// @brief Discrete Euler–Lagrange equations of the midpoint variational integrator (59.5),
/// in position–momentum form (Marsden & West 2001, §3.2), nq rows each side:
///   start: M(q_k) v_k + D1 L_d + (h/2) B u_k + sum_c J_c(q_{k+1})^T (n_c lambda_n,c + t_c lambda_t,c) = 0
///   end:   M(q_{k+1}) v_{k+1} - D2 L_d - (h/2) B u_k = 0
/// with the midpoint discrete Lagrangian L_d(q_k, q_{k+1}) = h L(qm, vm), qm = (q_k + q_{k+1})/2,
/// vm = (q_{k+1} - q_k)/h, L = 1/2 v^T M(q) v - V(q), so D1 L_d = (h/2) L_q - L_v and
/// D2 L_d = (h/2) L_q + L_v at (qm, vm); the inputs are held over the step (discrete forces
/// (h/2) B u_k at both ends). The contact impulse lambda_k acts in the frame at the end of the
/// step, q_{k+1}, where phi and its complementarity are evaluated, and enters the equation that
/// fixes q_{k+1} (Manchester & Kuindersma 2019, 59.5.2): it is just large enough to keep
/// phi(q_{k+1}) >= 0, so contact is inelastic as in Stewart–Trinkle. (In the equation of
/// v_{k+1} instead, a positive impulse at phi = 0 could set any bounce.) v_k is the velocity
/// at knot k before lambda_k (the discrete Legendre transform p_k = M(q_k) v_k), so a simulator
/// started at (q_k, v_k) follows a free step to second order, and a flight under constant forces
/// is exact (exercise 59.5a). Local variables: start: q_k, v_k, q_{k+1}, u_k, lambda_n (nc),
/// lambda_t (nc); end: q_k, q_{k+1}, v_{k+1}, u_k.
///
/// Jet models only (VisitJetModel): L's gradient and Hessian come from Jet<2nq, 2> over
/// (qm, vm); the Hessian of w^T y needs L's third derivatives along one direction, taken as a
/// central difference of the exact Hessians (relative error ~1e-8).
struct DiscreteEulerLagrange {
  const ContactModel* model;
  const Terrain* terrain;
  Eigen::MatrixXd B;
  double dt;
  bool end;  ///< false: the start equation (fixes q_{k+1}); true: the end (fixes v_{k+1})
  /// Inputs linear over the step (locals u_k, u_{k+1} instead of u_k): the forcing is (h/2) B
  /// (u_k + u_{k+1})/2 at both ends, and the plan says "input_interpolation": "linear".
  bool linear_inputs = false;

  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    if constexpr (std::is_same_v<T, double>) {
      if (!VisitJetModel(model, [&](const auto& m) { Residual(m, x, y); }))
        throw std::logic_error("DiscreteEulerLagrange: needs a jet model");
    } else {
      throw std::logic_error("DiscreteEulerLagrange: needs a jet model (no generic AD path)");
    }
  }

  bool Jacobian(const double* x, double* y, double* J) const {
    return VisitJetModel(model, [&](const auto& m) { Structured(m, x, y, J, nullptr, nullptr); });
  }
  bool Hessian(const double* x, const double* w, double* H) const {
    return VisitJetModel(model, [&](const auto& m) { Structured(m, x, nullptr, nullptr, w, H); });
  }

 private:
  // L at (qm, vm) as a Jet<2nq, Order> over z = (qm, vm): the model's LagrangianJet if it has
  // one (PlanarTreeModel: one kinematics pass on jets over qm), else its energies on the jet.
  template <int Order, class Model>
  static Jet<2 * Model::kNq, Order> Lagrangian(const Model& m, const double* z) {
    constexpr int nq = Model::kNq;
    if constexpr (requires { m.template LagrangianJet<Order>(z); }) {
      return m.template LagrangianJet<Order>(z);
    } else {
      using Z = Jet<2 * nq, Order>;
      Z zj[2 * nq];
      cito_blocks_detail::SeedJets(z, 2 * nq, zj);
      return m.template KineticEnergyT<Z>(zj, zj + nq) - m.template PotentialEnergyT<Z>(zj);
    }
  }

  // y alone (Ipopt's constraint values, validation): L's gradient from first-order jets, no
  // Jacobian.
  template <class Model>
  void Residual(const Model& m, const double* x, double* y) const {
    constexpr int nq = Model::kNq, nu = Model::kNu, nc = Model::kNc;
    const int iq0 = 0, iq1 = end ? nq : 2 * nq, iva = end ? 2 * nq : nq, iqa = end ? iq1 : iq0, iu = 3 * nq;
    const int iln = 3 * nq + (linear_inputs ? 2 * nu : nu), ilt = iln + nc;
    const double s = end ? -1.0 : 1.0, h = dt, input_weight = linear_inputs ? 0.5 : 1.0;
    double z[2 * nq];
    for (int i = 0; i < nq; ++i) {
      z[i] = 0.5 * (x[iq0 + i] + x[iq1 + i]);
      z[nq + i] = (x[iq1 + i] - x[iq0 + i]) / h;
    }
    const auto& L = cito_blocks_detail::LastValue<Jet<2 * nq, 1>, 2 * nq>(
        *model, z, [&](Jet<2 * nq, 1>& l) { l = Lagrangian<1>(m, z); });
    const auto& M = cito_blocks_detail::LastValue<MatX<double>, nq>(
        *model, x + iqa, [&](MatX<double>& mass) { m.template MassMatrixT<double>(x + iqa, mass); });
    // The generalized contact directions at q_{k+1} from the same jets as the Jacobian path
    // (a jet divides by multiplying with the inverse), so that both give y to the last bit.
    using Q = Jet<nq, 1>;
    std::array<std::array<Q, nq>, nc> normal{}, tangent{};
    if (!end)
      for (int c = 0; c < nc; ++c)
        cito_blocks_detail::ContactDirectionJets(m, *terrain, x + iq1, c, tangent[c].data(), normal[c].data());
    for (int i = 0; i < nq; ++i) {
      double r = 0.0;
      for (int l = 0; l < nq; ++l) r += M(i, l) * x[iva + l];
      r += -L.grad[nq + i] + s * 0.5 * h * L.grad[i];
      for (int a = 0; a < nu; ++a) {
        const double g = s * 0.5 * h * B(i, a) * input_weight;
        if (B(i, a) != 0.0) r += g * (x[iu + a] + (linear_inputs ? x[iu + nu + a] : 0.0));
      }
      if (!end)
        for (int c = 0; c < nc; ++c) r += normal[c][i].value * x[iln + c] + tangent[c][i].value * x[ilt + c];
      y[i] = r;
    }
  }

  // y and J (if y) or the Hessian H of w^T y (if w).
  template <class Model>
  void Structured(const Model& m, const double* x, double* y, double* J, const double* w, double* H) const {
    constexpr int nq = Model::kNq, nu = Model::kNu, nc = Model::kNc;
    const int iq0 = 0, iq1 = end ? nq : 2 * nq, iva = end ? 2 * nq : nq, iqa = end ? iq1 : iq0, iu = 3 * nq;
    const int nu_locals = linear_inputs ? 2 * nu : nu;
    const int iln = 3 * nq + nu_locals, ilt = iln + nc;
    const int cols = 3 * nq + nu_locals + (end ? 0 : 2 * nc);
    const double input_weight = linear_inputs ? 0.5 : 1.0;  // of u_k (and of u_{k+1})
    const bool contacts = !end;
    const double s = end ? -1.0 : 1.0, h = dt;
    using cito_blocks_detail::AddSymmetric;
    double z[2 * nq];  // (qm, vm)
    for (int i = 0; i < nq; ++i) {
      z[i] = 0.5 * (x[iq0 + i] + x[iq1 + i]);
      z[nq + i] = (x[iq1 + i] - x[iq0 + i]) / h;
    }
    // dz/d(q_k) and dz/d(q_{k+1}) per coordinate: qm gets 1/2 each, vm gets -1/h and +1/h.
    const double dq0[2] = {0.5, -1.0 / h}, dq1[2] = {0.5, 1.0 / h};
    const double* va = x + iva;
    using Z = Jet<2 * nq, 2>;
    if (y != nullptr) {
      using Q = Jet<nq, 1>;
      const auto& M = cito_blocks_detail::LastValue<MatX<Q>, nq>(*model, x + iqa, [&](MatX<Q>& mass) {
        Q qa[nq];
        cito_blocks_detail::SeedJets(x + iqa, nq, qa);
        m.template MassMatrixT<Q>(qa, mass);
      });
      const auto& L = cito_blocks_detail::LastValue<Z, 2 * nq>(*model, z, [&](Z& l) { l = Lagrangian<2>(m, z); });
      std::array<std::array<Q, nq>, nc> normal{}, tangent{};
      if (contacts)
        for (int c = 0; c < nc; ++c)
          cito_blocks_detail::ContactDirectionJets(m, *terrain, x + iq1, c, tangent[c].data(), normal[c].data());
      std::fill(J, J + nq * cols, 0.0);
      auto Jy = [&](int i, int col) -> double& { return J[i + col * nq]; };
      for (int i = 0; i < nq; ++i) {
        double r = 0.0;
        for (int l = 0; l < nq; ++l) {
          r += M(i, l).value * va[l];
          Jy(i, iva + l) += M(i, l).value;
          for (int a = 0; a < nq; ++a) Jy(i, iqa + a) += M(i, l).grad[a] * va[l];
        }
        // -L_v + s (h/2) L_q: row i is the z-gradient entries (nq + i) and i.
        r += -L.grad[nq + i] + s * 0.5 * h * L.grad[i];
        for (int mz = 0; mz < 2 * nq; ++mz) {
          const double d = -L.hess[Z::PackedIndex(std::min(nq + i, mz), std::max(nq + i, mz))] +
                           s * 0.5 * h * L.hess[Z::PackedIndex(std::min(i, mz), std::max(i, mz))];
          const int coord = mz % nq, part = mz / nq;  // part 0: qm, 1: vm
          Jy(i, iq0 + coord) += d * dq0[part];
          Jy(i, iq1 + coord) += d * dq1[part];
        }
        for (int a = 0; a < nu; ++a) {
          const double g = s * 0.5 * h * B(i, a) * input_weight;
          if (B(i, a) != 0.0) r += g * (x[iu + a] + (linear_inputs ? x[iu + nu + a] : 0.0));
          Jy(i, iu + a) = g;
          if (linear_inputs) Jy(i, iu + nu + a) = g;
        }
        if (contacts)
          for (int c = 0; c < nc; ++c) {
            r += normal[c][i].value * x[iln + c] + tangent[c][i].value * x[ilt + c];
            for (int a = 0; a < nq; ++a)
              Jy(i, iq1 + a) += normal[c][i].grad[a] * x[iln + c] + tangent[c][i].grad[a] * x[ilt + c];
            Jy(i, iln + c) = normal[c][i].value;
            Jy(i, ilt + c) = tangent[c][i].value;
          }
        y[i] = r;
      }
      return;
    }
    // Hessian of w^T y.
    std::fill(H, H + cols * cols, 0.0);
    // 1. w^T M(q_a) v_a: (q_a, q_a) from Jet<nq, 2>, (q_a, v_a) from the first derivatives.
    {
      using Q2 = Jet<nq, 2>;
      const auto& M2 = cito_blocks_detail::LastValue<MatX<Q2>, nq>(*model, x + iqa, [&](MatX<Q2>& mass) {
        Q2 qa[nq];
        cito_blocks_detail::SeedJets(x + iqa, nq, qa);
        m.template MassMatrixT<Q2>(qa, mass);
      });
      for (int i = 0; i < nq; ++i)
        for (int l = 0; l < nq; ++l) {
          const double wv = w[i] * va[l];
          for (int a = 0; a < nq; ++a) {
            for (int b = a; b < nq; ++b) AddSymmetric(H, cols, iqa + a, iqa + b, wv * M2(i, l).hess[Q2::PackedIndex(a, b)]);
            AddSymmetric(H, cols, iqa + a, iva + l, w[i] * M2(i, l).grad[a]);
          }
        }
    }
    // 2. phi(z) = w^T (-L_v + s h/2 L_q) = grad L . d with d = (s h/2 w, -w): its z-Hessian is
    // the third derivative of L along d, a central difference of exact Hessians.
    {
      double d[2 * nq], zp[2 * nq], zm[2 * nq], dn = 0.0;
      for (int i = 0; i < nq; ++i) {
        d[i] = s * 0.5 * h * w[i];
        d[nq + i] = -w[i];
      }
      for (double e : d) dn = std::max(dn, std::abs(e));
      if (dn > 0.0) {
        const double eps = 1e-4 / dn;
        for (int k = 0; k < 2 * nq; ++k) {
          zp[k] = z[k] + eps * d[k];
          zm[k] = z[k] - eps * d[k];
        }
        const Z Lp = Lagrangian<2>(m, zp), Lm = Lagrangian<2>(m, zm);
        for (int a = 0; a < 2 * nq; ++a)
          for (int b = 0; b < 2 * nq; ++b) {
            const int k = Z::PackedIndex(std::min(a, b), std::max(a, b));
            const double hz = (Lp.hess[k] - Lm.hess[k]) / (2.0 * eps);
            // Map z-coordinates a, b to the locals q_k, q_{k+1}.
            const int ca = a % nq, pa = a / nq, cb = b % nq, pb = b / nq;
            H[(iq0 + ca) + (iq0 + cb) * cols] += hz * dq0[pa] * dq0[pb];
            H[(iq0 + ca) + (iq1 + cb) * cols] += hz * dq0[pa] * dq1[pb];
            H[(iq1 + ca) + (iq0 + cb) * cols] += hz * dq1[pa] * dq0[pb];
            H[(iq1 + ca) + (iq1 + cb) * cols] += hz * dq1[pa] * dq1[pb];
          }
      }
    }
    // 3. The start's contact impulses: as TimeSteppingDynamics with the opposite sign (jets of
    // N_c, T_c over q_{k+1}).
    if (contacts) {
      using Q = Jet<nq, 2>;
      std::array<std::array<Q, nq>, nc> normal{}, tangent{};
      for (int c = 0; c < nc; ++c)
        cito_blocks_detail::ContactDirectionJets(m, *terrain, x + iq1, c, tangent[c].data(), normal[c].data());
      for (int c = 0; c < nc; ++c) {
        const double ln = x[iln + c], lt = x[ilt + c];
        for (int a = 0; a < nq; ++a) {
          double sn = 0.0, st = 0.0;
          for (int i = 0; i < nq; ++i) {
            sn += w[i] * normal[c][i].grad[a];
            st += w[i] * tangent[c][i].grad[a];
            for (int b = a; b < nq; ++b)
              AddSymmetric(H, cols, iq1 + a, iq1 + b,
                           w[i] * (ln * normal[c][i].hess[Q::PackedIndex(a, b)] +
                                   lt * tangent[c][i].hess[Q::PackedIndex(a, b)]));
          }
          AddSymmetric(H, cols, iq1 + a, iln + c, sn);
          AddSymmetric(H, cols, iq1 + a, ilt + c, st);
        }
      }
    }
  }
};

/// @brief Position level of semi-implicit Euler, nq rows: q_{k+1} - q_k - h_s v_{k+1}.
/// Local variables: q_k (nq), q_{k+1} (nq), v_{k+1} (nq).
struct SemiImplicitEuler {
  static constexpr bool kAffine = true;
  int nq;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    for (int i = 0; i < nq; ++i) y[i] = x[nq + i] - x[i] - dt * x[2 * nq + i];
  }
};

/// @brief Shared plumbing of the scalar functions of q alone (ContactDistance,
/// ContactAbscissa): the generic model path for AD, and exact derivatives from
/// jets over q through cito_blocks_detail. Derived provides `model` and `Eval`.
template <class Derived>
struct ConfigurationFunction {
  template <ContactModelScalar T>
  void operator()(const T* q, T* y) const {
    self().Eval(*self().model, q, y);
  }
  bool Jacobian(const double* q, double* y, double* J) const {
    return cito_blocks_detail::ConfigurationJacobian(self(), q, y, J);
  }
  bool Hessian(const double* q, const double* w, double* H) const {
    return cito_blocks_detail::ConfigurationHessian(self(), q, w, H);
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};

/// @brief Gap phi_c(q) of contact c to the terrain (59.2.1 non-penetration): the exact
/// distance of its centre to the terrain minus its radius (terrain.h).
/// Local variables: q (nq). One row.
struct ContactDistance : ConfigurationFunction<ContactDistance> {
  ContactDistance(const ContactModel* m, const Terrain* t, int c) : model(m), terrain(t), contact(c) {}
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  template <class Model, class T>
  void Eval(const Model& m, const T* q, T* y) const {
    T p[2];
    cito_blocks_detail::ContactPoint(m, q, contact, p);
    y[0] = terrain->Distance(p[0], p[1]) - m.contact_radius(contact);
  }
};

/// @brief Gap of contact or collision point c at a configuration inside a step, an affine
/// combination of blocks of nq local variables: phi_c(sum_b a_b x_b). Plain inequality rows:
/// non-penetration without force between knots.
///  - Linear (SweptDistance): q_s = (1 - s) q_k + s q_{k+1}, so that a foot or a leg cannot pass
///    through a corner between knots (knots 0.05 s apart while a foot moves 0.2-0.3 m).
///    Locals: q_k, q_{k+1}.
///  - Quadratic (PostImpulsePath): q_s = q_k + s h w_k + s^2 (q_{k+1} - q_k - h w_k), the motion
///    under a constant acceleration that leaves q_k with the post-impulse velocity w_k and
///    reaches q_{k+1}; the variational knots alone let a lift-off foot, on the ground at q_k with
///    no impulse and moving down, dip into the ground within the step (PostImpulseVelocity).
///    Locals: q_k, q_{k+1}, w_k.
///
/// Derivatives (jet models): with g, G the gradient and Hessian of phi at q_s (ContactDistance's
/// jets), dy/dx_b = a_b g and H_(b, b') = a_b a_b' G.
struct PathDistance {
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  std::array<double, 3> a{};  ///< weights of the local blocks
  int blocks = 2;

  static PathDistance Linear(const ContactModel* m, const Terrain* t, int c, double s) {
    return {m, t, c, {1.0 - s, s, 0.0}, 2};
  }
  static PathDistance Quadratic(const ContactModel* m, const Terrain* t, int c, double s, double h) {
    return {m, t, c, {1.0 - s * s, s * s, h * (s - s * s)}, 3};
  }

  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    thread_local VecX<T> q;  // per-thread scratch: no allocation per call
    q.resize(model->nq());
    Combine(x, q.data());
    ContactDistance{model, terrain, contact}(q.data(), y);
  }

  bool Jacobian(const double* x, double* y, double* J) const {
    const int nq = model->nq();
    double q[kMaxLocalVars], g[kMaxLocalVars];
    Combine(x, q);
    if (!ContactDistance{model, terrain, contact}.Jacobian(q, y, g)) return false;
    for (int b = 0; b < blocks; ++b)
      for (int i = 0; i < nq; ++i) J[b * nq + i] = a[b] * g[i];
    return true;
  }

  bool Hessian(const double* x, const double* w, double* H) const {
    const int nq = model->nq(), n = blocks * nq;
    double q[kMaxLocalVars], G[kMaxLocalVars * kMaxLocalVars];
    Combine(x, q);
    if (!ContactDistance{model, terrain, contact}.Hessian(q, w, G)) return false;
    for (int bi = 0; bi < blocks; ++bi)
      for (int bj = 0; bj < blocks; ++bj)
        for (int i = 0; i < nq; ++i)
          for (int j = 0; j < nq; ++j) H[(bi * nq + i) + (bj * nq + j) * n] = a[bi] * a[bj] * G[i + j * nq];
    return true;
  }

 private:
  template <class T>
  void Combine(const T* x, T* q) const {
    const int nq = model->nq();
    for (int i = 0; i < nq; ++i) {
      T v = a[0] * x[i];
      for (int b = 1; b < blocks; ++b) v += a[b] * x[b * nq + i];
      q[i] = v;
    }
  }
};

/// @brief The velocity just after knot k's contact impulse, w_k (nq rows):
///   M(q_k) (w_k - v_k) - sum_c J_c(q_{k+1})^T (n_c lambda_n,c + t_c lambda_t,c) = 0,
/// with the impulse in the frame at q_{k+1}, as in DiscreteEulerLagrange. The variational knot
/// velocity v_k is the one before the impulse (a foot pushed down reads metres per second into
/// the ground); w_k is the rate at which the step leaves q_k, the start of PostImpulsePath.
/// Local variables: q_k (nq), v_k (nq), w_k (nq), lambda_n (nc), lambda_t (nc), q_{k+1} (nq).
///
/// Derivatives (jet models): y is affine in (v_k, w_k, lambda); with d = w_k - v_k and
/// N_c = J_c^T n_c, T_c = J_c^T t_c (functions of q_{k+1}):
///   dy/dq_k = (dM d), dy/dv_k = -M, dy/dw_k = M, dy/dlambda_n,c = -N_c, dy/dlambda_t,c = -T_c,
///   dy/dq_{k+1} = -sum_c (N_c' lambda_n,c + T_c' lambda_t,c);
/// for L = omega^T y: H_(q_k,q_k) = omega^T (M'' d), H_(q_k, w_k) = omega^T M' = -H_(q_k, v_k),
///   H_(q_{k+1}, q_{k+1}) = -sum_c omega^T (N_c'' lambda_n,c + T_c'' lambda_t,c),
///   H_(q_{k+1}, lambda_n,c) = -omega^T N_c', H_(q_{k+1}, lambda_t,c) = -omega^T T_c'.
struct PostImpulseVelocity {
  const ContactModel* model;
  const Terrain* terrain;

  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    const int nq = model->nq(), nc = model->num_contacts();
    const T *q = x, *v = x + nq, *w = x + 2 * nq, *ln = x + 3 * nq, *lt = ln + nc, *q1 = lt + nc;
    thread_local MatX<T> M;  // per-thread scratch: no allocation per call
    model->MassMatrix(q, M);
    for (int i = 0; i < nq; ++i) {
      T r = T(0.0);
      for (int j = 0; j < nq; ++j) r += M(i, j) * (w[j] - v[j]);
      y[i] = r;
    }
    cito_blocks_detail::SubtractContactImpulses(*model, *terrain, q1, ln, lt, y);
  }

  bool Jacobian(const double* x, double* y, double* J) const {
    return VisitJetModel(model, [&](const auto& m) { StructuredJacobian(m, x, y, J); });
  }
  bool Hessian(const double* x, const double* w, double* H) const {
    return VisitJetModel(model, [&](const auto& m) { StructuredHessian(m, x, w, H); });
  }

 private:
  template <class Model>
  void StructuredJacobian(const Model& m, const double* x, double* y, double* J) const {
    constexpr int nq = Model::kNq, nc = Model::kNc, q1 = 3 * nq + 2 * nc;
    using Q = Jet<nq, 1>;
    const double *v = x + nq, *w = x + 2 * nq;
    Q qj[nq];
    cito_blocks_detail::SeedJets(x, nq, qj);
    thread_local MatX<Q> M;  // per-thread scratch: no allocation per call
    m.template MassMatrixT<Q>(qj, M);
    const cito_blocks_detail::ContactImpulseJets<Q, nq, nc> impulse(m, *terrain, x, q1, 3 * nq, 3 * nq + nc);
    auto Jy = [&](int i, int col) -> double& { return J[i + col * nq]; };
    for (int i = 0; i < nq; ++i) {
      double r = 0.0;
      for (int a = 0; a < nq; ++a) {
        double dq = 0.0;
        for (int j = 0; j < nq; ++j) dq += M(i, j).grad[a] * (w[j] - v[j]);
        Jy(i, a) = dq;
        Jy(i, q1 + a) = 0.0;
      }
      for (int j = 0; j < nq; ++j) {
        r += M(i, j).value * (w[j] - v[j]);
        Jy(i, nq + j) = -M(i, j).value;
        Jy(i, 2 * nq + j) = M(i, j).value;
      }
      y[i] = r + impulse.Row(x, i, Jy);
    }
  }

  template <class Model>
  void StructuredHessian(const Model& m, const double* x, const double* omega, double* H) const {
    constexpr int nq = Model::kNq, nc = Model::kNc, n = 4 * nq + 2 * nc, q1 = 3 * nq + 2 * nc;
    using Q = Jet<nq, 2>;
    using cito_blocks_detail::AddSymmetric;
    const double *v = x + nq, *w = x + 2 * nq;
    Q qj[nq];
    cito_blocks_detail::SeedJets(x, nq, qj);
    thread_local MatX<Q> M;  // per-thread scratch: no allocation per call
    m.template MassMatrixT<Q>(qj, M);
    std::fill(H, H + n * n, 0.0);
    double mass[Q::kPacked] = {};
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < nq; ++j) {
        const double s = omega[i] * (w[j] - v[j]);
        for (int k = 0; k < Q::kPacked; ++k) mass[k] += s * M(i, j).hess[k];
      }
    for (int a = 0; a < nq; ++a)
      for (int b = a; b < nq; ++b) AddSymmetric(H, n, a, b, mass[Q::PackedIndex(a, b)]);
    cito_blocks_detail::ContactImpulseJets<Q, nq, nc>(m, *terrain, x, q1, 3 * nq, 3 * nq + nc).AddHessian(x, omega, n, H);
    for (int a = 0; a < nq; ++a)
      for (int j = 0; j < nq; ++j) {
        double r = 0.0;
        for (int i = 0; i < nq; ++i) r += omega[i] * M(i, j).grad[a];
        AddSymmetric(H, n, a, nq + j, -r);
        AddSymmetric(H, n, a, 2 * nq + j, r);
      }
  }
};

/// @brief The touchdown gap of contact c: phi(q_k) - s, with s >= 0 the touchdown excess;
/// bounded above by h v_max it makes s >= phi(q_k) - h v_max, and the contact pair drives s to
/// 0 while lambda_k > 0: the contact closed at most h v_max of gap within the step, i.e. it
/// arrived no faster than v_max. Local variables: q_k (nq), s. One row.
struct TouchdownGap {
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    ContactDistance{model, terrain, contact}(x, y);
    y[0] -= x[model->nq()];
  }
  bool Jacobian(const double* x, double* y, double* J) const {
    if (!ContactDistance{model, terrain, contact}.Jacobian(x, y, J)) return false;
    y[0] -= x[model->nq()];
    J[model->nq()] = -1.0;
    return true;
  }
  bool Hessian(const double* x, const double* w, double* H) const {
    const int nq = model->nq(), n = nq + 1;
    double G[kMaxLocalVars * kMaxLocalVars];
    if (!ContactDistance{model, terrain, contact}.Hessian(x, w, G)) return false;
    std::fill(H, H + n * n, 0.0);
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < nq; ++j) H[i + j * n] = G[i + j * nq];
    return true;
  }
};

/// @brief Tangential velocity of contact c plus a friction multiplier:
///   zeta + sign * t_c(q) . J_c(q) v   (the "sliding" side of the friction pairs).
/// Local variables: q (nq), v (nq), zeta. One row.
///
/// Derivatives (jet models): y = zeta + sign T_c(q)^T v with T_c = J_c^T t_c (jets over q):
///   dy/dq = sign T_c'^T v,  dy/dv = sign T_c,  dy/dzeta = 1;
///   H_qq = w sign (T_c^T v)'',  H_(q,v) = w sign T_c',  others 0.
struct SlidingVelocity {
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  double sign;

  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    const int nq = model->nq();
    thread_local VecX<T> tangent;  // per-thread scratch: no allocation per call
    tangent.resize(nq);
    cito_blocks_detail::ContactDirections(*model, *terrain, x, contact, tangent.data());
    const T* v = x + nq;
    T vt = T(0.0) * x[0];
    for (int i = 0; i < nq; ++i) vt += tangent[i] * v[i];
    y[0] = x[2 * nq] + sign * vt;
  }

  bool Jacobian(const double* x, double* y, double* J) const {
    return VisitJetModel(model, [&](const auto& m) {
      constexpr int nq = std::remove_cvref_t<decltype(m)>::kNq;
      using Q = Jet<nq, 1>;
      Q tangent[nq];
      cito_blocks_detail::ContactDirectionJets(m, *terrain, x, contact, tangent);
      const double* v = x + nq;
      double vt = 0.0;
      for (int a = 0; a < nq; ++a) J[a] = 0.0;
      for (int i = 0; i < nq; ++i) {
        vt += tangent[i].value * v[i];
        for (int a = 0; a < nq; ++a) J[a] += sign * tangent[i].grad[a] * v[i];
        J[nq + i] = sign * tangent[i].value;
      }
      J[2 * nq] = 1.0;
      y[0] = x[2 * nq] + sign * vt;
    });
  }

  bool Hessian(const double* x, const double* w, double* H) const {
    return VisitJetModel(model, [&](const auto& m) {
      constexpr int nq = std::remove_cvref_t<decltype(m)>::kNq, n = 2 * nq + 1;
      using Q = Jet<nq, 2>;
      Q tangent[nq];
      cito_blocks_detail::ContactDirectionJets(m, *terrain, x, contact, tangent);
      const double* v = x + nq;
      const double s = w[0] * sign;
      std::fill(H, H + n * n, 0.0);
      for (int a = 0; a < nq; ++a) {
        for (int b = a; b < nq; ++b) {
          double hab = 0.0;
          for (int i = 0; i < nq; ++i) hab += v[i] * tangent[i].hess[Q::PackedIndex(a, b)];
          cito_blocks_detail::AddSymmetric(H, n, a, b, s * hab);
        }
        for (int i = 0; i < nq; ++i) cito_blocks_detail::AddSymmetric(H, n, a, nq + i, s * tangent[i].grad[a]);
      }
    });
  }
};

/// @brief Slip of contact c over a step, from positions, plus a friction multiplier:
///   zeta + sign * t(p_c(q_{k+1})) . (p_c(q_{k+1}) - p_c(q_k)) / h,
/// the sliding side of the friction pairs for the variational integrator. Its knot velocity is
/// the momentum before the knot's impulse (59.5), which carries half a step of forcing: a foot
/// held on the ground by a 180 N push reads 3.4 m/s there, and SlidingVelocity's J v let the
/// foot slide 5 mm per 20 ms step that MuJoCo held. The chord J(q_{k+1}) (q_{k+1} - q_k) / h
/// is only first order: a leg swinging 0.1 rad per step moves a stance foot by about
/// l dtheta^2 / 2 = 2.5 mm. The points themselves give the exact displacement (TOWR's stance:
/// the foot stays where it is). Local variables: q_{k+1} (nq), q_k (nq), zeta. One row.
struct SlipDisplacement {
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  double sign;
  double dt;

  template <class Model, class T>
  void Eval(const Model& m, const T* x, T* y) const {
    T p1[2];
    y[0] = x[2 * m.nq()] + sign * cito_blocks_detail::TangentialDisplacement(m, *terrain, x, contact, p1) / dt;
  }
  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    Eval(*model, x, y);
  }
  bool Jacobian(const double* x, double* y, double* J) const {
    return cito_blocks_detail::LocalJetJacobian<2, 1>(*this, x, y, J);
  }
  bool Hessian(const double* x, const double* w, double* H) const {
    return cito_blocks_detail::LocalJetHessian<2, 1>(*this, x, w, H);
  }
};

/// @brief Swing clearance of contact c over step k (contact.swing_clearance): a foot that moves
/// along the terrain is above it,
///   phi_c(q_{k+1}) - c d^2 / (d^2 + delta^2) >= 0,  d = t(p_c(q_{k+1})) . (p_c(q_{k+1}) - p_c(q_k)),
/// c the clearance and delta = kSwingClearanceSpeed h. A foot that stays put (d = 0) need only be
/// out of the terrain; one moving along it at 0.5 m/s is at least c/2 above it, at 1 m/s 0.8 c;
/// so a foot lands moving straight down. It is a state constraint, not a schedule: which foot
/// swings and when stays free. Without it the biped's walk (examples/biped_walk.yaml) swung its
/// feet 1-3 mm above the ground, and MuJoCo's feet, a millimetre off the plan, scuffed it.
/// Local variables: q_{k+1} (nq), q_k (nq). One row.
struct SwingClearance {
  static constexpr double kSwingClearanceSpeed = 0.5;  ///< m/s: delta = this * h
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  double clearance;
  double dt;

  template <class Model, class T>
  void Eval(const Model& m, const T* x, T* y) const {
    T p1[2];
    const T d = cito_blocks_detail::TangentialDisplacement(m, *terrain, x, contact, p1);
    const double delta = kSwingClearanceSpeed * dt;
    y[0] = terrain->Distance(p1[0], p1[1]) - m.contact_radius(contact) - clearance * d * d / (d * d + delta * delta);
  }
  template <ContactModelScalar T>
  void operator()(const T* x, T* y) const {
    Eval(*model, x, y);
  }
  bool Jacobian(const double* x, double* y, double* J) const {
    return cito_blocks_detail::LocalJetJacobian<2, 0>(*this, x, y, J);
  }
  bool Hessian(const double* x, const double* w, double* H) const {
    return cito_blocks_detail::LocalJetHessian<2, 0>(*this, x, w, H);
  }
};

/// @brief A linear form sum_i c_i x_i (friction-cone faces mu lambda_n ± lambda_t, ...).
struct LinearForm {
  static constexpr bool kAffine = true;
  Eigen::VectorXd coefficients;
  template <class T>
  void operator()(const T* x, T* y) const {
    T s = coefficients[0] * x[0];
    for (int i = 1; i < coefficients.size(); ++i) s += coefficients[i] * x[i];
    y[0] = s;
  }
};

/// @brief Weighted squares sum_i w_i (x_i - r_i)^2 (effort, goal tracking, launch cost).
struct WeightedSquares {
  Eigen::VectorXd weights, reference;
  template <class T>
  void operator()(const T* x, T* y) const {
    T s = T(0.0) * x[0];
    for (int i = 0; i < weights.size(); ++i) s += weights[i] * (x[i] - reference[i]) * (x[i] - reference[i]);
    y[0] = s;
  }
};

/// @brief Force-rate smoothing w sum_i (x_{n+i} - x_i)^2 over consecutive impulses
/// (anti-chattering, 59 troubleshooting table). Local variables: lambda_k (n), lambda_{k+1} (n).
struct ImpulseRate {
  int n;
  double weight;
  template <class T>
  void operator()(const T* x, T* y) const {
    T s = T(0.0) * x[0];
    for (int i = 0; i < n; ++i) s += weight * (x[n + i] - x[i]) * (x[n + i] - x[i]);
    y[0] = s;
  }
};

/// @brief x coordinate of contact c (for foothold regions at the last knot). Local variables: q.
struct ContactAbscissa : ConfigurationFunction<ContactAbscissa> {
  ContactAbscissa(const ContactModel* m, int c) : model(m), contact(c) {}
  const ContactModel* model;
  int contact;
  template <class Model, class T>
  void Eval(const Model& m, const T* q, T* y) const {
    T p[2];
    cito_blocks_detail::ContactPoint(m, q, contact, p);
    y[0] = p[0];
  }
};

}  // namespace footfall::cito
