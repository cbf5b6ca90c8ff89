#pragma once
/// @file options.h
/// @brief The command-line options every Footfall process shares.
///
///   --domain N          DDS domain (default 0; FOOTFALL_DOMAIN sets the default, the flag wins)
///   --profile NAME|FILE a deployment profile (local, lan, discovery-server, secure: profiles.h) or a
///                       Fast DDS XML profiles file to load; FOOTFALL_PROFILE sets the default
///   --profile-name NAME participant profile to use (from FILE or FASTRTPS_DEFAULT_PROFILES_FILE);
///                       without it a named profile's own, else Footfall's default participant QoS
///                       (participant.h)
///   --log-level LEVEL   trace | debug | info | warn | error | critical | off (default info;
///                       FOOTFALL_LOG_LEVEL overrides it, see logging.h)
///   --heap-reserve MIB  heap touched at start-up and kept, 0-1024 (tuning.h; default 64 for the services,
///                       0 for the command-line client; 0 = glibc's defaults)
///   --security DIR      DDS Security credentials (security.h, docs/security.md); FOOTFALL_SECURITY
///                       sets the default; empty: no security
///   --cpus LIST         run on these CPUs only, e.g. 1 or 0,2-3 (tuning.h; default: all)

#include <CLI/CLI.hpp>

#include <string>

#include "footfall/services/tuning.h"
#include "footfall/services/participant.h"

namespace footfall::services {

inline constexpr const char* kDomainEnv = "FOOTFALL_DOMAIN";

/// @brief Values of the common options after parsing.
struct CommonOptions {
  int domain = 0;
  std::string profile_file;  ///< --profile: a profile name (profiles.h) or a file; empty: none
  std::string profile_name;
  std::string log_level = "info";
  int heap_reserve_mib = kDefaultHeapReserveMiB;
  std::string cpus;  ///< --cpus; empty: all
  std::string security_dir;  ///< --security; empty: no DDS Security

  /// The participant these options describe, named `participant_name` (ignored with a profile),
  /// presenting `role`'s credentials when --security is given.
  ParticipantOptions ToParticipantOptions(const std::string& participant_name, Role role) const;
};

/// Adds --domain, --profile, --profile-name, --security, --log-level, --heap-reserve and --cpus to `app`, writing into `options`
/// (which must outlive the parse). The current values of `options` are the defaults.
void AddCommonOptions(CLI::App& app, CommonOptions& options);

/// The start of every Footfall process's main, after the options are parsed and before any thread
/// starts: spdlog set up as `name` at options.log_level (logging.h), the SIGINT/SIGTERM handlers
/// (signals.h), then the process tuning (tuning.h): --cpus affinity and the --heap-reserve. False,
/// with an error logged that names --cpus, if the system refuses the CPU list (the process should
/// exit).
[[nodiscard]] bool StartProcess(const std::string& name, const CommonOptions& options);

}  // namespace footfall::services
