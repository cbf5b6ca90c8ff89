// NLopt backend: a dense adapter over Problem for small instances.
//
// Constraint rows lower <= g(x) <= upper are split into
//   equality rows   (lower == upper, finite):  g - l = 0
//   inequality rows (finite lower):            l - g <= 0
//                   (finite upper):            g - u <= 0
// and handed to NLopt as two vector-valued constraints (mconstraints) whose
// gradients are dense m x n row-major matrices filled from the sparse
// Jacobian of the Problem. NLopt has no notion of an iteration, so every
// objective evaluation counts as one iteration and triggers the progress
// callback once. NLopt returns no multipliers: the duals of the result are
// left empty.
#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "footfall/cito/nlp/solver.h"

namespace footfall::cito {
namespace {

/// Largest problem the dense backend accepts (SLSQP stores dense n x n and m x n matrices).
constexpr int kMaxDenseVariables = 2000;
/// Feasibility accepted after NLopt reports a roundoff-limited stop.
constexpr double kRoundoffFeasibility = 1e-6;
/// Floor of ftol_rel for the AUGLAG subproblems (below it f differences are roundoff).
constexpr double kMinSubproblemFtolRel = 1e-14;

/// One NLopt inequality row: sign * (g[row] - bound) <= 0.
struct InequalityRow {
  int row;
  double sign;
  double bound;
};

/// State shared by the NLopt callbacks of one solve.
class DenseAdapter {
 public:
  DenseAdapter(const Problem& p, const ProgressCallback& progress)
      : p_(p), progress_(progress), n_(p.num_variables()), g_(p.num_constraints()),
        jac_(p.jacobian_rows().size()), eq_index_(p.num_constraints(), -1),
        ineq_lower_index_(p.num_constraints(), -1), ineq_upper_index_(p.num_constraints(), -1) {
    for (int r = 0; r < p.num_constraints(); ++r) {
      const double l = p.g_lower()[r], u = p.g_upper()[r];
      if (l == u && std::isfinite(l)) {
        eq_index_[r] = static_cast<int>(eq_rows_.size());
        eq_rows_.push_back(r);
        continue;
      }
      if (std::isfinite(l)) {
        ineq_lower_index_[r] = static_cast<int>(ineq_rows_.size());
        ineq_rows_.push_back({r, -1.0, l});
      }
      if (std::isfinite(u)) {
        ineq_upper_index_[r] = static_cast<int>(ineq_rows_.size());
        ineq_rows_.push_back({r, +1.0, u});
      }
    }
  }

  int num_equalities() const { return static_cast<int>(eq_rows_.size()); }
  int num_inequalities() const { return static_cast<int>(ineq_rows_.size()); }
  void set_opt(nlopt::opt* opt) { opt_ = opt; }
  /// Hard cap on objective evaluations (NLopt's AUGLAG overshoots maxeval by one).
  void set_max_evaluations(int m) { max_evaluations_ = m; }

  int evaluations() const { return evaluations_; }
  bool cancelled() const { return cancelled_; }
  bool diverged() const { return diverged_; }
  bool evaluation_limit_hit() const { return evaluation_limit_hit_; }
  const std::string& error() const { return error_; }

  // --- C-style callbacks (data = DenseAdapter*) ---
  static double Objective(unsigned n, const double* x, double* grad, void* data) {
    return static_cast<DenseAdapter*>(data)->EvalObjective(n, x, grad);
  }
  static void Equalities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                         void* data) {
    static_cast<DenseAdapter*>(data)->EvalEqualities(m, result, n, x, grad);
  }
  static void Inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                           void* data) {
    static_cast<DenseAdapter*>(data)->EvalInequalities(m, result, n, x, grad);
  }

 private:
  void Stop() {
    if (opt_) opt_->force_stop();
  }
  void Fail(const std::string& what) {
    if (error_.empty()) error_ = what;
    Stop();
  }

