#include "footfall/gateway/election.h"

#include <tuple>

namespace footfall::gateway {

Role Elect(Role current, const ElectionPeer& self, const std::vector<ElectionPeer>& others, bool waited) {
  // Stepping down would strand the requests it is answering (and answer them twice when the
  // successor resumes them): an active gateway stays active.
  if (current == Role::kActive) return Role::kActive;
  bool earlier_contender = false;
  for (const ElectionPeer& p : others) {
    if (!p.alive) continue;
    if (p.role == Role::kActive) return Role::kStandby;
    if (std::tie(p.started_unix_ns, p.gateway_id) < std::tie(self.started_unix_ns, self.gateway_id))
      earlier_contender = true;
  }
  if (!waited) return Role::kElecting;
  return earlier_contender ? Role::kStandby : Role::kActive;
}

}  // namespace footfall::gateway
