#pragma once
/// @file adaptation.h
/// @brief Turning a retrieved trajectory into an initial guess for a new
/// problem (59.8.2): resample to the new horizon, shift and blend towards the
/// new boundary conditions, then project onto the time-stepping dynamics with
/// a few Gauss–Newton steps so the guess is nearly dynamically consistent.
///
/// The projection is the minimum-norm correction of the linearised dynamics,
///   dx = -J^T (J J^T + beta I)^{-1} r,
/// over the free variables (boundary-fixed entries keep their exact values),
/// with J J^T factorized by CHOLMOD (SuiteSparse): J is the sparse Jacobian of
/// the TimeSteppingDynamics and SemiImplicitEuler rows (59.2.2, 59.2.3).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/problem_file.h"

namespace footfall::warmstart {

/// Resamples `plan` to `steps` steps of `dt`: q, u and contact forces
/// (impulse / dt) interpolated in normalised time s = t / T; impulses
/// re-scaled to the new dt; v re-derived from q by the semi-implicit Euler
/// rule v_{k+1} = (q_{k+1} - q_k) / dt.
cito::Plan Resample(const cito::Plan& plan, int steps, double dt);

/// Shifts a plan of the new horizon towards the new boundary conditions:
/// q_k += (1 - s_k) d_0 + s_k d_N with d_0 = q_initial - q_0 and d_N = q_final - q_N on the fixed
/// entries. A free final height (q[1] of the planar models) follows the change of terrain height
/// under the final contact point between `from` and `to`. Velocities are re-derived from q.
cito::Plan ShiftTowards(const cito::Plan& plan, const cito::ProblemDefinition& from,
                        const cito::ProblemDefinition& to);

struct ProjectionOptions {
  int max_iterations = 15;  ///< Gauss-Newton steps, each one CHOLMOD factorization (~1 ms on the hopper)
  double tolerance = 1e-8;   ///< stop when max |r| is below
  double regularization = 1e-9;  ///< beta in (J J^T + beta I)
};

struct ProjectionReport {
  double residual_before = 0.0;  ///< max |dynamics residual| of the guess
  double residual_after = 0.0;
  int iterations = 0;
  bool factorization_failed = false;
};

/// @brief Gauss–Newton projection of an NLP vector onto the dynamics rows of a transcription.
class DynamicsProjection {
 public:
  explicit DynamicsProjection(const cito::CitoTranscription& transcription);
  ~DynamicsProjection();
  /// Max |residual| of the dynamics rows at x.
  double Residual(const Eigen::VectorXd& x) const;
  /// Projects x in place (bounds respected by clipping after each step).
  ProjectionReport Project(Eigen::VectorXd& x, const ProjectionOptions& options = {}) const;

 private:
  struct Impl;
  Impl* impl_;
};

/// @brief A warm-start candidate for one problem.
struct Candidate {
  std::string kind;                   ///< "neighbour" | "blend"
  std::vector<std::string> sources;   ///< library entry ids it came from
  std::vector<double> distances;      ///< their feature distances
  ProjectionReport projection;
  cito::Plan plan;                    ///< the guess, on the problem's horizon (GuessFromPlan accepts it)
};

/// A retrieved plan with the problem it solved.
struct Source {
  std::string id;
  double distance = 0.0;
  const cito::Plan* plan = nullptr;
  const cito::ProblemDefinition* problem = nullptr;
};

/// Resample + shift + projection of one source onto `target`.
Candidate AdaptNeighbour(const Source& source, const cito::ProblemDefinition& target,
                         const cito::CitoTranscription& transcription, const DynamicsProjection& projection,
                         const ProjectionOptions& options = {});

/// Distance-weighted blend (w_i = 1 / (d_i + 0.05), normalised) of the adapted sources'
/// NLP vectors, then projected. Needs at least two sources.
Candidate BlendNeighbours(const std::vector<Source>& sources, const cito::ProblemDefinition& target,
                          const cito::CitoTranscription& transcription, const DynamicsProjection& projection,
                          const ProjectionOptions& options = {});

}  // namespace footfall::warmstart
