#pragma once
/// @file ids.h
/// @brief The bound on keys and ids (footfall.idl's `Id`, MAX_ID_BYTES = 64 bytes), checked by every
/// service on every sample it receives before it touches an instance, and ids derived from others
/// (job ids from request ids) kept within it. docs/topics.md "Ids".

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>

#include "footfall/idl/footfall.h"

namespace footfall::services {

inline constexpr size_t kMaxIdBytes = msg::MAX_ID_BYTES;

/// What is wrong with one id field of a sample: `field` is the member's name ("request_id",
/// "source_ids[2]"), `message` says why ("is 300 bytes, at most 64").
struct IdError {
  std::string field;
  std::string message;
};

/// One id member of a sample, for CheckIds: its name, its value, and whether it may be empty.
struct IdField {
  const char* name;
  const std::string& value;
  bool may_be_empty = false;
};

/// The first field whose value is longer than kMaxIdBytes (or empty when it must not be).
std::optional<IdError> CheckIds(std::initializer_list<IdField> fields);

/// The id fields of each topic's sample (footfall.idl), checked as above.
std::optional<IdError> CheckIds(const msg::PlanRequest& s);
std::optional<IdError> CheckIds(const msg::Job& s);
std::optional<IdError> CheckIds(const msg::JobProgress& s);
std::optional<IdError> CheckIds(const msg::JobResult& s);
std::optional<IdError> CheckIds(const msg::BestPlan& s);
std::optional<IdError> CheckIds(const msg::WorkerStatus& s);
std::optional<IdError> CheckIds(const msg::ErrorReport& s);
std::optional<IdError> CheckIds(const msg::RequestDone& s);
std::optional<IdError> CheckIds(const msg::CancelRequest& s);
std::optional<IdError> CheckIds(const msg::WarmStartQuery& s);
std::optional<IdError> CheckIds(const msg::WarmStartReply& s);
std::optional<IdError> CheckIds(const msg::GatewayStatus& s);

/// `base + suffix` within kMaxIdBytes (cito::DerivedText: if too long, a prefix of `base`, "~", the
/// FNV-1a 64 hash of `base` in hex, then `suffix`). Job ids are DerivedId(request_id, "/<variant>").
std::string DerivedId(const std::string& base, const std::string& suffix = "");

/// The id a long `id` is known by where it must be a key (e.g. the ErrorReport refusing a request
/// whose request_id is too long): DerivedId(id).
inline std::string BoundedId(const std::string& id) { return DerivedId(id); }

}  // namespace footfall::services
