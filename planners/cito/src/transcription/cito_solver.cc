#include "footfall/cito/transcription/cito_solver.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>

#include "footfall/cito/mpcc/stationarity.h"
#include "footfall/cito/plan/quadruped_plan.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/text.h"

namespace footfall::cito {

namespace {

// A Plan carries q, v, u, lambda_n and lambda_t but not the friction multipliers (cone: the
// sliding speed gamma; pyramid: beta+-, zeta), which GuessFromPlan leaves at 0. A contact that
// slides in the plan then violates maximum dissipation by face * |v_t| (measured on the
// hopper-platform library guesses: max |a b| 1-40, so the warm solve ran every homotopy stage).
// The values consistent with the plan are speed = |v_t| and, for the pyramid, beta+- = max(+-lambda_t, 0).
void FrictionMultipliersFromPlan(const CitoTranscription& tr, Eigen::VectorXd& x) {
  const int num_contacts = tr.model().num_contacts();
  if (num_contacts <= 0) return;
  const Problem& nlp = tr.mpcc().nlp();
  const bool pyramid = tr.spec().friction == FrictionModel::kPyramid;
  const int offset = nlp.variable_set(pyramid ? "beta_zeta" : "gamma").offset;
  // With the speed at 0 the sliding slacks are max(+-v_t, 0): their sum is |v_t|.
  for (const auto& pr : tr.mpcc().pairs()) {
    const bool plus = pr.name.rfind("MaximumDissipation+[", 0) == 0;
    if (!plus && pr.name.rfind("MaximumDissipation-[", 0) != 0) continue;
    int k = 0, c = 0;
    if (std::sscanf(pr.name.c_str() + 20, "%d][%d]", &k, &c) != 2) continue;
    const int slot = k * num_contacts + c;
    const int speed = pyramid ? offset + 3 * slot + 2 : offset + slot;
    if (plus) x[speed] = 0.0;  // the + pair of a slot comes first
    x[speed] += x[pr.b];
    if (pyramid) {
      const double lt = x[tr.lambda_t_index(k) + c];
      x[offset + 3 * slot + (plus ? 0 : 1)] = std::max(plus ? lt : -lt, 0.0);
    }
  }
  x = x.cwiseMax(nlp.x_lower()).cwiseMin(nlp.x_upper());
  tr.mpcc().InitializeSlacks(x);
}

/// CitoProgress of the strategy's MpccProgress: iterations counted over all stages.
MpccProgressCallback CountingProgress(const CitoProgressCallback& progress) {
  if (!progress) return {};
  struct Count {
    int done_before_stage = 0, last_stage = 0, last_iteration = 0;
  };
  auto count = std::make_shared<Count>();
  return [progress, count](const MpccProgress& p) {
    if (p.stage != count->last_stage) {
      count->done_before_stage += count->last_iteration;
      count->last_stage = p.stage;
    }
    count->last_iteration = p.iteration.iteration;
    return progress(CitoProgress{p.stage, p.parameter, p.iteration.iteration,
                                 count->done_before_stage + p.iteration.iteration, p.iteration.objective,
                                 p.iteration.constraint_violation, p.complementarity});
  };
}

/// What the strategy's result says of the solve, for any model; then the verdict of the
/// independent check (plan.check, filled by the caller) and, when asked, the stationarity type.
void FinishPlan(const Mpcc& mpcc, const MpccResult& r, const CitoSolveOptions& options, Plan& plan) {
  plan.status = ToString(r.status);
  plan.message = r.message;
  plan.cost = r.objective;
  plan.iterations = r.iterations;
  plan.solve_time_s = r.solve_time_s;
  plan.solver_complementarity = r.complementarity.natural_residual;
  plan.solver_complementarity_product = r.complementarity.product;
  plan.endgame = !r.endgame.attempted ? "off"
                 : (r.endgame.accepted ? "accepted: " : "not accepted: ") + r.endgame.reason;
  plan.endgame_time_s = r.endgame.solve_time_s;
  for (const auto& s : r.stages)
    plan.stages.push_back({s.parameter, ToString(s.status), s.iterations, s.objective, s.complementarity,
                           s.solve_time_s});
  if (Succeeded(r.status) && !plan.check.valid) {
    plan.status = ToString(SolveStatus::kInfeasible);
    plan.message = "solver reported " + ToString(r.status) + " but the plan fails the independent check";
  }
  if (options.analyze_stationarity) {
    // At the endgame's TNLP point the type is decided there (complementarity.h); otherwise
    // the TNLP is solved from the returned point.
    StationarityReport rep = r.stationarity;
    if (!r.endgame.accepted || rep.method.empty()) {
      auto ipopt = MakeIpoptSolver();
      rep = AnalyzeStationarity(mpcc, r.solution.x, *ipopt);
    }
    plan.stationarity = ToString(rep.type);
    plan.biactive_pairs = static_cast<int>(rep.biactive.size());
    plan.stationarity_method = rep.method;
    plan.multipliers_unique = rep.uniqueness_known && rep.multipliers_unique;
  }
}

QuadrupedTolerances QuadrupedTolerancesOf(const PlanTolerances& t) {
  QuadrupedTolerances q;
  q.dynamics = t.dynamics;
  q.complementarity = t.complementarity;
  q.penetration = t.penetration;
  q.friction = t.friction;
  q.swept = t.swept;
  return q;
}

Plan SolveQuadrupedProblem(const ProblemDefinition& problem, const CitoSolveOptions& options,
                           const CitoProgressCallback& progress) {
  const SolveSettings& st = problem.settings;
  const QuadrupedSpec& spec = *problem.quadruped;
  Plan plan = ToPlan(spec, QuadrupedPlan{});
  plan.strategy = ToString(st.strategy);
  plan.contact_phases = PhasesOfSchedule(spec.contact_schedule, spec.dt);
  if (st.backend != "ipopt") {  // a job's backend overrides the file's, which the parser checked
    plan.status = ToString(SolveStatus::kError);
    plan.message = "backend: the quadruped solves with ipopt only, got '" + Excerpt(st.backend) + "'";
    return plan;
  }
  try {
    const QuadrupedTranscription transcription(spec);
    PrimalDual start;
    start.x = options.warm_start ? transcription.GuessFromTrajectory(QuadrupedKnotsOf(*options.warm_start))
                                 : transcription.mpcc().nlp().x_initial();
    auto solver = MakeSolver(st.backend);
    ContinuationOptions continuation = st.continuation;
    continuation.analyze_stationarity = options.analyze_stationarity;
    const MpccResult r = MakeStrategy(st.strategy, continuation)
                             ->Solve(transcription.mpcc(), *solver, start, st.nlp, CountingProgress(progress),
                                     options.warm_start != nullptr);
    QuadrupedPlan solved;
    solved.strategy = plan.strategy;
    solved.trajectory = transcription.ExtractTrajectory(r.solution.x);
    // The solver's word is not trusted: validity recomputed from the knots (quadruped_validation.cc).
    solved.check = CheckQuadrupedPlan(spec, solved.trajectory, QuadrupedTolerancesOf(st.tolerances));
    plan = ToPlan(spec, solved);
    plan.contact_phases = PhasesOfSchedule(spec.contact_schedule, spec.dt);
    FinishPlan(transcription.mpcc(), r, options, plan);
  } catch (const std::exception& e) {
    plan.status = ToString(SolveStatus::kError);
    plan.message = e.what();
  }
  return plan;
}

}  // namespace

PlanCheck CheckPlanOf(const ProblemDefinition& problem, const Plan& plan) {
  if (!problem.quadruped) return CheckPlan(plan, *problem.model, problem.spec, problem.settings.tolerances);
  const std::vector<QuadrupedKnot> knots = QuadrupedKnotsOf(plan);
  if (static_cast<int>(knots.size()) != problem.quadruped->steps + 1)
    throw std::invalid_argument("the plan has " + std::to_string(knots.size()) + " knots, the problem " +
                                std::to_string(problem.quadruped->steps + 1));
  return ToPlanCheck(CheckQuadrupedPlan(*problem.quadruped, knots, QuadrupedTolerancesOf(problem.settings.tolerances)));
}

TaskCheck CheckTaskOf(const ProblemDefinition& problem, const Plan& plan, double tolerance) {
  if (problem.quadruped) return CheckQuadrupedTask(*problem.quadruped, plan, tolerance);
  return CheckPlanMeetsTask(plan, *problem.model, problem.spec, tolerance);
}

double DiscoveredContactImpulse(const ProblemDefinition& problem) {
  if (problem.quadruped) return 1e-3 * problem.quadruped->robot.mass * 9.81 * problem.quadruped->dt;
  return DiscoveredContactImpulse(*problem.model, problem.spec);
}

void UseScheduleOf(const Plan& seed, ProblemDefinition& problem) {
  const auto schedule = ScheduleFromPlan(seed, DiscoveredContactImpulse(problem));
  if (!problem.quadruped) {
    problem.spec.contact_schedule = schedule;
    return;
  }
  auto spec = std::make_shared<QuadrupedSpec>(*problem.quadruped);
  spec->contact_schedule = schedule;
  problem.spec.contact_schedule = schedule;
  problem.quadruped = std::move(spec);
}

bool RecomputeDerivedFields(const ProblemDefinition& problem, Plan& plan) {
  if (!problem.quadruped) return false;
  const std::vector<Knot> before = plan.trajectory;
  RecomputeQuadrupedFields(*problem.quadruped, plan);
  for (size_t k = 0; k < before.size(); ++k) {
    const Knot &a = before[k], &b = plan.trajectory[k];
    auto same = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) { return x.size() == y.size() && x == y; };
    auto same_vectors = [&](const std::vector<Eigen::VectorXd>& x, const std::vector<Eigen::VectorXd>& y) {
      if (x.size() != y.size()) return false;
      for (size_t i = 0; i < x.size(); ++i)
        if (!same(x[i], y[i])) return false;
      return true;
    };
    if (!same(a.lambda_n, b.lambda_n) || !same(a.lambda_t, b.lambda_t) || !same(a.phi, b.phi) ||
        !same_vectors(a.contact_point, b.contact_point) || !same_vectors(a.contact_normal, b.contact_normal))
      return true;
  }
  return false;
}

