#pragma once
/// @file quadruped_plan.h
/// @brief The single-rigid-body quadruped's plan in plan.json's layout (plan.h), so that the
/// pipeline, the logs and every consumer read one format, and the checks of the task it claims.
///
/// Per knot k: q = [r, theta, p_LF, p_RF, p_LH, p_RH] (18: base position, rotation vector,
/// feet in the world), v = [v, w] (6: base velocity in the world, angular velocity in the base
/// frame), u empty (the body's inputs are the feet's impulses); per foot, over step k -> k+1:
/// contact_impulse = F (world, N s), acting at contact_point = p_{k+1}, where the terrain's normal
/// is contact_normal = n; lambda_n = n . F, lambda_t = |F - n lambda_n| (the tangential impulse's
/// magnitude: its direction is in contact_impulse), phi = the foot's distance at knot k. The last
/// knot has lambda_n = lambda_t = 0 and no contact vectors. contact_impulse is the truth the
/// checks read; the rest is recomputed from it and the knots.

#include <string>
#include <vector>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/quadruped_problem.h"

namespace footfall::cito {

inline constexpr int kQuadrupedCoordinates = 18;
inline constexpr int kQuadrupedVelocities = 6;

/// Names of q's entries: x, y, z, theta_x, theta_y, theta_z, LF_x, LF_y, LF_z, RF_x, ...
std::vector<std::string> QuadrupedCoordinateNames();

/// The plan.json form of `plan` (model "quadruped", integrator newton_euler_trapezoidal).
Plan ToPlan(const QuadrupedSpec& spec, const QuadrupedPlan& plan);

/// The knots of a plan.json plan. @throws std::invalid_argument naming the knot and the field
/// that does not fit ("knot 3: q has 5 entries, the quadruped's has 18"; "knot 3: contact_impulse
/// needs 4 vectors [x, y, z]") or is not finite.
std::vector<QuadrupedKnot> QuadrupedKnotsOf(const Plan& plan);

/// lambda_n, lambda_t, phi and the contact vectors of every knot from its q, v and
/// contact_impulse (the layout above): what a receiver does before trusting a plan.
void RecomputeQuadrupedFields(const QuadrupedSpec& spec, Plan& plan);

/// CheckQuadrupedPlan's numbers in PlanCheck's fields (swept_penetration: the deepest point at
/// the knots or between them, as the planar check's).
PlanCheck ToPlanCheck(const QuadrupedCheck& check);

/// The costs of QuadrupedSpec::Weights that the trajectory determines (force, force rate, foot
/// speed, angular velocity); the solver's objective adds the contact multipliers' regularization.
double QuadrupedTrajectoryCost(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& trajectory);

/// What a quadruped plan must meet of its task beyond physics (as CheckPlanMeetsTask for the
/// planar models): the model, N + 1 knots at t_k = k h, the start pose, rest and footholds, the
/// goal pose and rest over the last step, every foot on the terrain at the end, the foot-speed
/// limit, and the claimed cost against the recomputed one.
TaskCheck CheckQuadrupedTask(const QuadrupedSpec& spec, const Plan& plan, double tolerance = 1e-6);

}  // namespace footfall::cito
