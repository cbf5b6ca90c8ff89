#pragma once
/// @file time_varying_lqr.h
/// @brief The referee's time-varying LQR (private to footfall_referee): shared by the planar
/// twin (referee.cc) and the quadruped's counterpart (quadruped_referee.cc), each with its own
/// step map over one plan step of MuJoCo.

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <vector>

namespace footfall::referee {

/// Time-varying LQR on a discrete map x_{k+1} = f_k(x_k, u_k) along the knots x_0..x_N:
/// A_k, B_k by central differences of f_k at (x_k, 0) (so the linearization is the simulator's,
/// with its contacts and limits, over a whole plan step, where an impact is smoothed over the
/// step rather than a switch inside a finite difference), Bryson weights Q = diag(1/scale^2),
/// R = diag(1/input_scale^2), P_N = terminal Q, and the Riccati recursion backwards:
///   K_k = (R + B^T P B)^{-1} B^T P A,  P <- Q + A^T P (A - B K).
/// Returns K_0..K_{N-1} (nu x nx): u = u_plan + K_k (x_ref - x).
template <class StepMap>
std::vector<Eigen::MatrixXd> TimeVaryingLqr(const StepMap& f, const std::vector<Eigen::VectorXd>& knots, int nu,
                                            const Eigen::VectorXd& state_scale, const Eigen::VectorXd& input_scale,
                                            double terminal) {
  const int N = static_cast<int>(knots.size()) - 1, nx = static_cast<int>(state_scale.size());
  const Eigen::MatrixXd Q = state_scale.cwiseInverse().cwiseAbs2().asDiagonal();
  const Eigen::MatrixXd R = input_scale.cwiseInverse().cwiseAbs2().asDiagonal();
  std::vector<Eigen::MatrixXd> A(N, Eigen::MatrixXd(nx, nx)), B(N, Eigen::MatrixXd(nx, nu));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nu);
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < nx; ++i) {
      const double e = 1e-2 * state_scale[i];
      Eigen::VectorXd xp = knots[k], xm = knots[k];
      xp[i] += e;
      xm[i] -= e;
      A[k].col(i) = (f(k, xp, zero) - f(k, xm, zero)) / (2 * e);
    }
    for (int a = 0; a < nu; ++a) {
      const double e = 1e-2 * input_scale[a];
      Eigen::VectorXd up = zero, um = zero;
      up[a] += e;
      um[a] -= e;
      B[k].col(a) = (f(k, knots[k], up) - f(k, knots[k], um)) / (2 * e);
    }
  }
  std::vector<Eigen::MatrixXd> K(N);
  Eigen::MatrixXd P = terminal * Q;
  for (int k = N - 1; k >= 0; --k) {
    const Eigen::MatrixXd BtP = B[k].transpose() * P;
    K[k] = (R + BtP * B[k]).ldlt().solve(BtP * A[k]);
    P = Q + A[k].transpose() * P * (A[k] - B[k] * K[k]);
    P = (0.5 * (P + P.transpose())).eval();
  }
  return K;
}

}  // namespace footfall::referee
