#pragma once
/// @file complementarity.h
/// @brief The three numerical treatments of complementarity (59.3), each a
/// homotopy of ordinary NLPs solved by an NlpSolver, each stage warm-started
/// from the last:
///  - ComplementarityRelaxation:  a b <= eps, eps: 1e-1 -> 1e-7 (59.3.1, Scholtes; Posa 2014)
///  - FischerBurmeisterSmoothing: sqrt(a^2 + b^2 + sigma^2) - a - b = 0, sigma -> 1e-3 (59.3.2)
///  - AugmentedLagrangianComplementarity: cost mu c + rho/2 c^2, c = a b,
///    mu <- mu + rho c, rho <- 10 rho when c falls by less than 4x (59.3.3)
/// Every strategy ends with the same endgame (59.3.5): from the homotopy's last point it
/// identifies I_G, I_H and the biactive pairs, solves the tightened NLP (TNLP) and keeps its
/// exactly complementary point when it converges nearby and is no worse (MpccEndgame).
/// Statuses are documented in docs/mpcc.md.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "footfall/cito/mpcc/mpcc.h"
#include "footfall/cito/mpcc/stationarity.h"
#include "footfall/cito/nlp/solver.h"

namespace footfall::cito {

enum class ComplementarityMethod { kRelaxation, kFischerBurmeister, kAugmentedLagrangian };
/// "relax", "fb", "alm".
std::string ToString(ComplementarityMethod m);
/// Parses "relax" | "fb" | "alm"; throws std::invalid_argument otherwise.
ComplementarityMethod ParseComplementarityMethod(const std::string& s);

/// Ipopt's KKT solver for a strategy when the options name none (SolverOptions::linear_solver
/// empty), the same for every caller (SolveCito and a plain Mpcc user): "ldl"
/// (ldl_kkt_solver.h) for every strategy. Fischer-Burmeister used MUMPS until the LDL^T solver
/// reported a constraint's negligible pivot as singular (docs/linear_solver.md); since then fb
/// with the LDL^T solves and passes the referee on both hoppers (hop 31 s, block 7.6 s), where
/// with MUMPS it failed (BENCHMARKS.md, "Physics, seventh session").
std::string DefaultLinearSolver(ComplementarityMethod strategy);

/// @brief Continuation schedules; every default is the one the tests and benchmarks use.
struct ContinuationOptions {
  double relax_initial = 1e-1;   ///< first eps of a b <= eps
  double relax_final = 1e-7;     ///< last eps (below the 1e-6 tolerance: the row holds only to constr_viol_tol)
  /// eps_{k+1} = factor eps_k. 0.01 (4 stages 1e-1 .. 1e-7) instead of 0.1 (7 stages):
  /// each warm stage restarts Ipopt, and the stages after the first need few iterations
  /// (measured with multistart seeds 0-3: relax iterations 2506 -> 2053 over the three
  /// examples together with the mu strategies and intermediate tolerance below).
  double relax_factor = 0.01;
  double fb_initial = 1e-1;      ///< first sigma; at a solution a b = sigma^2 / 2
  double fb_final = 1e-3;
  double fb_factor = 0.1;
  double alm_rho_initial = 1.0;
  double alm_rho_factor = 10.0;
  double alm_decrease_required = 0.25;  ///< rho grows unless c_k <= 0.25 c_{k-1}
  int alm_max_outer = 15;
  /// A solve succeeds only if the natural residual max_i |min(G_i, H_i)| at the returned point
  /// is <= this (ComplementarityMeasure; |a b| is reported, not tested).
  double complementarity_tolerance = 1e-6;
  /// Wall-time limit of the whole solve, every stage and the endgame together (s; inf: none).
  /// Each NLP solve gets min(SolverOptions::max_cpu_seconds, the time left).
  double time_limit_s = kInf;
  /// Run the endgame (the TNLP from the homotopy's last point) after every strategy.
  bool endgame = true;
  /// A pair with max(G_i, H_i) <= this at the homotopy's point is taken as biactive: the TNLP
  /// fixes both sides. Relaxation leaves biactive pairs near sqrt(eps) = 3.2e-4, FB near
  /// sigma / sqrt(2) = 7.1e-4. If that TNLP is not accepted, the endgame tries the branch
  /// NLP (only the smaller side fixed, the other >= 0), whose solution set contains it.
  double endgame_biactive_threshold = 1e-3;
  /// The TNLP's point is "nearby" if ||x_T - x_h||_inf <= this * (1 + ||x_h||_inf). Loose:
  /// CITO's degenerate variables (the sliding speed of a contact in flight) move freely at no
  /// cost (ball_throw with FB: 0.135, f lower by 0.0035); the objective test is the guard.
  double endgame_radius = 1.0;
  /// ... and "no worse" if f(x_T) <= f(x_h) + this * (1 + |f(x_h)|) + ||grad f(x_h)||_1 r_h, r_h
  /// the homotopy point's natural residual: that point is not complementary, so its f may sit
  /// below every complementary one by about what its residual is worth at first order. A point
  /// further away is accepted too when it is better by more than this.
  double endgame_objective_slack = 1e-3;
  /// At the endgame's point: the free side of a pair within this of 0 makes the pair biactive
  /// for the stationarity decision (Ipopt leaves active bounds ~1e-9 inside).
  double endgame_active_tolerance = 1e-7;
  /// Decide the stationarity type at the endgame's point (MpccResult::stationarity).
  bool analyze_stationarity = true;
  /// At most this many branch NLPs leave a biactive point that is not S along the side with a
  /// negative multiplier (each kept only if f falls).
  int endgame_max_escapes = 3;
  /// Ipopt bound_push of a cold first stage (every strategy): how far inside its bounds each
  /// variable starts. Every pair variable a, b >= 0 then starts at >= 0.5, inside the loose
  /// first stage (relax a b <= 0.1, FB a b = sigma^2/2) rather than 0.01 from its bound.
  /// Measured, cold solves of the three examples with multistart seeds 0-7 (iterations summed
  /// per strategy; before: 0.01, fb 0.1): relax 4030 -> 3100, fb 17745 -> 6788 (failed runs
  /// 5 -> 1 of 24), alm 8073 -> 7500; seed 0 alone, relax: ball 153 -> 116, hop 106 -> 125,
  /// platform 156 -> 115. Relax gained at any of 0.2-0.7; fb is fragile below 0.5 (0.3: ball
  /// seeds 0-1 over 3000 iterations; 0.4: 3 failures).
  double cold_bound_push = 0.5;
  /// Barrier parameter for the warm-started stages (each starts close to its solution).
  double warm_mu_init = 1e-5;
  /// bound_push/bound_frac for warm-started stages. Ipopt uses it only for a stage that starts
  /// without duals (a --warm-start's first stage); a stage that takes the previous stage's
  /// duals is pushed by SolverOptions::warm_start_bound_push instead.
  double warm_bound_push = 1e-6;
  bool warm_start_duals = true;  ///< pass the previous stage's multipliers on
  /// NLP tolerance of the intermediate stages: only the last stage needs a tight answer.
  double intermediate_tolerance = 1e-3;
  /// NLP tolerance of every ALM stage (all are intermediate): the first-order update
  /// mu <- mu + rho c assumes each inner solve is stationary, so ALM keeps the tighter
  /// 1e-4 (at 1e-3 the alm + NLopt run of exercise 59.3b missed x = 3 by 0.027).
  double alm_inner_tolerance = 1e-4;
  /// Ipopt mu_strategy of a cold first stage; empty: the strategy's own choice
  /// (relax: "adaptive", hop 321 -> 119 iterations; fb/alm: the NLP options', since
  /// adaptive sent FB on the ball into a failed restoration).
  std::string cold_mu_strategy;
  /// Ipopt mu_strategy of the stages after the first, each warm-started from the previous
  /// one (empty: the NLP options'; with "adaptive" Ipopt ignores warm_mu_init; ALM keeps
  /// monotone, see AugmentedLagrangianComplementarity). The adaptive barrier update
  /// (quality-function oracle) lets a stage that starts near its solution finish in 3-5
  /// iterations instead of walking mu down monotonically (measured on relax and fb).
  std::string warm_mu_strategy = "adaptive";
  /// Relaxation: a warm start (`Solve(..., warm = true)`) starts at the first stage with
  /// eps <= this even when its guess satisfies no stage (inf: only the satisfied stages are
  /// skipped). Library guesses (hopper-platform families) still violate non-penetration by
  /// phi lambda_n = 0.25-1.7 at a few knots; median iterations from the nearest neighbour, held-apart /
  /// hard family: all 4 stages 64 / 77, from eps 1e-3 46 / -, from 1e-5 34 / 54, 1e-7 alone 51 / 65.
  double relax_warm_start_eps = 1e-5;
};

/// One NLP solve of the homotopy.
struct MpccStage {
  double parameter = 0.0;  ///< eps, sigma or rho
  SolveStatus status = SolveStatus::kError;
  int iterations = 0;
  double objective = 0.0;
  double complementarity = 0.0;
  double solve_time_s = 0.0;
};

/// What the endgame (59.3.5, TNLP from the homotopy's last point) did.
struct MpccEndgame {
  bool attempted = false;
  bool accepted = false;       ///< the returned point is the TNLP's (exactly complementary)
  std::string tightened;       ///< "biactive" (TNLP with the biactive pairs' both sides fixed) | "branch"
  std::string reason;          ///< why accepted or not
  int pairs_G = 0, pairs_H = 0, pairs_biactive = 0;  ///< index sets of the last TNLP tried
  SolveStatus status = SolveStatus::kError;          ///< of the last TNLP tried
  int iterations = 0;          ///< over the TNLPs tried
  double solve_time_s = 0.0;
  double distance = 0.0;          ///< ||x_T - x_h||_inf / (1 + ||x_h||_inf)
  double objective_change = 0.0;  ///< f(x_T) - f(x_h)
};

/// The outcome of an MPCC solve. Statuses (docs/mpcc.md): kSolved only if the NLP tolerances
/// held at the returned point (the last NLP solved to SolverOptions::tolerance and, on dense
/// problems, some multiplier vector fits its KKT conditions) and the natural residual is
/// within ContinuationOptions::complementarity_tolerance; kAcceptable when the NLP met only
/// looser tolerances; kInfeasible when the point is not complementary (message: the residual
/// and why the endgame did not help); kMaxIter (iteration or time limit), kDiverged, kError.
struct MpccResult {
  SolveStatus status = SolveStatus::kError;
  std::string message;
  std::string method;
  /// The returned point; x has dim mpcc.nlp().num_variables(). After an accepted endgame the
  /// duals are the TNLP's (dim of the MPCC's own rows), else the last homotopy stage's.
  PrimalDual solution;
  double objective = 0.0;  ///< f(x) of the MPCC (without penalty terms)
  ComplementarityMeasure complementarity;  ///< at the returned point
  /// = complementarity.natural_residual (max_i |min(G_i, H_i)|), the success measure.
  double complementarity_violation = 0.0;
  double constraint_violation = 0.0;
  int iterations = 0;  ///< summed over stages
  double solve_time_s = 0.0;
  std::vector<MpccStage> stages;
  MpccEndgame endgame;
  /// Type at the returned point, decided over the multiplier set (stationarity.h); kUndecided
  /// with a detail when the endgame was not accepted or the analysis is switched off.
  StationarityReport stationarity;
};

/// Progress of a homotopy: the stage and its parameter, plus the NLP iteration.
struct MpccProgress {
  int stage = 0;
  double parameter = 0.0;
  IterationInfo iteration;
  double complementarity = 0.0;  ///< natural residual max_i |min(a_i, b_i)| at iteration.x (pair variables)
  double complementarity_product = 0.0;  ///< max_i |a_i b_i| (information)
  bool endgame = false;          ///< the iteration is the endgame's TNLP
};
using MpccProgressCallback = std::function<bool(const MpccProgress&)>;

/// @brief Solves an Mpcc by one complementarity method.
class ComplementarityStrategy {
 public:
  explicit ComplementarityStrategy(ContinuationOptions options) : options_(options) {}
  virtual ~ComplementarityStrategy() = default;
  virtual ComplementarityMethod method() const = 0;
  /// Solves from `start`: x over all variables (optionally with duals), or x over the user's
  /// own variables only (dim mpcc.num_user_variables()), the lifted slacks then filled in
  /// from it. A `warm` start (e.g. a
  /// neighbouring solution, 59.8) skips the homotopy stages its own
  /// complementarity violation already satisfies and starts the barrier small.
  MpccResult Solve(const Mpcc& mpcc, NlpSolver& solver, const PrimalDual& start, const SolverOptions& nlp,
                   const MpccProgressCallback& progress = {}, bool warm = false) const;

