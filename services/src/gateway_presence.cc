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
             bool changed;
             {
               std::lock_guard<std::mutex> lock(mutex_);
               GatewayPeer& p = peers_[from];
               const bool alive = s.role() != msg::GATEWAY_STOPPED;
               changed = p.gateway_id != s.gateway_id() || p.role != s.role() || p.alive != alive;
               p.gateway_id = s.gateway_id();
               p.role = s.role();
               p.started_unix_ns = s.started_unix_ns();
               p.succeeds = s.succeeds();
               p.alive = alive;
               p.last_heard = std::chrono::steady_clock::now();
             }
             if (changed) Changed();
           },
       // A clean stop unregisters the status.
       .on_instance_state =
           [this](const dds::SampleInfo& info) {
             if (info.instance_state == dds::ALIVE_INSTANCE_STATE) return;
             const ParticipantPrefix who = iHandle2GUID(info.publication_handle).guidPrefix;
             {
               std::lock_guard<std::mutex> lock(mutex_);
               auto it = peers_.find(who);
               if (it == peers_.end() || !it->second.alive) return;
               it->second.alive = false;
             }
             Changed();
           }});
  ticker_ = std::thread([this] { Tick(); });
  if (writer_) announcer_ = std::thread([this] { Announcer(); });
}

GatewayPresence::~GatewayPresence() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
  if (announcer_.joinable()) announcer_.join();
}

void GatewayPresence::Tick() {
  // The lease is checked 4 times a period: a death is seen within lease + period / 4. No DDS call
  // here: a write to a killed peer's shared-memory port may block for 1 s at a time (Fast DDS:
  // "Interprocess mutex timeout when locking ... owner died"), which once delayed a takeover to 4 s.
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, kGatewayStatusPeriod / 4, [&] { return stopping_; });
    if (stopping_) return;
    const auto now = std::chrono::steady_clock::now();
    bool lapsed = false;
    for (auto& [prefix, p] : peers_)
      if (p.alive && now - p.last_heard > kGatewayStatusLease) {
        p.alive = false;
        lapsed = true;
        spdlog::info("gateway {} not heard for {} ms: dead", p.gateway_id, kGatewayStatusLease.count());
      }
    if (lapsed) {
      lock.unlock();
      Changed();
      lock.lock();
    }
  }
}

void GatewayPresence::Announcer() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (own_) {
      const msg::GatewayStatus s = *own_;
      announced_ = true;
      lock.unlock();
      if (!writer_->Write(s)) spdlog::warn("gateway status of {} not written", s.gateway_id());
      lock.lock();
    }
    // Every period, and at once when the status changed.
    wake_.wait_for(lock, kGatewayStatusPeriod, [&] { return stopping_ || !announced_; });
  }
}

void GatewayPresence::Changed() {
  if (on_change_) on_change_();
}

void GatewayPresence::Announce(const msg::GatewayStatus& status) {
  if (!writer_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    own_ = status;
    announced_ = false;
  }
  wake_.notify_all();  // written by the announcer thread: the caller never waits on a DDS write
}

void GatewayPresence::Stop(const msg::GatewayStatus& last) {
  if (!writer_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    own_.reset();  // no more heartbeats
  }
  (void)writer_->Write(last);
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
