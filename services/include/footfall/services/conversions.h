#pragma once
/// @file conversions.h
/// @brief Between the core's words ("relax", "solved", Plan) and the IDL's
/// enums and structs, in one place so every process maps them the same way.

#include <stdexcept>
#include <string>

#include "footfall/cito/plan/plan.h"
#include "footfall/idl/footfall.h"
#include "footfall/services/logging.h"  // UnixNanoseconds

namespace footfall::services {

inline msg::Strategy ToStrategy(const std::string& s) {
  if (s == "relax") return msg::STRATEGY_RELAX;
  if (s == "fb") return msg::STRATEGY_FB;
  if (s == "alm") return msg::STRATEGY_ALM;
  throw std::invalid_argument("unknown strategy '" + s + "' (expected relax, fb or alm)");
}
inline std::string FromStrategy(msg::Strategy s) {
  switch (s) {
    case msg::STRATEGY_RELAX: return "relax";
    case msg::STRATEGY_FB: return "fb";
    case msg::STRATEGY_ALM: return "alm";
  }
  return "relax";
}
inline msg::Backend ToBackend(const std::string& s) {
  if (s == "ipopt") return msg::BACKEND_IPOPT;
  if (s == "nlopt") return msg::BACKEND_NLOPT;
  throw std::invalid_argument("unknown backend '" + s + "' (expected ipopt or nlopt)");
}
inline std::string FromBackend(msg::Backend b) { return b == msg::BACKEND_NLOPT ? "nlopt" : "ipopt"; }

/// The core's status words; "error" with message "cancelled" becomes SOLVE_CANCELLED.
inline msg::SolveStatus ToSolveStatus(const std::string& status, const std::string& message = "") {
  if (status == "solved") return msg::SOLVE_SOLVED;
  if (status == "acceptable") return msg::SOLVE_ACCEPTABLE;
  if (status == "infeasible") return msg::SOLVE_INFEASIBLE;
  if (status == "max_iter") return msg::SOLVE_MAX_ITER;
  if (status == "diverged") return msg::SOLVE_DIVERGED;
  if (message == "cancelled") return msg::SOLVE_CANCELLED;
  return msg::SOLVE_ERROR;
}
inline std::string FromSolveStatus(msg::SolveStatus s) {
  switch (s) {
    case msg::SOLVE_SOLVED: return "solved";
    case msg::SOLVE_ACCEPTABLE: return "acceptable";
    case msg::SOLVE_INFEASIBLE: return "infeasible";
    case msg::SOLVE_MAX_ITER: return "max_iter";
    case msg::SOLVE_DIVERGED: return "diverged";
    case msg::SOLVE_ERROR: return "error";
    case msg::SOLVE_CANCELLED: return "cancelled";
  }
  return "error";
}

inline msg::PlanCheckNumbers ToCheckNumbers(const footfall::cito::PlanCheck& c) {
  msg::PlanCheckNumbers n;
  n.dynamics_residual(c.dynamics_residual);
  n.complementarity_violation(c.complementarity_violation);
  n.penetration(c.penetration);
  n.friction_violation(c.friction_violation);
  n.negative_normal_impulse(c.negative_normal_impulse);
  n.valid(c.valid);
  n.complementarity_residual(c.complementarity_residual);
  n.swept_penetration(c.swept_penetration);
  return n;
}

}  // namespace footfall::services
