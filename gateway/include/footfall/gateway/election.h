#pragma once
/// @file election.h
/// @brief Which gateway of a domain answers (issue 13 item 6, docs/topics.md "One gateway
/// answers"): one is active, the others are hot standbys. A gateway that starts looks for an active
/// one for an election wait (longer than discovery) before it may become active; when the active
/// one dies (its status unheard for kGatewayStatusLease), the live standby that started first takes
/// over. An active gateway stays active. Plain C++: the DDS side is services/gateway_presence.h.

#include <cstdint>
#include <string>
#include <vector>

namespace footfall::gateway {

enum class Role { kElecting, kStandby, kActive };

/// @brief One gateway as the election sees it.
struct ElectionPeer {
  std::string gateway_id;
  Role role = Role::kElecting;
  uint64_t started_unix_ns = 0;
  bool alive = false;
};

/// This gateway's role, given the other gateways. `waited`: the election wait is over (before it, a
/// gateway never becomes active: an active one may not be discovered yet). Ties of the start time go
/// to the smaller gateway id.
Role Elect(Role current, const ElectionPeer& self, const std::vector<ElectionPeer>& others, bool waited);

}  // namespace footfall::gateway
