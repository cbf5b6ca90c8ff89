#include "footfall/cito/mpcc/complementarity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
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

// A functor of (a, b) applied to a self-pair 0 <= x ⊥ x >= 0 (one variable, read twice).
template <class F>
struct OnSelfPair {
  F f;
  template <class T>
  void operator()(const T* x, T* y) const {
    const T both[2] = {x[0], x[0]};
    f(both, y);
  }
};

// The strategy's block on pair p: over (a, b), or over a alone for a self-pair.
template <class F>
std::shared_ptr<LocalFunction> OnPair(const std::string& name, const ComplementarityPair& p, F f) {
  if (p.a == p.b) return MakeAutoDiff(name, 1, {p.a}, OnSelfPair<F>{std::move(f)});
  return MakeAutoDiff(name, 1, {p.a, p.b}, std::move(f));
}

}  // namespace

std::string DefaultLinearSolver(ComplementarityMethod /*strategy*/) { return "ldl"; }

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The TNLP of an index-set assignment (59.3.5): sides fixed to 0, the rest as the NLP has them.
struct Tightening {
  std::vector<char> sets;  // 'G': a = 0, 'H': b = 0, 'B': both
  int G = 0, H = 0, B = 0;
};

// `threshold` > 0: pairs with max(a, b) <= threshold are biactive; every other pair fixes its
// smaller side (the branch it is closest to).
Tightening Identify(const Mpcc& mpcc, const Eigen::VectorXd& x, double threshold) {
  Tightening t;
  for (const auto& p : mpcc.pairs()) {
    const double a = x[p.a], b = x[p.b];
    char c;
    if (p.a == p.b || std::max(a, b) <= threshold) c = 'B';
    else c = a <= b ? 'G' : 'H';
    t.sets.push_back(c);
    (c == 'G' ? t.G : c == 'H' ? t.H : t.B) += 1;
  }
  return t;
}

Problem Tightened(const Mpcc& mpcc, const Tightening& t) {
  Problem tnlp = mpcc.nlp();
  for (size_t i = 0; i < t.sets.size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    if (t.sets[i] != 'H') tnlp.x_lower()[p.a] = tnlp.x_upper()[p.a] = 0.0;
    if (t.sets[i] != 'G') tnlp.x_lower()[p.b] = tnlp.x_upper()[p.b] = 0.0;
  }
  tnlp.Finalize();
  return tnlp;
}

}  // namespace