 protected:
  /// The homotopy's parameters, in order.
  virtual std::vector<double> Schedule() const = 0;
  /// Largest max |a b| that a stage with this parameter tolerates (inf: any).
  virtual double ToleratedViolation(double) const { return kInf; }
  /// A warm start skips the stages whose parameter is above this (kInf: none).
  virtual double WarmStartParameter() const { return kInf; }
  /// Ipopt mu_strategy for a cold first stage (empty: the NLP options').
  virtual std::string ColdMuStrategy() const { return {}; }
  /// NLP tolerance of the stages before the last.
  virtual double IntermediateTolerance() const { return options_.intermediate_tolerance; }
  /// Ipopt mu_strategy of the stages after the first (empty: the NLP options').
  virtual std::string WarmMuStrategy() const { return options_.warm_mu_strategy; }
  /// Adds the complementarity treatment to a copy of the NLP; returns a setter for the parameter.
  virtual std::function<void(Problem&, double)> Build(const Mpcc& mpcc, Problem& problem) const = 0;
  /// Called after each stage (ALM updates multipliers and penalty); returns false to stop.
  virtual bool AfterStage(const Mpcc&, const Eigen::VectorXd&, std::vector<double>&) const { return true; }

  ContinuationOptions options_;
};

/// Scholtes relaxation a b <= eps with continuation (59.3.1).
class ComplementarityRelaxation final : public ComplementarityStrategy {
 public:
  using ComplementarityStrategy::ComplementarityStrategy;
  ComplementarityMethod method() const override { return ComplementarityMethod::kRelaxation; }

