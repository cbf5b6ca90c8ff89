#pragma once
/// @file gateway_presence.h
/// @brief footfall/gateway_status over DDS: the gateways of a domain, by participant, with their
/// roles and whether they are alive (heard within kGatewayStatusLease), and, for a gateway, its own
/// status, written every kGatewayStatusPeriod. An explicit lease, not DDS liveliness: Fast DDS 2.9.1
/// never reported a killed gateway's AUTOMATIC liveliness (lease 0.6 s) lost, only the removal of
/// its participant 5 s later. The gateway's election (gateway/src/election.h) and the
/// client's choice of a successor (docs/topics.md "One gateway answers") read it.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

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
  bool alive = false;    ///< heard within the lease (false: killed, lost, or stopped cleanly)
  std::chrono::steady_clock::time_point last_heard;
};

/// @brief The other gateways of the domain, and (with `announce`) this process's own status.
class GatewayPresence {
 public:
  /// `on_change` runs on a DDS or this object's thread after a peer's status changed or its lease
  /// lapsed (no lock of this object held); it may call Peers().
  GatewayPresence(Participant& participant, bool announce, std::function<void()> on_change = {});
  ~GatewayPresence();
  /// Has this gateway's status written at once (on the announcer thread), then every
  /// kGatewayStatusPeriod (only with `announce`).
  void Announce(const msg::GatewayStatus& status);
  /// Every gateway seen, live or not, but this participant.
  std::map<ParticipantPrefix, GatewayPeer> Peers() const;
  std::optional<GatewayPeer> Peer(const ParticipantPrefix& who) const;
  /// Writes `last` (GATEWAY_STOPPED), stops the heartbeat and unregisters the status (a clean exit).
  void Stop(const msg::GatewayStatus& last);

 private:
  void Changed();
  /// The lease check of the peers.
  void Tick();
  /// The heartbeat (with `announce`): writes own_ every period and when it changed.
  void Announcer();

  ParticipantPrefix self_;
  std::function<void()> on_change_;
  mutable std::mutex mutex_;
  std::map<ParticipantPrefix, GatewayPeer> peers_;
  std::unique_ptr<Writer<msg::GatewayStatus>> writer_;
  std::unique_ptr<Reader<msg::GatewayStatus>> reader_;
  std::optional<msg::GatewayStatus> own_;  // (mutex_) rewritten every period
  bool announced_ = true;                  // (mutex_) own_ was written since it changed
  bool stopping_ = false;                  // (mutex_)
  std::condition_variable wake_;
  std::thread ticker_, announcer_;
};

}  // namespace footfall::services
