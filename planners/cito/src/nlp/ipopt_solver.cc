// Ipopt backend: a TNLP adapter over Problem. The sparsity pattern is
// returned on the first eval_jac_g/eval_h call (values == nullptr) and never
// changes (59.2.3 pitfall).
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>

#include <link.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "footfall/cito/nlp/solver.h"
#include "footfall/cito/nlp/ldl_kkt_solver.h"

namespace footfall::cito {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class ProblemTnlp : public Ipopt::TNLP {
 public:
  ProblemTnlp(const Problem& p, const PrimalDual& start, const SolverOptions& opt,
              const ProgressCallback& progress)
      : p_(p), start_(start), opt_(opt), progress_(progress), last_x_(p.num_variables()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = p_.num_variables();
    m = p_.num_constraints();
    nnz_jac = static_cast<Index>(p_.jacobian_rows().size());
    nnz_h = static_cast<Index>(p_.hessian_rows().size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = std::isfinite(p_.x_lower()[i]) ? p_.x_lower()[i] : -2e19;
      xu[i] = std::isfinite(p_.x_upper()[i]) ? p_.x_upper()[i] : 2e19;
    }
    for (Index r = 0; r < m; ++r) {
      gl[r] = std::isfinite(p_.g_lower()[r]) ? p_.g_lower()[r] : -2e19;
      gu[r] = std::isfinite(p_.g_upper()[r]) ? p_.g_upper()[r] : 2e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* zl, Number* zu, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x)
      for (Index i = 0; i < n; ++i) x[i] = start_.x[i];
    if (init_z) {
      for (Index i = 0; i < n; ++i) {
        zl[i] = start_.z_lower.size() == n ? start_.z_lower[i] : 0.0;
        zu[i] = start_.z_upper.size() == n ? start_.z_upper[i] : 0.0;
      }
    }
    if (init_lambda)
      for (Index r = 0; r < m; ++r) lambda[r] = start_.lambda.size() == m ? start_.lambda[r] : 0.0;
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = p_.Cost(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    p_.CostGradient(x, g);
    for (Index i = 0; i < n; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    std::copy(x, x + n, last_x_.data());
    p_.Constraints(x, g);
    for (Index r = 0; r < m; ++r)
      if (!std::isfinite(g[r])) return false;
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = p_.jacobian_rows()[k];
        jCol[k] = p_.jacobian_cols()[k];
      }
      return true;
    }
    p_.JacobianValues(x, values);
    for (Index k = 0; k < nele; ++k)
      if (!std::isfinite(values[k])) return false;
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index nele,
              Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = p_.hessian_rows()[k];
        jCol[k] = p_.hessian_cols()[k];
      }
      return true;
    }
    p_.HessianValues(x, sigma, lambda, values);
    for (Index k = 0; k < nele; ++k)
      if (!std::isfinite(values[k])) return false;
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj, Number inf_pr, Number inf_du,
                             Number, Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (!progress_) return true;
    IterationInfo info{iter, obj, inf_pr, inf_du, last_x_.data()};
    cancelled_ = !progress_(info);
    return !cancelled_;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* zl, const Number* zu,
                         Index m, const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    result.z_lower = Eigen::Map<const Eigen::VectorXd>(zl, n);
    result.z_upper = Eigen::Map<const Eigen::VectorXd>(zu, n);
    result.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    objective = obj;
  }

  PrimalDual result;
  double objective = 0.0;
  int iterations_ = 0;
  bool cancelled_ = false;

 private:
  const Problem& p_;
  const PrimalDual& start_;
  const SolverOptions& opt_;
  const ProgressCallback& progress_;
  std::vector<double> last_x_;
};

