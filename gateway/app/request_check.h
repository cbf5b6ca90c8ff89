#pragma once
/// @file request_check.h
/// @brief What the gateway checks of a PlanRequest sample before it keeps any state of it (issue 13
/// items 3 and 9): the id bounds, the schema version, the deadline, the seeds, the strategy and
/// backend names and the request's own warm start. One pure function, so that the gateway
/// (GatewayService::Admit) and the gateway_request fuzz harness run the same checks. What needs
/// the gateway's state (a duplicate id, a quarantined problem) and the problem text itself (parsed
/// after the jobs are out, GatewayService::ParseProblemOf) are not here.

#include <string>
#include <variant>

#include "footfall/gateway/portfolio.h"
#include "footfall/idl/footfall.h"

namespace footfall::gateway {

/// Why a request is refused: the field it names ("strategies[1]", "deadline_s") and why.
struct RequestRefusal {
  std::string field;
  std::string message;
};

/// The request's portfolio (`defaults` with the request's strategies, backends and seeds), or the
/// first field that is wrong. Never throws for any sample.
std::variant<PortfolioConfig, RequestRefusal> CheckRequest(const msg::PlanRequest& r, const PortfolioConfig& defaults);

}  // namespace footfall::gateway
