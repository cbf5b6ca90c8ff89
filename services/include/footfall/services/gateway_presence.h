#pragma once
/// @file gateway_presence.h
/// @brief footfall/gateway_status over DDS: the gateways of a domain, by participant, with their
/// roles and whether they are alive (the status writer's liveliness, lease kGatewayLivelinessLease),
/// and, for a gateway, its own status. The gateway's election (gateway/src/election.h) and the
/// client's choice of a successor (docs/topics.md "One gateway answers") read it.

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "footfall/services/topics.h"

namespace footfall::services {

/// The participant a sample came from (its writer's GUID prefix).
using ParticipantPrefix = eprosima::fastrtps::rtps::GuidPrefix_t;

/// @brief What one gateway (another participant) last said, and whether its process lives.
struct GatewayPeer {
  std::string gateway_id;
  msg::GatewayRole role = msg::GATEWAY_ELECTING;
  uint64_t started_unix_ns = 0;
  std::string succeeds;  ///< ACTIVE after a takeover: whom it took over from
  bool alive = false;    ///< its status writer is alive (false: killed, lost, or stopped cleanly)
};

/// @brief The other gateways of the domain, and (with `announce`) this process's own status.
class GatewayPresence {
 public:
  /// `on_change` runs on the reader's dispatch thread after a peer's status or liveliness changed
  /// (no lock of this object held); it may call Peers().
  GatewayPresence(Participant& participant, bool announce, std::function<void()> on_change = {});
  /// Writes this gateway's status (only with `announce`).
  void Announce(const msg::GatewayStatus& status);
  /// Every gateway seen, live or not, but this participant.
  std::map<ParticipantPrefix, GatewayPeer> Peers() const;
  std::optional<GatewayPeer> Peer(const ParticipantPrefix& who) const;
  /// Writes GATEWAY_STOPPED and unregisters the status (a clean exit; only with `announce`).
  void Stop(const msg::GatewayStatus& last);

 private:
  void Changed();

  ParticipantPrefix self_;
  std::function<void()> on_change_;
  mutable std::mutex mutex_;
  std::map<ParticipantPrefix, GatewayPeer> peers_;
  std::unique_ptr<Writer<msg::GatewayStatus>> writer_;
  std::unique_ptr<Reader<msg::GatewayStatus>> reader_;
};

}  // namespace footfall::services
