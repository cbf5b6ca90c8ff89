#pragma once
/// @file solver.h
/// @brief NLP solver backends (Ipopt, NLopt) behind one interface.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

#include "footfall/cito/nlp/problem.h"

namespace footfall::cito {

/// The fixed set of outcomes every solve reports.
enum class SolveStatus { kSolved, kAcceptable, kInfeasible, kMaxIter, kDiverged, kError };
std::string ToString(SolveStatus s);
/// True for kSolved and kAcceptable.
inline bool Succeeded(SolveStatus s) { return s == SolveStatus::kSolved || s == SolveStatus::kAcceptable; }

/// One iteration as seen by a progress callback.
struct IterationInfo {
  int iteration = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;
  double dual_infeasibility = 0.0;
  const double* x = nullptr;  ///< latest evaluated primal point (dim num_variables), may be null
};
/// Return false to stop the solve (it then ends with kError, "cancelled").
using ProgressCallback = std::function<bool(const IterationInfo&)>;

/// Primal-dual point used to warm start and returned by a solve.
struct PrimalDual {
  Eigen::VectorXd x;         ///< dim num_variables
  Eigen::VectorXd lambda;    ///< constraint multipliers, dim num_constraints (Ipopt convention: L = f + lambda^T g)
  Eigen::VectorXd z_lower;   ///< bound multipliers, dim num_variables
  Eigen::VectorXd z_upper;
  bool has_duals() const { return lambda.size() > 0; }
};

struct SolverOptions {
  int max_iterations = 3000;
  double tolerance = 1e-8;           ///< Ipopt tol / NLopt xtol_rel
  double constraint_tolerance = 1e-8;
  /// Per solve; wall time with Ipopt (docs/linear_solver.md). A safety net only: max_iterations
  /// bounds a solve, so its result does not depend on the machine's load. At 60 s the biped's walk
  /// (its first NLP 50-115 s) gave three different plans in three runs.
  double max_cpu_seconds = 600.0;
  bool exact_hessian = true;          ///< false: limited-memory BFGS
  bool warm_start_duals = false;      ///< use PrimalDual duals (Ipopt warm_start_init_point)
  double warm_start_bound_push = 1e-6;
  double mu_init = -1.0;              ///< < 0: backend default
  double bound_push = -1.0;           ///< Ipopt bound_push and bound_frac (<= 0.5); < 0: default (0.01)
  std::string mu_strategy;            ///< Ipopt mu_strategy ("monotone" | "adaptive"); empty: default (monotone)
  int print_level = 0;
  /// Ipopt's KKT solver: "ldl" (LDL^T with static 2x2 pivots,
  /// ldl_kkt_solver.h; 3-6x faster per iteration here) or "mumps"; empty:
  /// "ldl"; an MPCC strategy picks per method, complementarity.h DefaultLinearSolver).
  std::string linear_solver;
  std::string nlopt_algorithm = "slsqp";  ///< slsqp | auglag (NLopt backend)
};

struct SolveResult {
  SolveStatus status = SolveStatus::kError;
  std::string message;
  PrimalDual solution;
  double objective = 0.0;
  double constraint_violation = 0.0;
  int iterations = 0;
  double solve_time_s = 0.0;
};

/// @brief A backend that solves a finalized Problem from a starting point.
class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  virtual std::string name() const = 0;
  virtual SolveResult Solve(const Problem& problem, const PrimalDual& start, const SolverOptions& options,
                            const ProgressCallback& progress) = 0;
};

/// Ipopt 3.11 (sparse, MUMPS) backend.
std::unique_ptr<NlpSolver> MakeIpoptSolver();
/// NLopt 2.7 backend (dense; small instances).
std::unique_ptr<NlpSolver> MakeNloptSolver();
/// "ipopt" or "nlopt"; throws std::invalid_argument otherwise.
std::unique_ptr<NlpSolver> MakeSolver(const std::string& name);

}  // namespace footfall::cito
