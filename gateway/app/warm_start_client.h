#pragma once
/// @file warm_start_client.h
/// @brief The gateway's side of the warm-start exchange (docs/warmstart.md):
/// asks footfall-warmstart for candidates for a request and hands each reply
/// to the gateway. With no service listening, Ask() says so at once and the
/// request solves cold without waiting.

#include <functional>
#include <memory>
#include <string>

#include "footfall/services/topics.h"

namespace footfall::gateway {

class WarmStartClient {
 public:
  /// Called on the reply reader's dispatch thread for every reply (the sample lives only for the call).
  using ReplyHandler = std::function<void(const msg::WarmStartReply&)>;

  WarmStartClient(services::Participant& participant, ReplyHandler on_reply);
  /// Writes a query if a warm-start service's reader is matched; false (nothing written) if none is.
  bool Ask(const std::string& request_id, const std::string& problem_yaml, uint32_t max_candidates);

 private:
  std::unique_ptr<services::Writer<msg::WarmStartQuery>> query_writer_;
  std::unique_ptr<services::Reader<msg::WarmStartReply>> reply_reader_;
  int32_t services_seen_ = 0;
};

}  // namespace footfall::gateway
