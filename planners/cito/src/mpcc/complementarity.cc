#include "footfall/cito/mpcc/complementarity.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace footfall::cito {

std::string ToString(ComplementarityMethod m) {
  switch (m) {
    case ComplementarityMethod::kRelaxation: return "relax";
    case ComplementarityMethod::kFischerBurmeister: return "fb";
    case ComplementarityMethod::kAugmentedLagrangian: return "alm";
  }
  return "relax";
}

ComplementarityMethod ParseComplementarityMethod(const std::string& s) {
  if (s == "relax") return ComplementarityMethod::kRelaxation;
  if (s == "fb") return ComplementarityMethod::kFischerBurmeister;
  if (s == "alm") return ComplementarityMethod::kAugmentedLagrangian;
  throw std::invalid_argument("unknown strategy '" + s + "' (expected relax, fb or alm)");
}

namespace {

std::vector<double> Geometric(double first, double last, double factor) {
  std::vector<double> s;
  for (double p = first; p > last * (1.0 + 1e-9); p *= factor) s.push_back(p);
  s.push_back(last);
  return s;
}

// a b, the complementarity product (relaxation row, ALM constraint value).
struct Product {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] * x[1];
  }
};

// Smoothed Fischer–Burmeister function (59.3.2); sigma is shared by all pairs.
struct SmoothedFischerBurmeister {
  std::shared_ptr<double> sigma;
  template <class T>
  void operator()(const T* x, T* y) const {
    using std::sqrt;
    y[0] = sqrt(x[0] * x[0] + x[1] * x[1] + (*sigma) * (*sigma)) - x[0] - x[1];
  }
};

// Augmented Lagrangian term mu c + rho/2 c^2 with c = a b (59.3.3).
struct AugmentedLagrangianTerm {
  std::shared_ptr<std::vector<double>> mu;
  std::shared_ptr<double> rho;
  int index = 0;
  template <class T>
  void operator()(const T* x, T* y) const {
    const T c = x[0] * x[1];
    y[0] = (*mu)[index] * c + 0.5 * (*rho) * c * c;
  }
};

}  // namespace

MpccResult ComplementarityStrategy::Solve(const Mpcc& mpcc, NlpSolver& solver, const PrimalDual& start,
                                          const SolverOptions& nlp_options,
                                          const MpccProgressCallback& progress, bool warm) const {
  MpccResult out;
  out.method = ToString(method());
  Problem problem = mpcc.nlp();
  const auto set_parameter = Build(mpcc, problem);
  problem.Finalize();

  std::vector<double> schedule = Schedule();
  PrimalDual current = start;
  if (current.x.size() != problem.num_variables()) {
    out.message = "start point has " + std::to_string(current.x.size()) + " entries, problem has " +
                  std::to_string(problem.num_variables());
    return out;
  }
  if (warm) {
    // Start at the tightest stage that the guess already satisfies.
    const double v = mpcc.MaxComplementarityViolation(current.x.data());
    size_t first = 0;
    while (first + 1 < schedule.size() && ToleratedViolation(schedule[first + 1]) >= v) ++first;
    // A guess from a neighbouring problem's solution (59.8) has that solution's contact modes
    // but violates a b by O(1) where the geometry changed: no stage is satisfied, yet the
    // loose stages only pull it into the relaxed interior and back (relax_warm_start_eps).
    while (first + 1 < schedule.size() && schedule[first] > WarmStartParameter()) ++first;
    schedule.erase(schedule.begin(), schedule.begin() + first);
  }
  for (size_t k = 0; k < schedule.size(); ++k) {
    set_parameter(problem, schedule[k]);
    SolverOptions opt = nlp_options;
    const bool last = k + 1 == schedule.size() && method() != ComplementarityMethod::kAugmentedLagrangian;
    if (!last) opt.tolerance = std::max(opt.tolerance, IntermediateTolerance());
    if (k == 0 && !warm) {
      opt.bound_push = options_.cold_bound_push;
      const std::string mu = options_.cold_mu_strategy.empty() ? ColdMuStrategy() : options_.cold_mu_strategy;
      if (!mu.empty()) opt.mu_strategy = mu;
    }
    if (k > 0 || warm) {
      opt.warm_start_duals = options_.warm_start_duals && current.has_duals();
      opt.mu_init = options_.warm_mu_init;
      // Ipopt's default bound_push (0.01) would move a guess that sits on its bounds.
      opt.bound_push = options_.warm_bound_push;
      // Only the homotopy's own later stages: the first stage of a --warm-start solve keeps
      // the NLP's strategy, so warm_mu_init still decides how it starts.
      if (k > 0 && !WarmMuStrategy().empty()) opt.mu_strategy = WarmMuStrategy();
    }
    ProgressCallback cb;
    if (progress) {
      cb = [&, k](const IterationInfo& it) {
        MpccProgress p{static_cast<int>(k), schedule[k], it,
                       it.x ? mpcc.MaxComplementarityViolation(it.x) : 0.0};
        return progress(p);
      };
    }
    SolveResult r = solver.Solve(problem, current, opt, cb);
    MpccStage stage{schedule[k], r.status, r.iterations, mpcc.nlp().Cost(r.solution.x.data()),
                    mpcc.MaxComplementarityViolation(r.solution.x.data()), r.solve_time_s};
    out.stages.push_back(stage);
    out.iterations += r.iterations;
    out.solve_time_s += r.solve_time_s;
    out.status = r.status;
    out.message = r.message;
    if (r.message == "cancelled") break;
    // A failed intermediate stage still hands its point on: the next, tighter
    // stage often recovers (59.3.1), and only the last stage decides.
    if (r.solution.x.allFinite()) current = r.solution;
    if (!AfterStage(mpcc, current.x, schedule)) break;
  }
  out.solution = current;
  out.objective = mpcc.nlp().Cost(current.x.data());
  out.complementarity_violation = mpcc.MaxComplementarityViolation(current.x.data());
  out.constraint_violation = mpcc.nlp().ConstraintViolation(current.x.data());
  if (Succeeded(out.status) && out.complementarity_violation > options_.complementarity_tolerance) {
    out.status = SolveStatus::kInfeasible;
    out.message = "complementarity violation " + std::to_string(out.complementarity_violation) +
                  " above tolerance " + std::to_string(options_.complementarity_tolerance);
  }
  return out;
}

