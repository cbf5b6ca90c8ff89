#include "footfall/services/gateway_presence.h"

#include <spdlog/spdlog.h>

#include "footfall/services/ids.h"

namespace footfall::services {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::iHandle2GUID;

GatewayPresence::GatewayPresence(Participant& participant, bool announce, std::function<void()> on_change)
    : self_(participant.get()->guid().guidPrefix), on_change_(std::move(on_change)) {
  if (announce) writer_ = MakeWriter<msg::GatewayStatus>(participant);
  reader_ = MakeReader<msg::GatewayStatus>(
      participant,
      {.on_sample =
           [this](const msg::GatewayStatus& s, const dds::SampleInfo& info) {
             if (auto bad = CheckIds(s)) {
               spdlog::warn("gateway status refused: {}: {}", bad->field, bad->message);
               return;
             }
             const ParticipantPrefix from = info.sample_identity.writer_guid().guidPrefix;
             if (from == self_) return;
             {
               std::lock_guard<std::mutex> lock(mutex_);
               GatewayPeer& p = peers_[from];
               p.gateway_id = s.gateway_id();
               p.role = s.role();
               p.started_unix_ns = s.started_unix_ns();
               p.succeeds = s.succeeds();
               p.alive = s.role() != msg::GATEWAY_STOPPED;
             }
             Changed();
           },
       // A killed gateway: its writer's liveliness lapses (no sample arrives for that).
       .on_liveliness_changed =
           [this](const dds::LivelinessChangedStatus& status) {
             const ParticipantPrefix who = iHandle2GUID(status.last_publication_handle).guidPrefix;
             if (who == self_) return;
             {
               std::lock_guard<std::mutex> lock(mutex_);
               auto it = peers_.find(who);
               if (it == peers_.end()) return;  // its first status sample says the rest
               if (status.not_alive_count_change > 0) it->second.alive = false;
               else if (status.alive_count_change > 0 && it->second.role != msg::GATEWAY_STOPPED) it->second.alive = true;
             }
             Changed();
           },
       // A clean stop unregisters the status.
       .on_instance_state =
           [this](const dds::SampleInfo& info) {
             if (info.instance_state == dds::ALIVE_INSTANCE_STATE) return;
             const ParticipantPrefix who = iHandle2GUID(info.publication_handle).guidPrefix;
             {
               std::lock_guard<std::mutex> lock(mutex_);
               auto it = peers_.find(who);
               if (it == peers_.end()) return;
               it->second.alive = false;
             }
             Changed();
           }});
}

void GatewayPresence::Changed() {
  if (on_change_) on_change_();
}

void GatewayPresence::Announce(const msg::GatewayStatus& status) {
  if (writer_ && !writer_->Write(status)) spdlog::warn("gateway status of {} not written", status.gateway_id());
}

void GatewayPresence::Stop(const msg::GatewayStatus& last) {
  if (!writer_) return;
  Announce(last);
  (void)writer_->WaitForAcknowledgments(std::chrono::milliseconds(500));
  (void)writer_->Unregister(last);
}

std::map<ParticipantPrefix, GatewayPeer> GatewayPresence::Peers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return peers_;
}

std::optional<GatewayPeer> GatewayPresence::Peer(const ParticipantPrefix& who) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = peers_.find(who);
  if (it == peers_.end()) return std::nullopt;
  return it->second;
}

}  // namespace footfall::services