void CheckWarmStart(const Plan& warm, const ProblemDefinition& problem, const std::string& field) {
  if (problem.quadruped) {
    if (!warm.model.empty() && warm.model != "quadruped")
      throw ProblemError(field, "the plan is for model '" + Excerpt(warm.model) + "', the problem is 'quadruped'");
    if (static_cast<int>(warm.trajectory.size()) != problem.quadruped->steps + 1)
      throw ProblemError(field, "the plan has " + std::to_string(warm.trajectory.size()) + " knots, the problem has " +
                                    std::to_string(problem.quadruped->steps + 1) + " (horizon.steps + 1)");
    try {
      QuadrupedKnotsOf(warm);
    } catch (const std::invalid_argument& e) {
      throw ProblemError(field, e.what());
    }
    return;
  }
  const ContactModel& model = *problem.model;
  if (!warm.model.empty() && warm.model != model.name())
    throw ProblemError(field, "the plan is for model '" + Excerpt(warm.model) + "', the problem is '" + model.name() + "'");
  const int knots = problem.spec.steps + 1;
  if (static_cast<int>(warm.trajectory.size()) != knots)
    throw ProblemError(field, "the plan has " + std::to_string(warm.trajectory.size()) + " knots, the problem has " +
                                  std::to_string(knots) + " (horizon.steps + 1)");
  for (int k = 0; k < knots; ++k) {
    const Knot& kn = warm.trajectory[static_cast<size_t>(k)];
    const auto fits = [&](const Eigen::VectorXd& v, const char* name, int size, const char* what) {
      if (v.size() != size)
        throw ProblemError(field, "knot " + std::to_string(k) + " has " + std::to_string(v.size()) + " " + name +
                                      ", the model has " + std::to_string(size) + " " + what);
      if (!v.allFinite()) throw ProblemError(field, "knot " + std::to_string(k) + ": " + name + " is not finite");
    };
    fits(kn.q, "q", model.nq(), "coordinates");
    fits(kn.v, "v", model.nq(), "coordinates");
    if (k + 1 < knots) {  // the last knot carries no inputs or impulses
      if (kn.u.size()) fits(kn.u, "u", model.nu(), "inputs");
      if (kn.lambda_n.size()) fits(kn.lambda_n, "lambda_n", model.num_contacts(), "contacts");
      if (kn.lambda_t.size()) fits(kn.lambda_t, "lambda_t", model.num_contacts(), "contacts");
    }
  }
}