SolveStatus MapStatus(Ipopt::ApplicationReturnStatus s) {
  using namespace Ipopt;
  switch (s) {
    case Solve_Succeeded: return SolveStatus::kSolved;
    case Solved_To_Acceptable_Level: return SolveStatus::kAcceptable;
    case Infeasible_Problem_Detected: return SolveStatus::kInfeasible;
    case Maximum_Iterations_Exceeded:
    case Maximum_CpuTime_Exceeded: return SolveStatus::kMaxIter;
    case Diverging_Iterates: return SolveStatus::kDiverged;
    case Restoration_Failed:
    case Error_In_Step_Computation:
    case Search_Direction_Becomes_Too_Small: return SolveStatus::kInfeasible;
    default: return SolveStatus::kError;
  }
}

// The KKT block sizes Ipopt's TNLPAdapter produces: it removes fixed variables
// and splits the rows into equalities c and inequalities d.
KktBlockSizes KktBlocksOf(const Problem& problem) {
  KktBlockSizes kkt;
  kkt.x = 0;
  for (int i = 0; i < problem.num_variables(); ++i) kkt.x += problem.x_lower()[i] != problem.x_upper()[i];
  for (int r = 0; r < problem.num_constraints(); ++r)
    (problem.g_lower()[r] == problem.g_upper()[r] ? kkt.c : kkt.d) += 1;
  return kkt;
}

class IpoptSolver final : public NlpSolver {
 public:
  std::string name() const override { return "ipopt"; }
  SolveResult Solve(const Problem& problem, const PrimalDual& start, const SolverOptions& opt,
                    const ProgressCallback& progress) override {
    SolveResult out;
    if (!problem.finalized()) {
      out.message = "problem not finalized";
      return out;
    }
    if (start.x.size() != problem.num_variables()) {
      out.message = "start point has " + std::to_string(start.x.size()) + " entries, problem has " +
                    std::to_string(problem.num_variables());
      return out;
    }
    const std::string linear_solver = opt.linear_solver.empty() ? "ldl" : opt.linear_solver;
    if (linear_solver != "ldl" && linear_solver != "mumps") {
      out.message = "unknown linear solver '" + linear_solver + "' (expected ldl or mumps)";
      return out;
    }
    std::optional<LdlKktScope> ldl_scope;  // outlives the application: Ipopt factors through it
    if (linear_solver == "ldl") ldl_scope.emplace(KktBlocksOf(problem));
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->RethrowNonIpoptException(false);
    auto& o = *app->Options();
    o.SetIntegerValue("print_level", opt.print_level);
    o.SetStringValue("sb", "yes");
    o.SetIntegerValue("max_iter", opt.max_iterations);
    o.SetNumericValue("tol", opt.tolerance);
    o.SetNumericValue("constr_viol_tol", opt.constraint_tolerance);
    o.SetNumericValue("max_cpu_time", opt.max_cpu_seconds);
    if (linear_solver == "ldl") {
      // Our LDL^T stands in for MA27 (ldl_kkt_solver.h); MA27's scaling
      // (MC19) is not there, and the KKT needs none for it.
      o.SetStringValue("linear_solver", "ma27");
      o.SetStringValue("linear_system_scaling", "none");
    } else {
      o.SetStringValue("linear_solver", "mumps");
      // MUMPS allocates its workspace anew at every factorization; the default
      // 1000% headroom made page faults a large part of each iteration on
      // these small KKT systems (measured: 1.69 s -> 1.19 s on the ball).
      o.SetIntegerValue("mumps_mem_percent", 5);
    }
    o.SetStringValue("hessian_approximation", opt.exact_hessian ? "exact" : "limited-memory");
    if (opt.mu_init > 0) o.SetNumericValue("mu_init", opt.mu_init);
    if (!opt.mu_strategy.empty()) o.SetStringValue("mu_strategy", opt.mu_strategy);
    if (opt.bound_push > 0) {
      o.SetNumericValue("bound_push", opt.bound_push);
      o.SetNumericValue("bound_frac", std::min(opt.bound_push, 0.5));  // Ipopt: bound_frac <= 0.5
    }
    if (opt.warm_start_duals && start.has_duals()) {
      o.SetStringValue("warm_start_init_point", "yes");
      o.SetNumericValue("warm_start_bound_push", opt.warm_start_bound_push);
      o.SetNumericValue("warm_start_bound_frac", opt.warm_start_bound_push);
      o.SetNumericValue("warm_start_slack_bound_push", opt.warm_start_bound_push);
      o.SetNumericValue("warm_start_slack_bound_frac", opt.warm_start_bound_push);
      o.SetNumericValue("warm_start_mult_bound_push", opt.warm_start_bound_push);
    }
    if (app->Initialize() != Ipopt::Solve_Succeeded) {
      out.message = "Ipopt failed to initialize";
      return out;
    }
    Ipopt::SmartPtr<ProblemTnlp> tnlp = new ProblemTnlp(problem, start, opt, progress);
    const auto t0 = std::chrono::steady_clock::now();
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(tnlp);
    out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.status = MapStatus(st);
    out.message = "ipopt status " + std::to_string(static_cast<int>(st));
    if (tnlp->cancelled_) {
      out.status = SolveStatus::kError;
      out.message = "cancelled";
    }
    out.iterations = tnlp->iterations_;
    if (tnlp->result.x.size() == problem.num_variables()) {
      out.solution = tnlp->result;
      out.objective = tnlp->objective;
      out.constraint_violation = problem.ConstraintViolation(out.solution.x.data());
    } else {
      out.solution = start;
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<NlpSolver> MakeIpoptSolver() { return std::make_unique<IpoptSolver>(); }

std::string ToString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kAcceptable: return "acceptable";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kMaxIter: return "max_iter";
    case SolveStatus::kDiverged: return "diverged";
    case SolveStatus::kError: return "error";
  }
  return "error";
}

std::unique_ptr<NlpSolver> MakeSolver(const std::string& name) {
  if (name == "ipopt") return MakeIpoptSolver();
  if (name == "nlopt") return MakeNloptSolver();
  throw std::invalid_argument("unknown solver '" + name + "' (expected ipopt or nlopt)");
}

}  // namespace footfall::cito

