#pragma once
/// @file warm_start_generator.h
/// @brief The warm-start generator of the design card: problem -> features ->
/// k nearest library entries -> adapted candidates (+ their blend), within a
/// time budget. Plain C++; the DDS service (footfall-warmstart) wraps it.

#include <chrono>
#include <string>
#include <vector>

#include "footfall/warmstart/adaptation.h"
#include "footfall/warmstart/trajectory_library.h"

namespace footfall::warmstart {

struct GeneratorOptions {
  int k = 3;                          ///< neighbours retrieved
  bool blend = true;                  ///< also offer the distance-weighted blend of the k
  std::chrono::milliseconds budget{500};  ///< candidates not adapted by then are dropped
  ProjectionOptions projection;
};

struct GeneratorResult {
  std::vector<Candidate> candidates;  ///< nearest first, the blend last
  std::string message;                ///< why there are none (empty library, no compatible entry...)
  double compute_time_s = 0.0;
};

/// Candidates for `problem` from `library` (marks the returned entries as used).
GeneratorResult GenerateWarmStarts(TrajectoryLibrary& library, const cito::ProblemDefinition& problem,
                                   const GeneratorOptions& options = {});

/// A library entry from a solved plan of `problem_yaml` (features and signature computed here).
/// Throws cito::ProblemError for a bad problem text.
LibraryEntry MakeEntry(const std::string& id, const std::string& problem_yaml, const cito::Plan& plan);
/// The same when the caller has already parsed `problem_yaml` into `problem`.
LibraryEntry MakeEntry(const std::string& id, const std::string& problem_yaml, const cito::ProblemDefinition& problem,
                       const cito::Plan& plan);

}  // namespace footfall::warmstart