 protected:
  std::vector<double> Schedule() const override;
  double ToleratedViolation(double eps) const override { return eps; }
  double WarmStartParameter() const override { return options_.relax_warm_start_eps; }
  /// From the interpolated guess, the first relaxed NLP took 273 monotone iterations on
  /// the hop and 76 with the adaptive barrier (ball 72 -> 103; sum over seeds still lower).
  std::string ColdMuStrategy() const override { return "adaptive"; }
  std::function<void(Problem&, double)> Build(const Mpcc& mpcc, Problem& problem) const override;
};

/// Smoothed Fischer–Burmeister psi_sigma(a, b) = 0 with sigma continuation (59.3.2).
class FischerBurmeisterSmoothing final : public ComplementarityStrategy {
 public:
  using ComplementarityStrategy::ComplementarityStrategy;
  ComplementarityMethod method() const override { return ComplementarityMethod::kFischerBurmeister; }

 protected:
  std::vector<double> Schedule() const override;
  /// The smoothed path a b = sigma^2/2 lies strictly inside a, b > 0, so FB needs the cold
  /// start pushed inside (ContinuationOptions::cold_bound_push; from Ipopt's 0.01 the ball went
  /// straight into a failed restoration phase).
  double ToleratedViolation(double sigma) const override { return 0.5 * sigma * sigma; }
  std::function<void(Problem&, double)> Build(const Mpcc& mpcc, Problem& problem) const override;
};

/// Augmented Lagrangian outer loop on c = a b (59.3.3).
class AugmentedLagrangianComplementarity final : public ComplementarityStrategy {
 public:
  using ComplementarityStrategy::ComplementarityStrategy;
  ComplementarityMethod method() const override { return ComplementarityMethod::kAugmentedLagrangian; }

 protected:
  std::vector<double> Schedule() const override;
  double IntermediateTolerance() const override { return options_.alm_inner_tolerance; }
  /// Monotone: ALM stops on max |a b| of the slack variables, and with the adaptive
  /// barrier the lifting rows of the ball (pyramid) were left loose enough that the
  /// trajectory's own complementarity came out 1.5e-6 (measured).
  std::string WarmMuStrategy() const override { return {}; }
  std::function<void(Problem&, double)> Build(const Mpcc& mpcc, Problem& problem) const override;
  bool AfterStage(const Mpcc& mpcc, const Eigen::VectorXd& x, std::vector<double>& schedule) const override;

 private:
  struct State;
  mutable std::shared_ptr<State> state_;
};

std::unique_ptr<ComplementarityStrategy> MakeStrategy(ComplementarityMethod m,
                                                      const ContinuationOptions& options = {});

}  // namespace footfall::cito
