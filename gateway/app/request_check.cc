#include "request_check.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "footfall/cito/plan/plan.h"
#include "footfall/services/conversions.h"
#include "footfall/services/ids.h"

namespace footfall::gateway {

std::variant<PortfolioConfig, RequestRefusal> CheckRequest(const msg::PlanRequest& r, const PortfolioConfig& defaults) {
  // Ids first: a key over the bound is answered under its bounded form only (services::BoundedId).
  if (auto bad = services::CheckIds(r)) return RequestRefusal{bad->field, bad->message};
  if (r.schema_version() != msg::CURRENT_SCHEMA_VERSION)
    return RequestRefusal{"schema_version", "is " + std::to_string(r.schema_version()) + ", this gateway speaks " +
                                                std::to_string(msg::CURRENT_SCHEMA_VERSION)};
  if (!std::isfinite(r.deadline_s()) || r.deadline_s() > 86400)
    return RequestRefusal{"deadline_s", "must be finite and at most one day"};
  if (r.seeds_per_variant() > 64) return RequestRefusal{"seeds_per_variant", "at most 64"};
  PortfolioConfig pc = defaults;
  if (!r.strategies().empty()) pc.strategies.assign(r.strategies().begin(), r.strategies().end());
  if (!r.backends().empty()) pc.backends.assign(r.backends().begin(), r.backends().end());
  pc.seeds = std::max<int>(1, static_cast<int>(r.seeds_per_variant()));
  for (size_t i = 0; i < pc.strategies.size(); ++i) {
    try {
      (void)services::ToStrategy(pc.strategies[i]);
    } catch (const std::invalid_argument& e) {
      return RequestRefusal{"strategies[" + std::to_string(i) + "]", e.what()};
    }
  }
  for (size_t i = 0; i < pc.backends.size(); ++i) {
    try {
      (void)services::ToBackend(pc.backends[i]);
    } catch (const std::invalid_argument& e) {
      return RequestRefusal{"backends[" + std::to_string(i) + "]", e.what()};
    }
  }
  if (!r.warm_start_json().empty()) {
    try {
      (void)cito::PlanFromJson(r.warm_start_json());
    } catch (const std::exception& e) {
      return RequestRefusal{"warm_start_json", e.what()};
    }
  }
  return pc;
}

}  // namespace footfall::gateway
