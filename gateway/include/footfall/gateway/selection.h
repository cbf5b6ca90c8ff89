#pragma once
/// @file selection.h
/// @brief The gateway's choice of the best plan among results that pass the gateway's own
/// validation (CheckPlan): a plan that passes the MuJoCo referee beats any that was not
/// judged, which beats any that failed it, whatever the cost; among equals the lowest cost
/// wins, and ties (within 1e-9 relative) go to the faster solve. The cost compared is the gateway's
/// own, recomputed from the trajectory (cito::TrajectoryCost), never the plan's claimed `cost`.

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "footfall/cito/plan/plan.h"
#include "footfall/gateway/referee_verdict.h"

namespace footfall::gateway {

/// @brief A finished variant as the gateway judged it.
struct Candidate {
  std::string job_id;
  footfall::cito::Plan plan;  ///< with plan.check recomputed by the gateway
  /// The task's cost recomputed by the gateway from the trajectory (cito::TrajectoryCost): what
  /// selection compares and the best plan publishes. plan.cost is the worker's claim (>= this, or
  /// the plan was refused as forged) and decides nothing.
  double cost = std::nan("");
  /// Where it came from (the job as the gateway assigned it), for the BestPlan sample.
  struct Origin {
    uint32_t variant_index = 0;
    std::string worker_id;
    int strategy = 0;  ///< msg::Strategy
    int backend = 0;   ///< msg::Backend
  } origin;
  /// The worker's plan JSON, kept when the gateway's recomputed check equals the one it carries (the
  /// text then says exactly what `plan` says); empty: publish PlanToJson(plan).
  std::string plan_json;
  RefereeVerdict referee;  ///< the gateway's own referee run (kNotRun: verification off or impossible)
};

/// @brief Keeps the best valid candidate of one request.
class BestPlanSelector {
 public:
  /// Returns true if `c` becomes the new best. Invalid plans are never chosen.
  bool Offer(Candidate c);
  /// Valid candidates offered whose referee verdict was pass.
  int passed() const { return passed_; }
  const std::optional<Candidate>& best() const { return best_; }
  int offered() const { return offered_; }
  int valid() const { return valid_; }

 private:
  std::optional<Candidate> best_;
  int offered_ = 0, valid_ = 0, passed_ = 0;
};

}  // namespace footfall::gateway
