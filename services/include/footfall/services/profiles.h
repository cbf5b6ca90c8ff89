#pragma once
/// @file profiles.h
/// @brief Footfall's deployment profiles (docs/deployment.md): Fast DDS XML files shipped in
///        deploy/profiles/ (installed in share/footfall/profiles), chosen by name with `--profile NAME`
///        or FOOTFALL_PROFILE=NAME.
///
///   local             shared memory only, one host (the segment sized for the pipeline's bursts)
///   lan               shared memory on the host, UDPv4 with 4 MiB socket buffers to other hosts
///   discovery-server  UDPv4, discovery through a Fast DDS discovery server (`fastdds discovery`)
///   secure            `local` with the DDS Security plugins (security.h): credentials from --security /
///                     FOOTFALL_SECURITY, else DefaultSecurityDirectory()
///
/// A profile file may use `${NAME}` and `${NAME:-default}`: they are replaced by the environment
/// variable NAME (or the default) when the file is loaded, e.g. the discovery server's address
/// (FOOTFALL_DISCOVERY_SERVER) and the one interface UDP may use (FOOTFALL_INTERFACE).

#include <optional>
#include <string>
#include <vector>

namespace footfall::services {

/// The environment variable that chooses a profile when --profile is not given.
inline constexpr const char* kProfileEnv = "FOOTFALL_PROFILE";
/// The environment variable naming the directory of the profile files (default: ProfilesDirectory()).
inline constexpr const char* kProfilesDirEnv = "FOOTFALL_PROFILES_DIR";

/// A profile chosen by name: its file and the participant profile in it.
struct NamedProfile {
  std::string file;          ///< the XML file
  std::string participant;   ///< the participant profile's name in it ("footfall-<file's name>")
  bool secure = false;       ///< whether it also needs DDS Security credentials
};

/// The names --profile accepts besides a file: local, lan, discovery-server, secure.
const std::vector<std::string>& ProfileNames();

/// The directory of the profile files: $FOOTFALL_PROFILES_DIR; else share/footfall/profiles beside
/// the running program's bin/ (an installed Footfall); else the source tree's deploy/profiles (a
/// build tree).
std::string ProfilesDirectory();

/// The profile called `name` (one of ProfileNames()), nullopt for anything else (a file name).
std::optional<NamedProfile> FindNamedProfile(const std::string& name);

/// Where `--profile secure` looks for credentials when neither --security nor FOOTFALL_SECURITY
/// gives a directory: /etc/footfall/security for a program in /usr/bin, else P/etc/footfall/security
/// for one in P/bin.
std::string DefaultSecurityDirectory();

/// `text` with every `${NAME}` / `${NAME:-default}` replaced by the environment variable NAME (the
/// default when NAME is unset or empty).
/// Also used by footfall-launch for its deployment files.
/// @throws std::runtime_error starting with `where` (e.g. the file) and naming the variable if NAME
///         is unset without a default, or a `${` is not closed.
std::string SubstituteEnvironment(const std::string& text, const std::string& where);

}  // namespace footfall::services
