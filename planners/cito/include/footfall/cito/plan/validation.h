#pragma once
/// @file validation.h
/// @brief Physical validity of a plan, recomputed from its trajectory alone.
///
/// Does not trust the solver's word: it re-evaluates the model's dynamics,
/// the terrain's signed distance and Coulomb friction on the plan's
/// q, v, u, lambda and reports the worst residual of each kind (59.2.1).

#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/plan/plan.h"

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

/// Fills every knot's contact_point, contact_normal and contact_impulse (plan.h) from its
/// q_{k+1} and lambda_k: world-frame vectors, so a consumer needs no frame convention.
void RecomputeContactFields(Plan& plan, const ContactModel& model, const Terrain& terrain);

/// Energy balance of every flight phase of the plan: maximal runs of steps whose normal
/// impulses are all at most `contact_impulse` (N s). Empty if the model has no energy.
std::vector<FlightEnergy> FlightEnergyBalance(const Plan& plan, const ContactModel& model,
                                              double contact_impulse = 1e-4);

}  // namespace footfall::cito
