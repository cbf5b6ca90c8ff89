#pragma once
/// @file replayer.h
/// @brief footfall-replay's library: republishes the messages of an MCAP log on a domain, with their
///        recorded timing (docs/logs.md).
///
/// One raw writer (raw_topic.h) per Footfall channel of the file that passes the filter, with the topic
/// table's writer QoS (services/qos.h) overlaid by what the channel's metadata recorded of the
/// writer: reliability, durability (TRANSIENT_LOCAL writers keep each instance's last sample for late
/// joiners), liveliness kind and lease. Messages are written in log-time order at
/// first + (log_time - window start) / rate; the bytes are the recorded ones, so readers receive the
/// very same samples. Channels of other topics or encodings are skipped (named in the log).

#include <cstdint>
#include <string>
#include <vector>

#include "footfall/logs/mcap.h"
#include "footfall/logs/recorder.h"  // TopicFilter
#include "footfall/services/participant.h"

namespace footfall::logs {

/// @brief How to replay.
struct ReplayOptions {
  double rate = 1.0;         ///< 2: twice as fast
  bool loop = false;         ///< start over at the end until interrupted
  double start_s = 0.0;      ///< skip this much of the log (from its first message)
  double duration_s = -1.0;  ///< replay this much of it; < 0: to the end
  TopicFilter filter;
  double delay_s = 1.0;      ///< wait after the writers are created (discovery) before the first message
  double hold_s = 0.0;       ///< keep the writers (TRANSIENT_LOCAL histories) this long after the end
};

/// @brief What a replay did.
struct ReplayStats {
  uint64_t messages = 0;
  uint64_t loops = 0;
  std::vector<double> lateness_s;  ///< per message: actual - scheduled write time (s)
  std::vector<std::string> topics;  ///< replayed
};

/// Replays `log` on `participant`'s domain; returns when done (or on SIGINT/SIGTERM).
/// @throws std::runtime_error if no channel is left to replay or Fast DDS refuses a writer.
ReplayStats Replay(services::Participant& participant, const McapReader& log, const ReplayOptions& options);

}  // namespace footfall::logs
