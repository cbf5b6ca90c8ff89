#include "warm_start_client.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "footfall/services/conversions.h"

namespace footfall::gateway {

WarmStartClient::WarmStartClient(services::Participant& participant, ReplyHandler on_reply) {
  query_writer_ = services::MakeWriter<msg::WarmStartQuery>(participant);
  reply_reader_ = services::MakeReader<msg::WarmStartReply>(
      participant, {.on_sample = [handler = std::move(on_reply)](const msg::WarmStartReply& r, const auto&) {
        handler(r);
      }});
}

bool WarmStartClient::Ask(const std::string& request_id, const std::string& problem_yaml, uint32_t max_candidates) {
  // A warm-start service reads queries and writes replies: a participant that only reads queries (a
  // footfall-record, docs/logs.md) answers none, and waiting --warmstart-window for it delayed every
  // request by 0.3 s.
  const int32_t present = std::min(query_writer_->matched_readers(), reply_reader_->matched_writers());
  if (present != services_seen_) {
    spdlog::info("{} warm-start service(s) listening", present);
    services_seen_ = present;
  }
  if (present <= 0) return false;
  msg::WarmStartQuery q;
  q.request_id(request_id);
  q.schema_version(msg::CURRENT_SCHEMA_VERSION);
  q.problem_yaml(problem_yaml);
  q.max_candidates(max_candidates);
  q.sent_unix_ns(services::UnixNanoseconds());
  if (!query_writer_->WriteFinal(q)) {
    spdlog::warn("request {}: the warm-start query could not be written", request_id);
    return false;
  }
  return true;
}

}  // namespace footfall::gateway
