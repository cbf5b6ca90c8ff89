#pragma once
/// @file stationarity.h
/// @brief MPCC stationarity at a solution (59.3.5): index sets, biactive
/// pairs, and the S/M/C type decided over the whole multiplier set of the
/// tightened NLP (TNLP).
///
/// At x* the pairs split into I_G (a = 0 < b), I_H (b = 0 < a) and the
/// biactive set I_GH (a = b = 0). The TNLP fixes a_i = 0 on I_G ∪ I_GH and
/// b_i = 0 on I_H ∪ I_GH and drops the complementarity. Its KKT conditions
///   grad f(x*) = sum_r mu_r grad g_r(x*) + sum_j zeta_j e_j
/// (mu_r >= 0 on rows active at their lower bound, <= 0 at their upper, free on
/// equalities; zeta_j likewise on the variable bounds; free on the fixed pair
/// sides) leave nu_G,i = zeta_{a_i}, nu_H,i = zeta_{b_i}. On I_GH:
///   S: nu_G, nu_H >= 0;  M: nu_G nu_H = 0 or both > 0;  C: nu_G nu_H >= 0;  W: any.
/// When MPEC-LICQ fails the multipliers are not unique, and the type of one
/// multiplier vector (e.g. Ipopt's) can be weaker than the point's. So each type
/// is decided as "does some multiplier vector satisfy the sign conditions?": a
/// sign-constrained least-squares problem min ||A y - grad f|| over the active
/// gradients A (Lawson–Hanson NNLS, an exact finite active-set method), one for S,
/// one per sign pattern of the biactive pairs for C (2^|I_GH|) and M (3^|I_GH|).
/// A type holds when the smallest residual is within the KKT tolerance.

#include <string>
#include <vector>

#include "footfall/cito/mpcc/mpcc.h"
#include "footfall/cito/nlp/solver.h"

namespace footfall::cito {

enum class StationarityType { kStrong, kMordukhovich, kClarke, kWeak, kUndecided };
/// "S", "M", "C", "W", "undecided".
std::string ToString(StationarityType t);

struct PairStationarity {
  int pair = 0;
  double a = 0.0, b = 0.0;
  char index_set = '?';  ///< 'G' (a = 0 < b), 'H' (b = 0 < a), 'B' (biactive), 'X' (not complementary)
  double nu_a = 0.0, nu_b = 0.0;  ///< from the multiplier vector that proves the reported type
};

struct StationarityReport {
  StationarityType type = StationarityType::kUndecided;  ///< the strongest type proven
  std::vector<int> biactive;  ///< indices into Mpcc::pairs()
  std::vector<PairStationarity> pairs;
  std::string detail;   ///< why undecided, or which pair limits the type
  bool tnlp_solved = false;
  Eigen::VectorXd tnlp_x;  ///< the TNLP solution (exactly complementary)
  /// How the type was decided: "multiplier set" (least squares over every multiplier vector)
  /// or "solver multipliers" (the one vector the solver returned; problems above
  /// StationarityOptions::max_dense_variables).
  std::string method;
  /// The active gradients have full column rank, so the multipliers are unique (then every
  /// method agrees). False: a set; the type was decided over it (method "multiplier set").
  bool multipliers_unique = false;
  bool uniqueness_known = false;  ///< false with "solver multipliers"
  double kkt_residual = kInf;     ///< smallest ||A y - grad f||_inf over all multipliers (W test)
};

struct StationarityOptions {
  double active_tolerance = 1e-4;      ///< |a| <= tol counts as a = 0 (AnalyzeStationarity's index sets)
  double multiplier_tolerance = 1e-6;  ///< |nu| <= tol counts as nu = 0 (solver-multiplier path)
  /// A sign pattern holds when some multiplier vector leaves a KKT residual of at most
  /// kkt_tolerance * max(1, ||grad f||_inf, the largest term |y_c| ||A_c||_inf of the W fit).
  double kkt_tolerance = 1e-6;
  /// A row or bound within this (relative to max(1, |bound|)) of its bound is active.
  double constraint_active_tolerance = 1e-6;
  /// Dense least squares up to this many variables; above, the solver's multipliers decide.
  int max_dense_variables = 400;
  /// M needs 3^|I_GH| least-squares problems, C 2^|I_GH|: above this many biactive pairs only
  /// S and W are decided (the report then says M/C were not tried).
  int max_enumerated_biactive = 8;
  /// ... and only while 3^|I_GH| * (number of variables) stays below this (each pattern is a
  /// dense least-squares problem).
  double max_enumeration_work = 2e5;
};

/// Classifies x as an MPCC stationary point: solves the TNLP from x with `solver` (Ipopt or
/// NLopt: no multipliers are needed from it), then decides the type at its solution.
StationarityReport AnalyzeStationarity(const Mpcc& mpcc, const Eigen::VectorXd& x, NlpSolver& solver,
                                       const StationarityOptions& options = {});

/// Decides the type at a point x that is already a TNLP solution (its fixed pair sides are 0
/// to within options.active_tolerance), over the multiplier set (dense; problems up to
/// options.max_dense_variables). `solver_multipliers`, if given (dim num_constraints), is used
/// instead for larger problems.
StationarityReport DecideStationarity(const Mpcc& mpcc, const Eigen::VectorXd& x,
                                      const StationarityOptions& options = {},
                                      const PrimalDual* solver_multipliers = nullptr);

/// Lawson–Hanson non-negative least squares: min ||A y - b||_2 s.t. y >= 0 (dense).
/// Returns y (dim A.cols()); `residual` (if given) receives ||A y - b||_inf.
Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                        double* residual = nullptr);

}  // namespace footfall::cito
