#pragma once
/// @file resolve.h
/// @brief `footfall-replay --resolve`: reruns a recorded request's jobs through the planner's own job
///        runner (planners/worker/job_runner.h) and compares each with its recorded result.
///
/// A request's jobs are the `footfall/job` samples with its request_id (the last attempt of each
/// job_id); each carries all a solve needs: the problem text, strategy, backend, warm start (as the
/// gateway gave it, e.g. the warm-start service's candidate) and seed. Its recorded result is the
/// `footfall/job_result` sample of the same job_id and attempt. The solves are deterministic (same
/// input, same floating-point operations: Ipopt with Footfall's LDL^T or MUMPS, one thread), so status,
/// cost and iteration count match exactly; the exceptions (docs/logs.md, "Re-solve"): a job that was
/// cancelled (its request ended first: SOLVE_CANCELLED) and a solve stopped by a wall-clock limit
/// (the problem's time limit) can end elsewhere; they are reported "not comparable", not as mismatches.

#include <optional>
#include <string>
#include <vector>

#include "footfall/cito/plan/plan.h"
#include "footfall/logs/mcap.h"

namespace footfall::logs {

/// @brief One job of the request, recorded and re-solved.
struct ResolvedJob {
  std::string job_id, strategy, backend;
  unsigned seed = 0, attempt = 0;
  bool has_recorded = false;  ///< a result of this attempt is in the log
  std::string recorded_status;
  double recorded_cost = 0;
  unsigned recorded_iterations = 0;
  std::string recorded_message;
  cito::Plan resolved;        ///< the rerun's plan
  double max_q_difference = 0, max_v_difference = 0, max_u_difference = 0;  ///< over all knots; NaN: no trajectory to compare
  bool comparable = true;     ///< false: cancelled or stopped by the clock (see above)
  bool matches = false;       ///< status, cost and iterations equal, trajectories equal to 1e-12
};

/// @brief The outcome of a re-solve.
struct ResolveReport {
  std::string request_id;
  std::vector<ResolvedJob> jobs;
  /// Every comparable job matches.
  bool AllMatch() const;
};

/// Reruns the jobs of `request_id` recorded in `log`.
/// @throws std::runtime_error naming the file and the request if it has no job in the log.
ResolveReport Resolve(const McapReader& log, const std::string& request_id);

/// The report as text lines ("job r-1/0 relax/ipopt: recorded solved cost 3.1 it 57; resolved ...").
std::string FormatResolveReport(const ResolveReport& report);

}  // namespace footfall::logs
