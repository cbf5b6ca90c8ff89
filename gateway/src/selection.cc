#include "footfall/gateway/selection.h"

#include <algorithm>
#include <cmath>

namespace footfall::gateway {

bool BestPlanSelector::Offer(Candidate c) {
  ++offered_;
  const auto& p = c.plan;
  const bool ok = (p.status == "solved" || p.status == "acceptable") && p.check.valid && std::isfinite(c.cost);
  if (!ok) return false;
  ++valid_;
  if (c.referee.kind == RefereeVerdict::Kind::kPass) ++passed_;
  if (best_) {
    // The referee's verdict first: a pass beats any fail whatever the costs.
    const int rank = Rank(c.referee.kind), best_rank = Rank(best_->referee.kind);
    if (rank < best_rank) return false;
    if (rank > best_rank) {
      best_ = std::move(c);
      return true;
    }
    const double b = best_->cost;
    const double tie = 1e-9 * std::max(1.0, std::abs(b));
    if (c.cost > b + tie) return false;
    if (std::abs(c.cost - b) <= tie && p.solve_time_s >= best_->plan.solve_time_s) return false;
  }
  best_ = std::move(c);
  return true;
}

}  // namespace footfall::gateway
