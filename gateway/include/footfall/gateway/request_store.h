#pragma once
/// @file request_store.h
/// @brief The gateway's accepted requests on disk until they are finished (issue 13 item 5,
/// "Restarts lose nothing"): one file per request in the state directory, written atomically when
/// the request is accepted and removed when it ends; a restarted gateway resumes what it finds.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace footfall::gateway {

/// @brief A PlanRequest as accepted (footfall.idl), and when the gateway received it.
struct StoredRequest {
  std::string request_id, client_id, problem_name, problem_yaml, warm_start_json;
  double deadline_s = 0;  ///< after receipt; <= 0: none
  bool improve_after_deadline = false;
  std::vector<std::string> strategies, backends;
  uint32_t seeds_per_variant = 0;
  uint64_t submitted_unix_ns = 0;
  uint64_t received_unix_ns = 0;  ///< the deadline counts from here, across restarts
};

/// @brief `<dir>/<request id, made file-safe>-<FNV-1a 64 of the id>.request` files (JSON).
class RequestStore {
 public:
  explicit RequestStore(std::filesystem::path dir) : dir_(std::move(dir)) {}
  /// Writes (or replaces) the request's file atomically.
  /// @throws std::runtime_error naming the file if it cannot be written.
  void Save(const StoredRequest& r) const;
  /// Removes the request's file (nothing if there is none).
  void Remove(const std::string& request_id) const;
  /// @brief Every stored request, and why a file could not be read ("<file>: <field>: ...").
  struct Loaded {
    std::vector<StoredRequest> requests;  ///< in order of receipt
    std::vector<std::string> errors;
  };
  Loaded LoadAll() const;
  std::filesystem::path PathOf(const std::string& request_id) const;

 private:
  std::filesystem::path dir_;
};

/// The request as the JSON text of its file, and back.
/// @throws std::invalid_argument naming the field that is missing or of the wrong type.
std::string ToJson(const StoredRequest& r);
StoredRequest StoredRequestFromJson(const std::string& text);

}  // namespace footfall::gateway