  double EvalObjective(unsigned n, const double* x, double* grad) {
    if (stopped()) return HUGE_VAL;
    if (max_evaluations_ > 0 && evaluations_ >= max_evaluations_) {
      evaluation_limit_hit_ = true;
      Stop();
      return HUGE_VAL;
    }
    try {
      ++evaluations_;
      const double f = p_.Cost(x);
      bool finite = std::isfinite(f);
      if (grad) {
        p_.CostGradient(x, grad);
        for (unsigned i = 0; i < n && finite; ++i) finite = std::isfinite(grad[i]);
      }
      if (progress_) {
        IterationInfo info;
        info.iteration = evaluations_;
        info.objective = f;
        info.constraint_violation = p_.ConstraintViolation(x);
        info.dual_infeasibility = 0.0;
        info.x = x;
        if (!progress_(info)) {
          cancelled_ = true;
          Stop();
          return finite ? f : HUGE_VAL;
        }
      }
      if (!finite) {
        diverged_ = true;
        Stop();
        return HUGE_VAL;
      }
      return f;
    } catch (const std::exception& e) {
      Fail(std::string("objective evaluation failed: ") + e.what());
    } catch (...) {
      Fail("objective evaluation failed");
    }
    return HUGE_VAL;
  }

  void EvalEqualities(unsigned m, double* result, unsigned n, const double* x, double* grad) {
    if (stopped()) return FillStopped(m, result, n, grad);
    try {
      UpdateValues(x);
      for (unsigned i = 0; i < m; ++i) {
        const int r = eq_rows_[i];
        result[i] = g_[r] - p_.g_lower()[r];
      }
      if (grad) {
        UpdateJacobian(x);
        std::fill(grad, grad + static_cast<size_t>(m) * n, 0.0);
        const auto& rows = p_.jacobian_rows();
        const auto& cols = p_.jacobian_cols();
        for (size_t k = 0; k < jac_.size(); ++k) {
          const int i = eq_index_[rows[k]];
          if (i >= 0) grad[static_cast<size_t>(i) * n + cols[k]] += jac_[k];
        }
      }
    } catch (const std::exception& e) {
      Fail(std::string("constraint evaluation failed: ") + e.what());
      FillStopped(m, result, n, grad);
    } catch (...) {
      Fail("constraint evaluation failed");
      FillStopped(m, result, n, grad);
    }
  }

  void EvalInequalities(unsigned m, double* result, unsigned n, const double* x, double* grad) {
    if (stopped()) return FillStopped(m, result, n, grad);
    try {
      UpdateValues(x);
      for (unsigned i = 0; i < m; ++i) {
        const InequalityRow& c = ineq_rows_[i];
        result[i] = c.sign * (g_[c.row] - c.bound);
      }
      if (grad) {
        UpdateJacobian(x);
        std::fill(grad, grad + static_cast<size_t>(m) * n, 0.0);
        const auto& rows = p_.jacobian_rows();
        const auto& cols = p_.jacobian_cols();
        for (size_t k = 0; k < jac_.size(); ++k) {
          const int r = rows[k];
          if (ineq_lower_index_[r] >= 0)
            grad[static_cast<size_t>(ineq_lower_index_[r]) * n + cols[k]] -= jac_[k];
          if (ineq_upper_index_[r] >= 0)
            grad[static_cast<size_t>(ineq_upper_index_[r]) * n + cols[k]] += jac_[k];
        }
      }
    } catch (const std::exception& e) {
      Fail(std::string("constraint evaluation failed: ") + e.what());
      FillStopped(m, result, n, grad);
    } catch (...) {
      Fail("constraint evaluation failed");
      FillStopped(m, result, n, grad);
    }
  }

  bool stopped() const { return cancelled_ || diverged_ || evaluation_limit_hit_ || !error_.empty(); }
  // Values handed back once the solve is being stopped (NLopt may still call in).
  static void FillStopped(unsigned m, double* result, unsigned n, double* grad) {
    std::fill(result, result + m, 0.0);
    if (grad) std::fill(grad, grad + static_cast<size_t>(m) * n, 0.0);
  }

  // The equality and inequality callbacks are called at the same x: evaluate once.
  void UpdateValues(const double* x) {
    if (values_valid_ && std::memcmp(values_x_.data(), x, sizeof(double) * n_) == 0) return;
    values_x_.assign(x, x + n_);
    p_.Constraints(x, g_.data());
    values_valid_ = true;
  }
  void UpdateJacobian(const double* x) {
    if (jac_valid_ && std::memcmp(jac_x_.data(), x, sizeof(double) * n_) == 0) return;
    jac_x_.assign(x, x + n_);
    if (!jac_.empty()) p_.JacobianValues(x, jac_.data());
    jac_valid_ = true;
  }

