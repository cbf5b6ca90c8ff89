#pragma once
/// @file cito_blocks.h
/// @brief The constraint and cost functors of the CITO transcription, one
/// physical idea each. Every functor is `template <class T> operator()(x, y)`
/// over its local variables, in the documented order, and is differentiated
/// by AutoDiffFunction (first and second order).

#include <Eigen/Core>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/terrain.h"

namespace footfall::cito {

/// @brief Velocity level of Stewart–Trinkle time stepping (59.2.2), nq rows:
///   M(q_k)(v_{k+1} - v_k) - h_s (B u_k - h(q_k, v_k)) - sum_c J_c(q_k)^T (n_c lambda_n,c + t_c lambda_t,c)
/// Local variables: q_k (nq), v_k (nq), v_{k+1} (nq), u_k (nu), lambda_n (nc), lambda_t (nc).
/// Impulses, not forces: lambda = h_s f for sustained contact.
struct TimeSteppingDynamics {
  const ContactModel* model;
  const Terrain* terrain;
  Eigen::MatrixXd B;
  double dt;

  template <class T>
  void operator()(const T* x, T* y) const {
    const int nq = model->nq(), nu = model->nu(), nc = model->num_contacts();
    const T* q = x;
    const T* v0 = x + nq;
    const T* v1 = x + 2 * nq;
    const T* u = x + 3 * nq;
    const T* ln = u + nu;
    const T* lt = ln + nc;
    MatX<T> M;
    VecX<T> h;
    model->MassMatrix(q, M);
    model->Bias(q, v0, h);
    for (int i = 0; i < nq; ++i) {
      T r = dt * h[i];
      for (int j = 0; j < nq; ++j) r += M(i, j) * (v1[j] - v0[j]);
      for (int a = 0; a < nu; ++a)
        if (B(i, a) != 0.0) r -= dt * B(i, a) * u[a];
      y[i] = r;
    }
    Eigen::Matrix<T, 2, Eigen::Dynamic> J;
    for (int c = 0; c < nc; ++c) {
      T p[2], nx, nz, tx, tz;
      model->ContactPoint(q, c, p);
      model->ContactJacobian(q, c, J);
      terrain->Frame(p[0], nx, nz, tx, tz);
      const T fx = nx * ln[c] + tx * lt[c];
      const T fz = nz * ln[c] + tz * lt[c];
      for (int i = 0; i < nq; ++i) y[i] -= J(0, i) * fx + J(1, i) * fz;
    }
  }
};

/// @brief Position level of semi-implicit Euler, nq rows: q_{k+1} - q_k - h_s v_{k+1}.
/// Local variables: q_k (nq), q_{k+1} (nq), v_{k+1} (nq).
struct SemiImplicitEuler {
  int nq;
  double dt;
  template <class T>
  void operator()(const T* x, T* y) const {
    for (int i = 0; i < nq; ++i) y[i] = x[nq + i] - x[i] - dt * x[2 * nq + i];
  }
};

/// @brief Signed distance phi_c(q) of contact c to the terrain (59.2.1 non-penetration).
/// Local variables: q (nq). One row.
struct ContactDistance {
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  template <class T>
  void operator()(const T* q, T* y) const {
    T p[2];
    model->ContactPoint(q, contact, p);
    y[0] = terrain->SignedDistance(p[0], p[1]);
  }
};

/// @brief Tangential velocity of contact c plus a friction multiplier:
///   zeta + sign * t_c(q) . J_c(q) v   (the "sliding" side of the friction pairs).
/// Local variables: q (nq), v (nq), zeta. One row.
struct SlidingVelocity {
  const ContactModel* model;
  const Terrain* terrain;
  int contact;
  double sign;
  template <class T>
  void operator()(const T* x, T* y) const {
    const int nq = model->nq();
    const T* q = x;
    const T* v = x + nq;
    T p[2], nx, nz, tx, tz;
    model->ContactPoint(q, contact, p);
    Eigen::Matrix<T, 2, Eigen::Dynamic> J;
    model->ContactJacobian(q, contact, J);
    terrain->Frame(p[0], nx, nz, tx, tz);
    T vt = T(0.0) * x[0];
    for (int i = 0; i < nq; ++i) vt += (tx * J(0, i) + tz * J(1, i)) * v[i];
    y[0] = x[2 * nq] + sign * vt;
  }
};

/// @brief A linear form sum_i c_i x_i (friction-cone faces mu lambda_n ± lambda_t, ...).
struct LinearForm {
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
struct ContactAbscissa {
  const ContactModel* model;
  int contact;
  template <class T>
  void operator()(const T* q, T* y) const {
    T p[2];
    model->ContactPoint(q, contact, p);
    y[0] = p[0];
  }
};

}  // namespace footfall::cito
