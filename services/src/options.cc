#include "footfall/services/options.h"

#include "footfall/services/logging.h"

namespace footfall::services {

ParticipantOptions CommonOptions::ToParticipantOptions(const std::string& participant_name) const {
  ParticipantOptions participant;
  participant.domain_id = domain;
  participant.name = participant_name;
  participant.profile_file = profile_file;
  participant.profile_name = profile_name;
  return participant;
}

void AddCommonOptions(CLI::App& app, CommonOptions& options) {
  app.add_option("--domain", options.domain, "DDS domain id")
      ->envname(kDomainEnv)
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--profile", options.profile_file, "Fast DDS XML profiles file to load")
      ->check(CLI::ExistingFile);
  app.add_option("--profile-name", options.profile_name,
                 "participant profile to use (default: Footfall's built-in participant QoS)");
  app.add_option("--log-level", options.log_level,
                 std::string("log level; the environment variable ") + kLogLevelEnv + " overrides it")
      ->check(CLI::IsMember(LogLevelNames()))
      ->capture_default_str();
}

}  // namespace footfall::services
