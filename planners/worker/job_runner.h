#pragma once
/// @file job_runner.h
/// @brief What a planner worker does with one job, without any DDS: parse the
/// problem, apply the variant (strategy, backend, warm start, seed), solve with
/// the core, report throttled progress, honour cancellation.

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

#include "footfall/cito/transcription/cito_solver.h"

namespace footfall::planner {

/// @brief One variant of a request, as the worker receives it.
struct JobSpec {
  std::string job_id;
  std::string problem_yaml;
  std::string strategy;          ///< relax | fb | alm; empty = the problem file's
  std::string backend;           ///< ipopt | nlopt; empty = the problem file's
  std::string warm_start_json;   ///< a plan (same model and N) or empty
  unsigned seed = 0;             ///< 0 = unperturbed guess
};

/// @brief Progress as published: throttled to every `every_iterations` or `every`.
struct JobProgressUpdate {
  std::string job_id;
  int stage = 0;
  double parameter = 0.0;
  int iterations = 0;
  double objective = 0.0;
  double constraint_violation = 0.0;
  double complementarity = 0.0;
};

struct ProgressThrottle {
  int every_iterations = 10;
  std::chrono::milliseconds every{100};
};

/// Solves one job. A bad problem or variant gives a plan with status "error"
/// and a message naming the field; `cancel` (checked at every iteration) ends
/// the solve with status "error", message "cancelled". Never throws: a solve that throws, or
/// whose plan holds a NaN or an infinity, gives status "error" with a message saying so.
footfall::cito::Plan RunJob(const JobSpec& job, const std::atomic<bool>& cancel,
                            const std::function<void(const JobProgressUpdate&)>& on_progress,
                            const ProgressThrottle& throttle = {});

/// The first non-finite number of `plan` ("cost", "q at knot 3", ...); empty if every one is finite.
std::string NonFiniteIn(const footfall::cito::Plan& plan);

}  // namespace footfall::planner
