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

/// Fills every knot's contact_point, contact_normal and contact_impulse (plan.h) from its
/// q_{k+1} and lambda_k: world-frame vectors, so a consumer needs no frame convention.
void RecomputeContactFields(Plan& plan, const ContactModel& model, const Terrain& terrain);

}  // namespace footfall::cito