  const Problem& p_;
  const ProgressCallback& progress_;
  nlopt::opt* opt_ = nullptr;
  const int n_;

  std::vector<int> eq_rows_;
  std::vector<InequalityRow> ineq_rows_;
  std::vector<double> g_, jac_, values_x_, jac_x_;
  std::vector<int> eq_index_, ineq_lower_index_, ineq_upper_index_;
  bool values_valid_ = false, jac_valid_ = false;

  int evaluations_ = 0;
  int max_evaluations_ = 0;
  bool evaluation_limit_hit_ = false;
  bool cancelled_ = false;
  bool diverged_ = false;
  std::string error_;
};

const char* ResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval reached";
    case nlopt::MAXTIME_REACHED: return "maxtime reached";
    default: return "failure";
  }
}

class NloptSolver final : public NlpSolver {
 public:
  std::string name() const override { return "nlopt"; }

  SolveResult Solve(const Problem& problem, const PrimalDual& start, const SolverOptions& opt,
                    const ProgressCallback& progress) override {
    SolveResult out;
    out.status = SolveStatus::kError;
    out.solution = start;
    if (!problem.finalized()) {
      out.message = "problem not finalized";
      return out;
    }
    const int n = problem.num_variables();
    if (n > kMaxDenseVariables) {
      out.message = "nlopt backend is dense: " + std::to_string(n) + " variables exceed the limit of " +
                    std::to_string(kMaxDenseVariables) + " (use the ipopt backend)";
      return out;
    }

    nlopt::algorithm algorithm;
    const bool auglag = opt.nlopt_algorithm == "auglag";
    if (opt.nlopt_algorithm == "slsqp") {
      algorithm = nlopt::LD_SLSQP;
    } else if (auglag) {
      algorithm = nlopt::AUGLAG;
    } else {
      out.message = "unknown nlopt_algorithm '" + opt.nlopt_algorithm + "' (expected slsqp or auglag)";
      return out;
    }

    for (int r = 0; r < problem.num_constraints(); ++r) {
      const double l = problem.g_lower()[r], u = problem.g_upper()[r];
      if (std::isnan(l) || std::isnan(u) || (l == u && !std::isfinite(l))) {
        out.message = "constraint " + problem.ConstraintName(r) + " has invalid bounds";
        return out;
      }
    }

    // Starting point: start.x (or the problem's initial guess if none given), clipped into the bounds.
    Eigen::VectorXd x0;
    if (start.x.size() == n) {
      x0 = start.x;
    } else if (start.x.size() == 0) {
      x0 = problem.x_initial();
    } else {
      out.message = "start point has " + std::to_string(start.x.size()) + " entries, expected " +
                    std::to_string(n);
      return out;
    }
    std::vector<double> x(n), lb(n), ub(n);
    for (int i = 0; i < n; ++i) {
      lb[i] = std::isfinite(problem.x_lower()[i]) ? problem.x_lower()[i] : -HUGE_VAL;
      ub[i] = std::isfinite(problem.x_upper()[i]) ? problem.x_upper()[i] : HUGE_VAL;
      if (!std::isfinite(x0[i])) {
        out.message = "start point is not finite at " + problem.VariableName(i);
        return out;
      }
      x[i] = std::min(std::max(x0[i], lb[i]), ub[i]);
    }

    DenseAdapter adapter(problem, progress);
    adapter.set_max_evaluations(opt.max_iterations);
    const double ctol = opt.constraint_tolerance > 0 ? opt.constraint_tolerance : 0.0;
    const double tol = opt.tolerance > 0 ? opt.tolerance : 0.0;

    const auto t0 = std::chrono::steady_clock::now();
    double f = HUGE_VAL;
    bool have_result = false;
    nlopt::result res = nlopt::FAILURE;
    std::string exception_message;
    bool roundoff = false;
    try {
      nlopt::opt o(algorithm, static_cast<unsigned>(n));
      adapter.set_opt(&o);
      o.set_lower_bounds(lb);
      o.set_upper_bounds(ub);
      o.set_min_objective(&DenseAdapter::Objective, &adapter);
      if (adapter.num_equalities() > 0)
        o.add_equality_mconstraint(&DenseAdapter::Equalities, &adapter,
                                   std::vector<double>(adapter.num_equalities(), ctol));
      if (adapter.num_inequalities() > 0)
        o.add_inequality_mconstraint(&DenseAdapter::Inequalities, &adapter,
                                     std::vector<double>(adapter.num_inequalities(), ctol));
      o.set_xtol_rel(tol);
      o.set_ftol_rel(tol);
      if (opt.max_iterations > 0) o.set_maxeval(opt.max_iterations);
      if (opt.max_cpu_seconds > 0) o.set_maxtime(opt.max_cpu_seconds);
      if (auglag) {
        // L-BFGS handles the bound constraints of the subproblems itself (measured: active
        // bounds in HS071 and box-constrained test problems are met exactly) and needs fewer
        // evaluations than SLSQP as subsolver. Its ftol_rel is tol^2, not tol: near a
        // minimizer f changes quadratically in x, so ftol_rel = tol would stop each
        // subproblem with an x error of ~sqrt(tol) (1e-5 on HS071 at tol = 1e-8).
        nlopt::opt local(nlopt::LD_LBFGS, static_cast<unsigned>(n));
        local.set_xtol_rel(tol);
        local.set_ftol_rel(std::max(tol * tol, kMinSubproblemFtolRel));
        o.set_local_optimizer(local);
      }
      if (n == 0) {
        // NLopt does not accept empty problems; evaluate directly.
        f = DenseAdapter::Objective(0, x.data(), nullptr, &adapter);
        res = nlopt::SUCCESS;
      } else {
        res = o.optimize(x, f);
      }
      have_result = true;
    } catch (const nlopt::forced_stop& e) {
      exception_message = e.what();
    } catch (const nlopt::roundoff_limited& e) {
      roundoff = true;
      exception_message = e.what();
    } catch (const std::invalid_argument& e) {
      exception_message = std::string("nlopt invalid argument: ") + e.what();
    } catch (const std::bad_alloc&) {
      exception_message = "nlopt out of memory";
    } catch (const std::exception& e) {
      exception_message = e.what();
    }
    adapter.set_opt(nullptr);
    out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.iterations = adapter.evaluations();

    // NLopt updates x in place (also when it ends with an exception).
    out.solution = PrimalDual{};
    out.solution.x = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
    bool finite_x = true;
    for (double v : x) finite_x = finite_x && std::isfinite(v);
    out.objective = finite_x ? problem.Cost(x.data()) : std::nan("");
    out.constraint_violation = finite_x ? problem.ConstraintViolation(x.data()) : kInf;
    const double viol = out.constraint_violation;

    if (adapter.cancelled()) {
      out.status = SolveStatus::kError;
      out.message = "cancelled";
    } else if (!adapter.error().empty()) {
      out.status = SolveStatus::kError;
      out.message = adapter.error();
    } else if (adapter.diverged() || !std::isfinite(out.objective)) {
      out.status = SolveStatus::kDiverged;
      out.message = "objective or its gradient is not finite";
    } else if (adapter.evaluation_limit_hit()) {
      out.status = SolveStatus::kMaxIter;
      out.message = "nlopt maxeval reached";
    } else if (roundoff) {
      out.status = viol <= kRoundoffFeasibility ? SolveStatus::kAcceptable : SolveStatus::kError;
      out.message = exception_message;
    } else if (!have_result) {
      out.status = SolveStatus::kError;
      out.message = (exception_message.empty() ? std::string("nlopt failure") : exception_message) +
                    " (constraint violation " + std::to_string(viol) + ")";
    } else {
      switch (res) {
        case nlopt::SUCCESS:
        case nlopt::STOPVAL_REACHED:
        case nlopt::FTOL_REACHED:
        case nlopt::XTOL_REACHED:
          out.status = viol <= 10.0 * opt.constraint_tolerance ? SolveStatus::kSolved
                                                                 : SolveStatus::kInfeasible;
          break;
        case nlopt::MAXEVAL_REACHED:
        case nlopt::MAXTIME_REACHED: out.status = SolveStatus::kMaxIter; break;
        default: out.status = SolveStatus::kError; break;
      }
      out.message = std::string("nlopt ") + ResultName(res);
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<NlpSolver> MakeNloptSolver() { return std::make_unique<NloptSolver>(); }

}  // namespace footfall::cito
