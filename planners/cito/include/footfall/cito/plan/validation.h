#pragma once
/// @file validation.h
/// @brief Physical validity of a plan, recomputed from its trajectory alone.
///
/// Does not trust the solver's word: it re-evaluates the model's dynamics,
/// the terrain's signed distance and Coulomb friction on the plan's
/// q, v, u, lambda and reports the worst residual of each kind (59.2.1).

#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/plan/plan.h"

#include <cmath>
#include <string>
#include <vector>

namespace footfall::cito {

/// Recomputes dynamics residual, complementarity, penetration and friction violation.
/// Throws std::invalid_argument if the plan's sizes do not match the model and spec.
PlanCheck CheckPlan(const Plan& plan, const ContactModel& model, const CitoSpec& spec,
                    const PlanTolerances& tolerances = {});

/// Tangential slip velocity of contact c over step k -> k+1, along the terrain tangent at
/// q_{k+1}: t . J(q_{k+1}) v_{k+1} for semi-implicit Euler (v_{k+1} is the step's velocity),
/// t . (p_c(q_{k+1}) - p_c(q_k)) / dt for the variational integrator, whose knot velocity is
/// the one before the knot's impulse (SlipDisplacement, cito_blocks.h). The plan's sizes must fit.
double SlipVelocity(const Plan& plan, const ContactModel& model, const Terrain& terrain, int k, int c);

/// The velocity just after knot a's contact impulses: a.v + M(q_a)^{-1} sum_c J_c(q_next)^T
/// (n_c lambda_n,c + t_c lambda_t,c), in the frame at q_next (the next knot's q), as the
/// variational integrator applies them; its a.v is the velocity before.
Eigen::VectorXd VelocityAfterImpulse(const Knot& a, const Eigen::VectorXd& q_next, const ContactModel& model,
                                     const Terrain& terrain);

/// @brief What a plan must meet of the task it claims to solve, beyond physics (CheckPlan).
struct TaskCheck {
  /// Each unmet requirement, naming it: "model: ...", "knots: ...", "t[3]: ...", "initial.q[1] (z):
  /// ...", "final.q[0] (x): ...", "q[12][2] (pitch): outside the joint limits ...", "u[4][1]
  /// (leg_force): ...", "final.contact_x[0]: ...". Empty: the plan meets the task.
  std::vector<std::string> failures;
  /// The task's cost recomputed from the trajectory (TrajectoryCost); NaN if the sizes do not fit.
  double cost = std::nan("");
  bool ok() const { return failures.empty(); }
};

/// The cost terms of `spec` that the trajectory determines: effort sum_k h w_a u_{k,a}^2, goal
/// tracking, launch w |v_0|^2 and force-rate smoothing (cito_problem.h CostWeights). The friction
/// multipliers' regularization (on multipliers a plan does not carry) is not in it, so the
/// solver's objective (Plan::cost) is this plus a term >= 0.
/// @throws std::invalid_argument if the plan's sizes do not match the model and spec.
double TrajectoryCost(const Plan& plan, const ContactModel& model, const CitoSpec& spec);

/// Checks `plan` against the request's own problem, trusting nothing of the plan but its
/// trajectory (issue 13, "Full re-verification"): the model's name, N + 1 knots at t_k = k h_s
/// (the horizon), the start q_0 (and v_0 where given, |v_0| within v_bound where free), the goal
/// q_N, v_N where given (within final.tolerance), the final footholds, the joint limits at every
/// knot and the actuator limits at every input, each within `tolerance`; and the plan's claimed
/// cost against the recomputed one: a claim below it (beyond `tolerance` relative) is a failure.
TaskCheck CheckPlanMeetsTask(const Plan& plan, const ContactModel& model, const CitoSpec& spec,
                             double tolerance = 1e-6);

/// Fills every knot's contact_point, contact_normal and contact_impulse (plan.h) from its
/// q_{k+1} and lambda_k: world-frame vectors, so a consumer needs no frame convention.
void RecomputeContactFields(Plan& plan, const ContactModel& model, const Terrain& terrain);

/// Energy balance of every flight phase of the plan: maximal runs of steps whose normal
/// impulses are all at most `contact_impulse` (N s). Empty if the model has no energy.
std::vector<FlightEnergy> FlightEnergyBalance(const Plan& plan, const ContactModel& model,
                                              double contact_impulse = 1e-4);

}  // namespace footfall::cito
