#pragma once
/// @file options.h
/// @brief The command-line options every Footfall process shares.
///
///   --domain N          DDS domain (default 0; FOOTFALL_DOMAIN sets the default, the flag wins)
///   --profile FILE      Fast DDS XML profiles file to load
///   --profile-name NAME participant profile to use (from FILE or FASTRTPS_DEFAULT_PROFILES_FILE);
///                       without it Footfall's default participant QoS is used (participant.h)
///   --log-level LEVEL   trace | debug | info | warn | error | critical | off (default info;
///                       FOOTFALL_LOG_LEVEL overrides it, see logging.h)

#include <CLI/CLI.hpp>

#include <string>

#include "footfall/services/participant.h"

namespace footfall::services {

inline constexpr const char* kDomainEnv = "FOOTFALL_DOMAIN";

/// @brief Values of the common options after parsing.
struct CommonOptions {
  int domain = 0;
  std::string profile_file;
  std::string profile_name;
  std::string log_level = "info";

  /// The participant these options describe, named `participant_name` (ignored with a profile).
  ParticipantOptions ToParticipantOptions(const std::string& participant_name) const;
};

/// Adds --domain, --profile, --profile-name and --log-level to `app`, writing into `options`
/// (which must outlive the parse). The current values of `options` are the defaults.
void AddCommonOptions(CLI::App& app, CommonOptions& options);

}  // namespace footfall::services
