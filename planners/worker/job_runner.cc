#include "job_runner.h"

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
      options.warm_start = &warm;
    }
    options.seed = job.seed;
  } catch (const ProblemError& e) {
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
  return SolveCito(def, options, progress);
}

}  // namespace footfall::planner
