#pragma once
/// @file problem.h
/// @brief A sparse NLP assembled from variable sets, constraint blocks and cost terms.
///
///   min_x  sum_c cost_c(x)   s.t.  g_l <= g(x) <= g_u,  x_l <= x <= x_u
///
/// Layout follows ifopt (see shared STYLE notes): variables come in named
/// sets, constraints and costs are LocalFunctions owning their Jacobian block.
/// The global sparsity pattern is fixed once by Finalize() (59.2.3: the
/// pattern handed to Ipopt must not change between calls).

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "footfall/cito/nlp/local_function.h"

namespace footfall::cito {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// @brief A named contiguous range of decision variables.
struct VariableSet {
  std::string name;
  int offset = 0;
  int size = 0;
};

/// @brief One block of constraint rows with its bounds.
struct ConstraintBlock {
  std::shared_ptr<LocalFunction> function;
  int row_offset = 0;
};

/// @brief The NLP: variables with bounds, constraint blocks, cost terms.
class Problem {
 public:
  /// Adds `size` variables, each with the same bounds and start; returns the offset of the
  /// first one. Throws std::invalid_argument if lower > upper or a bound is NaN.
  int AddVariableSet(const std::string& name, int size, double lower = -kInf, double upper = kInf,
                     double initial = 0.0);
  /// Adds lower.size() variables with a bound pair per element (dims equal; -kInf / kInf for
  /// none) and a start per element (dim lower.size(); empty: 0). Returns the offset of the
  /// first one. Throws std::invalid_argument naming the set and element ("x[2]") if a size
  /// differs, lower > upper, or a bound is NaN.
  int AddVariableSet(const std::string& name, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                     const Eigen::VectorXd& initial = Eigen::VectorXd());
  /// Adds constraint rows lower <= f(x) <= upper, a bound pair per row (dims f->rows());
  /// returns the first row. Throws std::invalid_argument naming the block and row as above.
  int AddConstraint(std::shared_ptr<LocalFunction> f, const Eigen::VectorXd& lower,
                    const Eigen::VectorXd& upper);
  /// Same bounds for every row.
  int AddConstraint(std::shared_ptr<LocalFunction> f, double lower, double upper);
  /// Adds a scalar cost term (f->rows() == 1); the objective is their sum.
  void AddCost(std::shared_ptr<LocalFunction> f);

  int num_variables() const { return static_cast<int>(x_lower_.size()); }
  int num_constraints() const { return static_cast<int>(g_lower_.size()); }
  const std::vector<VariableSet>& variable_sets() const { return variable_sets_; }
  const VariableSet& variable_set(const std::string& name) const;
  const std::vector<ConstraintBlock>& constraints() const { return constraints_; }
  const std::vector<std::shared_ptr<LocalFunction>>& costs() const { return costs_; }

  Eigen::VectorXd& x_lower() { return x_lower_; }
  Eigen::VectorXd& x_upper() { return x_upper_; }
  Eigen::VectorXd& x_initial() { return x_initial_; }
  Eigen::VectorXd& g_lower() { return g_lower_; }
  Eigen::VectorXd& g_upper() { return g_upper_; }
  const Eigen::VectorXd& x_lower() const { return x_lower_; }
  const Eigen::VectorXd& x_upper() const { return x_upper_; }
  const Eigen::VectorXd& x_initial() const { return x_initial_; }
  const Eigen::VectorXd& g_lower() const { return g_lower_; }
  const Eigen::VectorXd& g_upper() const { return g_upper_; }

  /// Name of the variable at index i, e.g. "q[3]" (for diagnostics).
  std::string VariableName(int i) const;
  /// Name of the block that owns constraint row r (for diagnostics).
  std::string ConstraintName(int r) const;

  /// Fixes the sparsity patterns. Must be called after the last Add*.
  void Finalize();
  bool finalized() const { return finalized_; }

  // --- evaluation (x has num_variables() entries) ---
  double Cost(const double* x) const;
  void CostGradient(const double* x, double* grad) const;
  void Constraints(const double* x, double* g) const;
  /// Jacobian pattern (row, col) pairs and values in the same order.
  const std::vector<int>& jacobian_rows() const { return jac_rows_; }
  const std::vector<int>& jacobian_cols() const { return jac_cols_; }
  void JacobianValues(const double* x, double* values) const;
  /// Lower triangle of sigma * hess(cost) + sum_r lambda_r hess(g_r).
  const std::vector<int>& hessian_rows() const { return hess_rows_; }
  const std::vector<int>& hessian_cols() const { return hess_cols_; }
  void HessianValues(const double* x, double sigma, const double* lambda, double* values) const;

  /// Largest bound or constraint violation at x.
  double ConstraintViolation(const double* x) const;

 private:
  // Where each structurally nonzero local entry of a block lands in the global arrays.
  struct BlockPattern {
    std::vector<int> jac_local;   // index into the dense local Jacobian (column-major)
    std::vector<int> hess_local;  // index into the dense local Hessian (column-major, lower part)
    std::vector<int> hess_global; // position in the global Hessian value array
  };
  void Reserve(const LocalFunction& f);
  void Gather(const LocalFunction& f, const double* x, double* local) const;
  void BuildPattern(const LocalFunction& f, bool is_cost, int row_offset, BlockPattern& p,
                    std::vector<long long>& hess_keys);

  std::vector<VariableSet> variable_sets_;
  Eigen::VectorXd x_lower_, x_upper_, x_initial_, g_lower_, g_upper_;
  std::vector<ConstraintBlock> constraints_;
  std::vector<std::shared_ptr<LocalFunction>> costs_;

  bool finalized_ = false;
  std::vector<BlockPattern> constraint_patterns_, cost_patterns_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  mutable std::vector<double> local_x_, local_y_, local_J_, local_H_;
};

}  // namespace footfall::cito
