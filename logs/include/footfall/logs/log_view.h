#pragma once
/// @file log_view.h
/// @brief An MCAP log's messages decoded against their stored schemas: "cdr" messages of "omgidl"
///        schemas through omgidl.h, "json" messages as JSON. Shared by footfall-log and the re-solve.

#include <functional>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "footfall/logs/mcap.h"
#include "footfall/logs/omgidl.h"

namespace footfall::logs {

class LogView {
 public:
  explicit LogView(const McapReader& log) : log_(log) {}

  /// The message's content as JSON.
  /// @throws IdlError naming the file, the topic, the message's sequence and what does not decode
  ///         (schema text, member, byte offset), or an unsupported encoding.
  nlohmann::ordered_json Decode(const Message& m) const;
  /// Calls `f` for every message of `topic` in file order, decoded.
  void ForEach(const std::string& topic, const std::function<void(const Message&, const nlohmann::ordered_json&)>& f) const;
  const McapReader& log() const { return log_; }

 private:
  const IdlTypes& TypesOf(const Schema& schema) const;
  const McapReader& log_;
  mutable std::map<uint16_t, std::unique_ptr<IdlTypes>> types_;  ///< by schema id
};

}  // namespace footfall::logs
