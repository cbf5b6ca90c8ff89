#pragma once
/// @file cito_solver.h
/// @brief One CITO solve end to end: transcription, homotopy, plan
/// extraction, independent validation, optional stationarity analysis.

#include <functional>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/problem_file.h"

namespace footfall::cito {

/// Progress of a CITO solve (every NLP iteration of every stage).
struct CitoProgress {
  int stage = 0;
  double parameter = 0.0;
  int iteration = 0;        ///< within the stage
  int total_iterations = 0; ///< over all stages so far
  double objective = 0.0;
  double constraint_violation = 0.0;
  double complementarity = 0.0;
};
/// Return false to cancel.
using CitoProgressCallback = std::function<bool(const CitoProgress&)>;

struct CitoSolveOptions {
  const Plan* warm_start = nullptr;  ///< same model and N
  bool analyze_stationarity = false; ///< S/M/C type of the result (one more NLP solve)
  unsigned seed = 0;                 ///< != 0: a perturbed cold guess (multistart)
};

/// Whether `warm` can start a solve of `problem`: its model, its number of knots (steps + 1), the
/// size of every knot's q, v (nq), u (nu) and lambda_n, lambda_t (contacts) before the last, all
/// finite. @throws ProblemError with field `field` (e.g. "--warm-start", "warm_start_json") saying
/// what does not fit, e.g. "knot 3 has 2 coordinates q, the model has 5".
void CheckWarmStart(const Plan& warm, const ProblemDefinition& problem, const std::string& field);

/// The independent check of `plan` against `problem`'s model (CheckPlan for the planar models,
/// CheckQuadrupedPlan for the quadruped). @throws std::invalid_argument if the sizes do not fit.
PlanCheck CheckPlanOf(const ProblemDefinition& problem, const Plan& plan);
/// What `plan` must meet of `problem`'s task (CheckPlanMeetsTask, CheckQuadrupedTask).
TaskCheck CheckTaskOf(const ProblemDefinition& problem, const Plan& plan, double tolerance = 1e-6);

/// The impulse above which a discovered plan's contact counts as pushing (1e-3 m g h), for its
/// schedule (ScheduleFromPlan): the phase-based refinement of a discovered gait.
double DiscoveredContactImpulse(const ProblemDefinition& problem);
/// Gives `problem` the contact schedule of `seed` (stance where it pushes), for any model.
void UseScheduleOf(const Plan& seed, ProblemDefinition& problem);

/// Recomputes what a plan derives from its knots and impulses: the quadruped's lambda_n,
/// lambda_t, phi and contact vectors (RecomputeQuadrupedFields); a planar plan is left as it is.
/// True if any of them differed, so that a receiver publishes its own serialization rather than
/// the text it got. @throws std::invalid_argument if the sizes do not fit.
bool RecomputeDerivedFields(const ProblemDefinition& problem, Plan& plan);

/// Solves `problem` with its settings. Never throws for numerical failure: the
/// plan's status says what happened; `check` holds the independent validation.
Plan SolveCito(const ProblemDefinition& problem, const CitoSolveOptions& options = {},
               const CitoProgressCallback& progress = {});

/// Solves a quadruped instance with `method` (SolveCito of a problem holding `spec`), its result
/// as the quadruped's own knots; never throws for numerical failure.
QuadrupedPlan SolveQuadruped(const QuadrupedSpec& spec, ComplementarityMethod method, const SolverOptions& nlp = {},
                             const ContinuationOptions& continuation = {});

}  // namespace footfall::cito
