#include "footfall/cito/cito_solver.h"

#include <chrono>
#include <exception>

#include "footfall/cito/stationarity.h"
#include "footfall/cito/validation.h"

namespace footfall::cito {

Plan SolveCito(const ProblemDefinition& problem, const CitoSolveOptions& options,
               const CitoProgressCallback& progress) {
  const SolveSettings& st = problem.settings;
  Plan plan;
  plan.model = problem.model->name();
  plan.strategy = ToString(st.strategy);
  plan.solver = st.backend;
  plan.dt = problem.spec.dt;
  try {
    CitoTranscription transcription(problem.model, problem.spec);
    PrimalDual start;
    start.x = options.warm_start ? transcription.GuessFromPlan(*options.warm_start) : transcription.InitialGuess();
    if (!options.warm_start && options.seed != 0) start.x = transcription.PerturbGuess(start.x, options.seed);
    auto solver = MakeSolver(st.backend);
    auto strategy = MakeStrategy(st.strategy, st.continuation);
    MpccProgressCallback cb;
    int done_before_stage = 0, last_stage = 0, last_iteration = 0;
    if (progress) {
      cb = [&](const MpccProgress& p) {
        if (p.stage != last_stage) {
          done_before_stage += last_iteration;
          last_stage = p.stage;
        }
        last_iteration = p.iteration.iteration;
        CitoProgress c{p.stage,
                       p.parameter,
                       p.iteration.iteration,
                       done_before_stage + p.iteration.iteration,
                       p.iteration.objective,
                       p.iteration.constraint_violation,
                       p.complementarity};
        return progress(c);
      };
    }
    const MpccResult r =
        strategy->Solve(transcription.mpcc(), *solver, start, st.nlp, cb, options.warm_start != nullptr);
    Plan extracted = transcription.ExtractPlan(r.solution.x);
    extracted.strategy = plan.strategy;
    extracted.solver = plan.solver;
    plan = std::move(extracted);
    plan.status = ToString(r.status);
    plan.message = r.message;
    plan.cost = r.objective;
    plan.iterations = r.iterations;
    plan.solve_time_s = r.solve_time_s;
    plan.solver_complementarity = r.complementarity_violation;
    for (const auto& s : r.stages)
      plan.stages.push_back({s.parameter, ToString(s.status), s.iterations, s.objective, s.complementarity,
                             s.solve_time_s});
    // The solver's word is not trusted: recompute validity from the trajectory.
    plan.check = CheckPlan(plan, *problem.model, problem.spec, st.tolerances);
    if (Succeeded(r.status) && !plan.check.valid) {
      plan.status = ToString(SolveStatus::kInfeasible);
      plan.message = "solver reported " + ToString(r.status) + " but the plan fails the independent check";
    }
    if (options.analyze_stationarity) {
      auto ipopt = MakeIpoptSolver();
      const StationarityReport rep = AnalyzeStationarity(transcription.mpcc(), r.solution.x, *ipopt);
      plan.stationarity = ToString(rep.type);
      plan.biactive_pairs = static_cast<int>(rep.biactive.size());
    }
  } catch (const std::exception& e) {
    plan.status = ToString(SolveStatus::kError);
    plan.message = e.what();
  }
  return plan;
}

}  // namespace footfall::cito