// Ipopt 3.11 times every evaluation, factorization and solve phase with
// getrusage, a system call: about 370 calls per iteration, which on this
// project's VMs cost more than the KKT solves themselves. Ipopt 3.14 stopped
// recording these timings by default for this reason (coin-or/Ipopt#299);
// 3.11 has no switch. So getrusage called from inside libipopt answers from
// the vDSO monotonic clock (Ipopt only takes differences, and its time limit
// then counts wall time, which is never less than CPU time); every other
// caller gets the real system call.
namespace {

struct IpoptText {
  std::uintptr_t begin = 0, end = 0;
};

int FindIpoptText(dl_phdr_info* info, std::size_t, void* data) {
  auto* text = static_cast<IpoptText*>(data);
  if (info->dlpi_name == nullptr || std::strstr(info->dlpi_name, "libipopt") == nullptr) return 0;
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const auto& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_LOAD || (ph.p_flags & PF_X) == 0) continue;
    text->begin = info->dlpi_addr + ph.p_vaddr;
    text->end = text->begin + ph.p_memsz;
    return 1;
  }
  return 0;
}

const IpoptText& IpoptCode() {
  static const IpoptText text = [] {
    IpoptText t;
    dl_iterate_phdr(&FindIpoptText, &t);
    return t;
  }();
  return text;
}

}  // namespace

extern "C" int getrusage(int who, struct rusage* usage) {
  const auto caller = reinterpret_cast<std::uintptr_t>(__builtin_return_address(0));
  const IpoptText& ipopt = IpoptCode();
  if (usage != nullptr && caller >= ipopt.begin && caller < ipopt.end) {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    *usage = {};
    usage->ru_utime.tv_sec = now.tv_sec;
    usage->ru_utime.tv_usec = now.tv_nsec / 1000;
    return 0;
  }
  return static_cast<int>(syscall(SYS_getrusage, who, usage));
}