Plan SolveCito(const ProblemDefinition& problem, const CitoSolveOptions& options,
               const CitoProgressCallback& progress) {
  if (problem.quadruped) return SolveQuadrupedProblem(problem, options, progress);
  const SolveSettings& st = problem.settings;
  Plan plan;
  plan.model = problem.model->name();
  plan.strategy = ToString(st.strategy);
  plan.solver = st.backend;
  plan.contact_phases = PhasesOfSchedule(problem.spec.contact_schedule, problem.spec.dt);
  plan.dt = problem.spec.dt;
  try {
    CitoTranscription transcription(problem.model, problem.spec);
    PrimalDual start;
    start.x = options.warm_start ? transcription.GuessFromPlan(*options.warm_start) : transcription.InitialGuess();
    if (options.warm_start) FrictionMultipliersFromPlan(transcription, start.x);
    if (!options.warm_start && options.seed != 0) start.x = transcription.PerturbGuess(start.x, options.seed);
    auto solver = MakeSolver(st.backend);
    // The multiplier-set analysis runs only when asked for (--stationarity): a plain solve
    // does not pay for it (ball_throw: ~50 ms of least squares on a 0.06 s solve).
    ContinuationOptions continuation = st.continuation;
    continuation.analyze_stationarity = options.analyze_stationarity;
    auto strategy = MakeStrategy(st.strategy, continuation);
    const MpccResult r =
        strategy->Solve(transcription.mpcc(), *solver, start, st.nlp, CountingProgress(progress),
                        options.warm_start != nullptr);
    Plan extracted = transcription.ExtractPlan(r.solution.x);
    extracted.strategy = plan.strategy;
    extracted.solver = plan.solver;
    extracted.contact_phases = plan.contact_phases;
    plan = std::move(extracted);
    // The solver's word is not trusted: recompute validity from the trajectory.
    plan.check = CheckPlan(plan, *problem.model, problem.spec, st.tolerances);
    plan.flight_energy = FlightEnergyBalance(plan, *problem.model);
    FinishPlan(transcription.mpcc(), r, options, plan);
  } catch (const std::exception& e) {
    plan.status = ToString(SolveStatus::kError);
    plan.message = e.what();
  }
  return plan;
}

QuadrupedPlan SolveQuadruped(const QuadrupedSpec& spec, ComplementarityMethod method, const SolverOptions& nlp,
                             const ContinuationOptions& continuation) {
  ProblemDefinition problem;
  problem.quadruped = std::make_shared<const QuadrupedSpec>(spec);
  problem.spec.model = "quadruped";
  problem.spec.steps = spec.steps;
  problem.spec.dt = spec.dt;
  problem.settings.strategy = method;
  problem.settings.nlp = nlp;
  problem.settings.continuation = continuation;
  const Plan plan = SolveCito(problem);
  QuadrupedPlan out;
  out.status = plan.status;
  out.message = plan.message;
  out.strategy = plan.strategy;
  out.cost = plan.cost;
  out.dt = plan.dt;
  out.iterations = plan.iterations;
  out.solve_time_s = plan.solve_time_s;
  out.solver_complementarity = plan.solver_complementarity;
  if (plan.trajectory.size() >= 2) {
    out.trajectory = QuadrupedKnotsOf(plan);
    out.check = CheckQuadrupedPlan(spec, out.trajectory);
  }
  return out;
}

}  // namespace footfall::cito