// ---- relaxation ----
std::vector<double> ComplementarityRelaxation::Schedule() const {
  return Geometric(options_.relax_initial, options_.relax_final, options_.relax_factor);
}

std::function<void(Problem&, double)> ComplementarityRelaxation::Build(const Mpcc& mpcc,
                                                                       Problem& problem) const {
  int first = -1;
  for (const auto& p : mpcc.pairs()) {
    const int row = problem.AddConstraint(MakeAutoDiff(p.name + ".relaxed", 1, {p.a, p.b}, Product{}), -kInf,
                                          options_.relax_initial);
    if (first < 0) first = row;
  }
  const int count = static_cast<int>(mpcc.pairs().size());
  return [first, count](Problem& prob, double eps) {
    if (count > 0) prob.g_upper().segment(first, count).setConstant(eps);
  };
}

// ---- Fischer–Burmeister ----
std::vector<double> FischerBurmeisterSmoothing::Schedule() const {
  return Geometric(options_.fb_initial, options_.fb_final, options_.fb_factor);
}

std::function<void(Problem&, double)> FischerBurmeisterSmoothing::Build(const Mpcc& mpcc,
                                                                        Problem& problem) const {
  auto sigma = std::make_shared<double>(options_.fb_initial);
  for (const auto& p : mpcc.pairs())
    problem.AddConstraint(MakeAutoDiff(p.name + ".fischer_burmeister", 1, {p.a, p.b},
                                       SmoothedFischerBurmeister{sigma}),
                          0.0, 0.0);
  return [sigma](Problem&, double s) { *sigma = s; };
}

// ---- augmented Lagrangian ----
struct AugmentedLagrangianComplementarity::State {
  std::shared_ptr<std::vector<double>> mu;
  std::shared_ptr<double> rho;
  double previous_violation = kInf;
  int outer = 0;
};

std::vector<double> AugmentedLagrangianComplementarity::Schedule() const { return {options_.alm_rho_initial}; }

std::function<void(Problem&, double)> AugmentedLagrangianComplementarity::Build(const Mpcc& mpcc,
                                                                                Problem& problem) const {
  state_ = std::make_shared<State>();
  state_->mu = std::make_shared<std::vector<double>>(mpcc.pairs().size(), 0.0);
  state_->rho = std::make_shared<double>(options_.alm_rho_initial);
  for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    problem.AddCost(MakeAutoDiff(p.name + ".augmented_lagrangian", 1, {p.a, p.b},
                                 AugmentedLagrangianTerm{state_->mu, state_->rho, static_cast<int>(i)}));
  }
  auto rho = state_->rho;
  return [rho](Problem&, double r) { *rho = r; };
}

bool AugmentedLagrangianComplementarity::AfterStage(const Mpcc& mpcc, const Eigen::VectorXd& x,
                                                    std::vector<double>& schedule) const {
  auto& s = *state_;
  double violation = 0.0;
  for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    const double c = x[p.a] * x[p.b];
    (*s.mu)[i] += (*s.rho) * c;  // first-order multiplier update
    violation = std::max(violation, std::abs(c));
  }
  ++s.outer;
  if (violation <= options_.complementarity_tolerance || s.outer >= options_.alm_max_outer) return false;
  double next = *s.rho;
  if (violation > options_.alm_decrease_required * s.previous_violation) next *= options_.alm_rho_factor;
  s.previous_violation = violation;
  schedule.push_back(next);
  return true;
}

std::unique_ptr<ComplementarityStrategy> MakeStrategy(ComplementarityMethod m, const ContinuationOptions& o) {
  switch (m) {
    case ComplementarityMethod::kRelaxation: return std::make_unique<ComplementarityRelaxation>(o);
    case ComplementarityMethod::kFischerBurmeister: return std::make_unique<FischerBurmeisterSmoothing>(o);
    case ComplementarityMethod::kAugmentedLagrangian:
      return std::make_unique<AugmentedLagrangianComplementarity>(o);
  }
  return nullptr;
}

}  // namespace footfall::cito