MpccResult ComplementarityStrategy::Solve(const Mpcc& mpcc, NlpSolver& solver, const PrimalDual& start_in,
                                          const SolverOptions& nlp_in,
                                          const MpccProgressCallback& progress, bool warm) const {
  const auto t_start = Clock::now();
  MpccResult out;
  out.method = ToString(method());
  SolverOptions nlp_options = nlp_in;
  if (nlp_options.linear_solver.empty()) nlp_options.linear_solver = DefaultLinearSolver(method());
  Problem problem = mpcc.nlp();
  const auto set_parameter = Build(mpcc, problem);
  problem.Finalize();

  std::vector<double> schedule = Schedule();
  // Without pairs (a phase-based NLP, 59.9: the schedule decided every one) the homotopy has
  // nothing to tighten: one NLP at the final tolerance.
  const bool no_pairs = mpcc.pairs().empty();
  if (no_pairs) schedule.resize(1);
  PrimalDual current = start_in;
  if (current.x.size() == mpcc.num_user_variables() && current.x.size() != problem.num_variables()) {
    current = PrimalDual{};  // duals of a shorter vector cannot be placed
    current.x = mpcc.ExpandUserStart(start_in.x);
  }
  if (current.x.size() != problem.num_variables()) {
    out.message = "start point has " + std::to_string(current.x.size()) + " entries; the problem has " +
                  std::to_string(mpcc.num_user_variables()) + " user variables (" +
                  std::to_string(problem.num_variables()) + " with the lifted slacks)";
    return out;
  }
  // Whole-solve wall-time budget (ContinuationOptions::time_limit_s).
  auto time_left = [&] { return options_.time_limit_s - Seconds(Clock::now() - t_start); };
  bool out_of_time = false;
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
  double last_tolerance = nlp_options.tolerance;
  for (size_t k = 0; k < schedule.size(); ++k) {
    if (time_left() <= 0) {
      out_of_time = true;
      break;
    }
    set_parameter(problem, schedule[k]);
    SolverOptions opt = nlp_options;
    opt.max_cpu_seconds = std::min(opt.max_cpu_seconds, time_left());
    const bool last =
        k + 1 == schedule.size() && (no_pairs || method() != ComplementarityMethod::kAugmentedLagrangian);
    if (!last) opt.tolerance = std::max(opt.tolerance, IntermediateTolerance());
    if (k == 0 && !warm) {
      opt.bound_push = options_.cold_bound_push;
      // Without pairs the NLP is the same whatever the strategy: it takes relax's cold barrier
      // (hopper_hop_phases from its footholds: 47 iterations adaptive, 242 monotone).
      const std::string mu = !options_.cold_mu_strategy.empty() ? options_.cold_mu_strategy
                             : no_pairs                        ? std::string("adaptive")
                                                               : ColdMuStrategy();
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
        MpccProgress p{static_cast<int>(k), schedule[k], it};
        if (it.x) {
          const ComplementarityMeasure m = mpcc.Measure(it.x, false);
          p.complementarity = m.natural_residual;
          p.complementarity_product = m.product;
        }
        return progress(p);
      };
    }
    SolveResult r = solver.Solve(problem, current, opt, cb);
    last_tolerance = opt.tolerance;
    MpccStage stage{schedule[k], r.status, r.iterations, mpcc.nlp().Cost(r.solution.x.data()),
                    mpcc.Measure(r.solution.x.data()).natural_residual, r.solve_time_s};
    out.stages.push_back(stage);
    out.iterations += r.iterations;
    out.solve_time_s += r.solve_time_s;
    out.status = r.status;
    out.message = r.message;
    if (r.message == "cancelled") break;
    // A failed intermediate stage still hands its point on: the next, tighter
    // stage often recovers (59.3.1), and only the last stage decides.
    if (r.solution.x.allFinite()) current = r.solution;
    if (no_pairs || !AfterStage(mpcc, current.x, schedule)) break;
  }
  if (out_of_time) {
    out.status = SolveStatus::kMaxIter;
    out.message = "time limit of " + std::to_string(options_.time_limit_s) + " s reached after " +
                  std::to_string(out.stages.size()) + " stages";
  }
  // The homotopy's own verdict on its last point; its NLP met only `last_tolerance`.
  if (out.status == SolveStatus::kSolved && last_tolerance > nlp_options.tolerance * (1.0 + 1e-12))
    out.status = SolveStatus::kAcceptable;
  const double tol = options_.complementarity_tolerance;
  const bool cancelled = out.message == "cancelled";

  // ---- endgame (59.3.5): the TNLP from the homotopy's last point ----
  const Eigen::VectorXd xh = current.x;
  const double fh = mpcc.nlp().Cost(xh.data());
  if (options_.endgame && !cancelled && xh.allFinite() && !mpcc.pairs().empty()) {
    MpccEndgame& eg = out.endgame;
    eg.attempted = true;
    const double xnorm = 1.0 + xh.cwiseAbs().maxCoeff();
    // "No worse": the homotopy's point is up to its natural residual r_h from complementarity,
    // so a complementary point next to it may cost up to ||grad f||_1 r_h more at first order
    // (FB at sigma = 1e-3 on scholtes4: f = -1.4e-3 below the optimum 0).
    double slack = options_.endgame_objective_slack * (1.0 + std::abs(fh));
    {
      Problem costs = mpcc.nlp();
      costs.Finalize();
      Eigen::VectorXd grad(xh.size());
      costs.CostGradient(xh.data(), grad.data());
      const double allowance = grad.cwiseAbs().sum() * mpcc.Measure(xh.data(), false).natural_residual;
      if (std::isfinite(allowance)) slack += allowance;
    }
    std::string why;
    std::vector<char> previous_sets;
    for (const double threshold : {options_.endgame_biactive_threshold, 0.0}) {
      if (time_left() <= 0) {
        why += (why.empty() ? "" : "; ") + std::string("no time left");
        break;
      }
      const Tightening t = Identify(mpcc, xh, threshold);
      if (t.sets == previous_sets) break;  // the branch NLP is the TNLP just tried
      previous_sets = t.sets;
      Problem tnlp = Tightened(mpcc, t);
      PrimalDual start;
      start.x = xh.cwiseMax(tnlp.x_lower()).cwiseMin(tnlp.x_upper());
      // The homotopy's rows come first: their duals carry over; the strategy's extra rows are dropped.
      const int m = tnlp.num_constraints();
      if (current.lambda.size() >= m) {
        start.lambda = current.lambda.head(m);
        start.z_lower = current.z_lower;
        start.z_upper = current.z_upper;
      }
      SolverOptions opt = nlp_options;
      opt.max_cpu_seconds = std::min(opt.max_cpu_seconds, time_left());
      opt.warm_start_duals = options_.warm_start_duals && start.has_duals();
      opt.mu_init = options_.warm_mu_init;
      opt.bound_push = options_.warm_bound_push;
      ProgressCallback cb;
      if (progress) {
        const int stage = static_cast<int>(out.stages.size());
        cb = [&, stage](const IterationInfo& it) {
          MpccProgress p{stage, 0.0, it, 0.0, 0.0, true};
          if (it.x) p.complementarity = mpcc.Measure(it.x, false).natural_residual;
          return progress(p);
        };
      }
      const SolveResult r = solver.Solve(tnlp, start, opt, cb);
      eg.tightened = threshold > 0 ? "biactive" : "branch";
      eg.pairs_G = t.G;
      eg.pairs_H = t.H;
      eg.pairs_biactive = t.B;
      eg.status = r.status;
      eg.iterations += r.iterations;
      eg.solve_time_s += r.solve_time_s;
      out.iterations += r.iterations;
      out.solve_time_s += r.solve_time_s;
      if (r.message == "cancelled") {
        why += "; cancelled";
        break;
      }
      const Eigen::VectorXd& xt = r.solution.x;
      std::string attempt = eg.tightened + " TNLP (" + std::to_string(t.G) + " G, " + std::to_string(t.H) +
                            " H, " + std::to_string(t.B) + " biactive): ";
      if (!Succeeded(r.status) || xt.size() != xh.size() || !xt.allFinite()) {
        why += (why.empty() ? "" : "; ") + attempt + ToString(r.status);
        continue;
      }
      eg.distance = (xt - xh).cwiseAbs().maxCoeff() / xnorm;
      eg.objective_change = mpcc.nlp().Cost(xt.data()) - fh;
      const double residual = mpcc.Measure(xt.data()).natural_residual;
      const double cviol = mpcc.nlp().ConstraintViolation(xt.data());
      char buf[200];
      if (residual > tol || cviol > std::max(10.0 * nlp_options.constraint_tolerance, 1e-6)) {
        std::snprintf(buf, sizeof buf, "converged but residual %.3g, constraint violation %.3g", residual, cviol);
      } else if (eg.distance > options_.endgame_radius && eg.objective_change >= -slack) {
        std::snprintf(buf, sizeof buf, "converged %.3g away (relative; radius %.3g) and no better", eg.distance,
                      options_.endgame_radius);
      } else if (eg.objective_change > slack) {
        std::snprintf(buf, sizeof buf, "converged but f is worse by %.3g", eg.objective_change);
      } else {
        eg.accepted = true;
        std::snprintf(buf, sizeof buf, "accepted (distance %.3g, f change %.3g)", eg.distance, eg.objective_change);
        why += (why.empty() ? "" : "; ") + attempt + buf;
        current = r.solution;
        out.status = r.status;
        out.message = "endgame: " + attempt + buf;
        break;
      }
      why += (why.empty() ? "" : "; ") + attempt + buf;
    }
    eg.reason = why;
  }
  out.solution = current;
  out.objective = mpcc.nlp().Cost(current.x.data());
  out.complementarity = mpcc.Measure(current.x.data());
  out.complementarity_violation = out.complementarity.natural_residual;
  out.constraint_violation = mpcc.nlp().ConstraintViolation(current.x.data());
  out.solve_time_s = Seconds(Clock::now() - t_start);

  // Stationarity at the endgame's point, over the multiplier set (stationarity.h).
  StationarityOptions so;
  so.active_tolerance = options_.endgame_active_tolerance;
  if (out.endgame.accepted && options_.analyze_stationarity) {
    out.stationarity = DecideStationarity(mpcc, current.x, so, &current);
    // A biactive pair whose multiplier is negative on a side leaves a descent direction along
    // the branch that frees that side (59.3.5: not S, and with unique multipliers not a local
    // minimizer): solve that branch NLP, keep it if f falls. M-points such as scholtes4's
    // minimizer stay (the branch gives no decrease).
    for (int escape = 0; escape < options_.endgame_max_escapes && out.stationarity.method == "multiplier set" &&
                         out.stationarity.type != StationarityType::kStrong &&
                         out.stationarity.type != StationarityType::kUndecided && time_left() > 0;
         ++escape) {
      Tightening t = Identify(mpcc, current.x, options_.endgame_active_tolerance);
      const double nu_tol = so.kkt_tolerance * std::max(1.0, std::abs(out.objective));
      bool freed = false;
      for (const auto& ps : out.stationarity.pairs) {
        const auto& p = mpcc.pairs()[ps.pair];
        if (ps.index_set != 'B' || p.a == p.b || std::min(ps.nu_a, ps.nu_b) >= -nu_tol) continue;
        t.sets[ps.pair] = ps.nu_a <= ps.nu_b ? 'H' : 'G';  // free the side with the negative multiplier
        freed = true;
      }
      if (!freed) break;
      Problem branch = Tightened(mpcc, t);
      PrimalDual start;
      start.x = current.x.cwiseMax(branch.x_lower()).cwiseMin(branch.x_upper());
      SolverOptions opt = nlp_options;
      opt.max_cpu_seconds = std::min(opt.max_cpu_seconds, time_left());
      const SolveResult r = solver.Solve(branch, start, opt, {});
      out.endgame.iterations += r.iterations;
      out.endgame.solve_time_s += r.solve_time_s;
      out.iterations += r.iterations;
      const bool better = Succeeded(r.status) && r.solution.x.allFinite() &&
                          mpcc.Measure(r.solution.x.data()).natural_residual <= tol &&
                          mpcc.nlp().ConstraintViolation(r.solution.x.data()) <=
                              std::max(10.0 * nlp_options.constraint_tolerance, 1e-6) &&
                          mpcc.nlp().Cost(r.solution.x.data()) <
                              out.objective - options_.endgame_objective_slack * (1.0 + std::abs(out.objective));
      char buf[160];
      std::snprintf(buf, sizeof buf, "; %s-point left along a branch: %s (f %.6g -> %.6g)",
                    ToString(out.stationarity.type).c_str(), better ? "descent" : "no descent", out.objective,
                    r.solution.x.allFinite() ? mpcc.nlp().Cost(r.solution.x.data()) : kInf);
      out.endgame.reason += buf;
      if (!better) break;
      current = r.solution;
      out.status = r.status;
      out.message += buf;
      out.objective = mpcc.nlp().Cost(current.x.data());
      out.complementarity = mpcc.Measure(current.x.data());
      out.complementarity_violation = out.complementarity.natural_residual;
      out.constraint_violation = mpcc.nlp().ConstraintViolation(current.x.data());
      out.solution = current;
      out.stationarity = DecideStationarity(mpcc, current.x, so, &current);
    }
    // NLopt stops on steps in x and f, not on a KKT test: on its points the KKT test is ours,
    // and a point that no multiplier vector fits did not meet the NLP's tolerances. (Ipopt's
    // own test is on its scaled problem; its verdict stands, the type then says undecided.)
    if (out.status == SolveStatus::kSolved && solver.name() == "nlopt" && out.stationarity.method == "multiplier set" &&
        out.stationarity.type == StationarityType::kUndecided && std::isfinite(out.stationarity.kkt_residual)) {
      out.status = SolveStatus::kAcceptable;
      out.message += "; " + out.stationarity.detail;
    }
  } else if (!out.endgame.accepted) {
    out.stationarity.detail = "not analysed: the endgame's TNLP was not accepted";
    // The homotopy's own point may be complementary without being stationary (FB with a
    // variable in two pairs stops at z1 = z2, scholtes5): on dense problems, ask whether any
    // multiplier vector fits the TNLP's KKT conditions there.
    if (Succeeded(out.status) && out.complementarity.natural_residual <= tol && options_.analyze_stationarity &&
        mpcc.nlp().num_variables() <= so.max_dense_variables) {
      StationarityOptions loose = so;
      loose.active_tolerance = std::max(so.active_tolerance, tol);
      const StationarityReport rep = DecideStationarity(mpcc, current.x, loose);
      if (rep.type == StationarityType::kUndecided && std::isfinite(rep.kkt_residual)) {
        out.status = SolveStatus::kInfeasible;
        out.message = "complementary but not stationary: " + rep.detail + "; endgame: " + out.endgame.reason;
      }
    }
  }

  if (Succeeded(out.status) && out.complementarity.natural_residual > tol) {
    out.status = SolveStatus::kInfeasible;
    char buf[160];
    std::snprintf(buf, sizeof buf, "natural residual %.3g (|a b| %.3g) above tolerance %.3g",
                  out.complementarity.natural_residual, out.complementarity.product, tol);
    out.message = buf;
    if (out.endgame.attempted) out.message += "; endgame: " + out.endgame.reason;
  } else if (!Succeeded(out.status) && out.endgame.attempted && !out.endgame.accepted) {
    out.message += "; endgame: " + out.endgame.reason;
  }
  if (out_of_time && !out.endgame.accepted) out.status = SolveStatus::kMaxIter;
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
    const int row = problem.AddConstraint(OnPair(p.name + ".relaxed", p, Product{}), -kInf,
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
    problem.AddConstraint(OnPair(p.name + ".fischer_burmeister", p, SmoothedFischerBurmeister{sigma}),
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
    problem.AddCost(OnPair(p.name + ".augmented_lagrangian", p,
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
