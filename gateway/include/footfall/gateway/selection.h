#pragma once
/// @file selection.h
/// @brief The gateway's choice of the best plan: lowest cost among results
/// that pass the gateway's own validation; ties (within 1e-9 relative) go to
/// the faster solve.

#include <optional>
#include <string>

#include "footfall/cito/plan/plan.h"

namespace footfall::gateway {

/// @brief A finished variant as the gateway judged it.
struct Candidate {
  std::string job_id;
  footfall::cito::Plan plan;  ///< with plan.check recomputed by the gateway
  /// The worker's plan JSON, kept when the gateway's recomputed check equals the one it carries (the
  /// text then says exactly what `plan` says); empty: publish PlanToJson(plan).
  std::string plan_json;
};

/// @brief Keeps the best valid candidate of one request.
class BestPlanSelector {
 public:
  /// Returns true if `c` becomes the new best. Invalid plans are never chosen.
  bool Offer(Candidate c);
  const std::optional<Candidate>& best() const { return best_; }
  int offered() const { return offered_; }
  int valid() const { return valid_; }

 private:
  std::optional<Candidate> best_;
  int offered_ = 0, valid_ = 0;
};

}  // namespace footfall::gateway
