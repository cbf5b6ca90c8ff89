#include "job_runner.h"

#include <cmath>
#include <utility>

#include "footfall/cito/transcription/problem_file.h"

namespace footfall::planner {

using footfall::cito::Plan;

footfall::cito::Plan RunJob(const JobSpec& job, const std::atomic<bool>& cancel,
                            const std::function<void(const JobProgressUpdate&)>& on_progress,
                            const ProgressThrottle& throttle) {
  using namespace footfall::cito;
  Plan failed;
  failed.status = "error";
  ProblemDefinition def;
  Plan warm;
  CitoSolveOptions options;
  try {
    def = ParseProblem(job.problem_yaml, "problem_yaml");
    if (!job.strategy.empty()) {
      try {
        def.settings.strategy = ParseComplementarityMethod(job.strategy);
      } catch (const std::invalid_argument& e) {
        throw ProblemError("strategy", e.what());
      }
    }
    if (!job.backend.empty()) {
      if (job.backend != "ipopt" && job.backend != "nlopt")
        throw ProblemError("backend", "expected ipopt or nlopt, got '" + job.backend + "'");
      def.settings.backend = job.backend;
    }
    if (!job.warm_start_json.empty()) {
      try {
        warm = PlanFromJson(job.warm_start_json);
      } catch (const std::exception& e) {
        throw ProblemError("warm_start_json", e.what());
      }
      CheckWarmStart(warm, def, "warm_start_json");
      options.warm_start = &warm;
    }
    options.seed = job.seed;
  } catch (const std::exception& e) {  // ProblemError names the field; anything else must not end the worker
    failed.message = e.what();
    return failed;
  }

  auto last = std::chrono::steady_clock::now();
  int last_reported = -throttle.every_iterations;
  auto progress = [&](const CitoProgress& p) {
    if (cancel.load()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (on_progress &&
        (p.total_iterations - last_reported >= throttle.every_iterations || now - last >= throttle.every)) {
      last = now;
      last_reported = p.total_iterations;
      on_progress({job.job_id, p.stage, p.parameter, p.total_iterations, p.objective, p.constraint_violation,
                   p.complementarity});
    }
    return true;
  };
  // Whatever the solve does with a hostile problem, the worker answers: a throw or a non-finite
  // plan is an error result, never the end of the process (issue 13, "No request kills a planner").
  Plan plan;
  try {
    plan = SolveCito(def, options, progress);
  } catch (const std::exception& e) {
    failed.message = std::string("the solve failed: ") + e.what();
    return failed;
  }
  if (const std::string bad = NonFiniteIn(plan); !bad.empty()) {
    failed.message = "the solve produced a non-finite " + bad;
    failed.iterations = plan.iterations;
    failed.solve_time_s = plan.solve_time_s;
    return failed;
  }
  return plan;
}

std::string NonFiniteIn(const footfall::cito::Plan& plan) {
  if (!std::isfinite(plan.cost)) return "cost";
  for (size_t k = 0; k < plan.trajectory.size(); ++k) {
    const auto& knot = plan.trajectory[k];
    using Member = std::pair<const char*, const Eigen::VectorXd*>;
    for (const auto& [name, v] : {Member{"q", &knot.q}, Member{"v", &knot.v}, Member{"u", &knot.u},
                                  Member{"lambda_n", &knot.lambda_n}, Member{"lambda_t", &knot.lambda_t}})
      if (!v->allFinite()) return std::string(name) + " at knot " + std::to_string(k);
    if (!std::isfinite(knot.t)) return "t at knot " + std::to_string(k);
  }
  return "";
}

}  // namespace footfall::planner
