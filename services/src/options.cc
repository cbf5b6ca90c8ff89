#include "footfall/services/options.h"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "footfall/services/logging.h"
#include "footfall/services/profiles.h"
#include "footfall/services/signals.h"

namespace footfall::services {

ParticipantOptions CommonOptions::ToParticipantOptions(const std::string& participant_name, Role role) const {
  ParticipantOptions participant;
  participant.domain_id = domain;
  participant.name = participant_name;
  participant.profile_file = profile_file;
  participant.profile_name = profile_name;
  participant.security_dir = security_dir;
  if (const auto named = FindNamedProfile(profile_file)) {  // --profile local|lan|discovery-server|secure
    participant.profile_file = named->file;
    if (participant.profile_name.empty()) participant.profile_name = named->participant;
    if (named->secure && participant.security_dir.empty()) participant.security_dir = DefaultSecurityDirectory();
  }
  participant.role = role;
  return participant;
}

void AddCommonOptions(CLI::App& app, CommonOptions& options) {
  app.add_option("--domain", options.domain, "DDS domain id")
      ->envname(kDomainEnv)
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  std::string names;
  for (const auto& name : ProfileNames()) names += (names.empty() ? "" : "|") + name;
  app.add_option("--profile", options.profile_file,
                 "deployment profile " + names + " (deploy/profiles, docs/deployment.md), or a Fast DDS XML profiles "
                 "file to load")
      ->envname(kProfileEnv)
      ->check([names](const std::string& value) {
        if (FindNamedProfile(value)) return std::string();
        std::error_code ec;
        if (std::filesystem::is_regular_file(value, ec)) return std::string();
        return "'" + value + "' is neither a profile name (" + names + ") nor an existing file";
      });
  app.add_option("--profile-name", options.profile_name,
                 "participant profile to use (default: Footfall's built-in participant QoS)");
  app.add_option("--security", options.security_dir,
                 "directory of DDS Security credentials (docs/security.md): authenticated, encrypted, "
                 "permissions by role")
      ->envname(kSecurityEnv)
      ->check(CLI::ExistingDirectory);
  app.add_option("--log-level", options.log_level,
                 std::string("log level; the environment variable ") + kLogLevelEnv + " overrides it")
      ->check(CLI::IsMember(LogLevelNames()))
      ->capture_default_str();
  app.add_option("--heap-reserve", options.heap_reserve_mib,
                 "MiB of heap touched at start-up and kept, so that handling samples does not fault in "
                 "fresh pages (0: glibc's defaults)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--cpus", options.cpus, "run on these CPUs only, e.g. 1 or 0,2-3 (default: all)")
      ->check([](const std::string& text) {
        try {
          (void)ParseCpuList(text);
          return std::string();
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
      });
}

bool StartProcess(const std::string& name, const CommonOptions& options) {
  SetupLogging(name, options.log_level);
  InstallShutdownHandlers();
  try {
    PinToCpus(ParseCpuList(options.cpus));
  } catch (const std::exception& e) {
    spdlog::critical("--cpus {}: {}", options.cpus, e.what());
    return false;
  }
  ReserveHeap(static_cast<size_t>(options.heap_reserve_mib) << 20);
  return true;
}

}  // namespace footfall::services
