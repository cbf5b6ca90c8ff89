#include "footfall/services/profiles.h"


#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace footfall::services {

namespace fs = std::filesystem;

const std::vector<std::string>& ProfileNames() {
  static const std::vector<std::string> names = {"local", "lan", "discovery-server", "secure"};
  return names;
}

namespace {

/// The prefix the running program is installed in (the directory above its bin/).
fs::path InstallPrefix() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path().parent_path();
}

}  // namespace

std::string ProfilesDirectory() {
  if (const char* dir = std::getenv(kProfilesDirEnv); dir != nullptr && *dir != '\0') return dir;
  std::error_code ec;
  const fs::path installed = InstallPrefix() / "share" / "footfall" / "profiles";
  if (fs::is_directory(installed, ec)) return installed.string();
  return FOOTFALL_SOURCE_PROFILES_DIR;
}

std::optional<NamedProfile> FindNamedProfile(const std::string& name) {
  bool known = false;
  for (const auto& n : ProfileNames()) known = known || n == name;
  if (!known) return std::nullopt;
  NamedProfile profile;
  profile.secure = name == "secure";
  const std::string transport = profile.secure ? "local" : name;  // secure: local's transport plus security
  profile.file = (fs::path(ProfilesDirectory()) / (transport + ".xml")).string();
  profile.participant = "footfall-" + transport;
  return profile;
}

std::string DefaultSecurityDirectory() {
  // GNUInstallDirs' rule: the configuration of the prefix /usr is in /etc, of any other in P/etc.
  const fs::path prefix = InstallPrefix();
  return ((prefix == "/usr" ? fs::path("/etc") : prefix / "etc") / "footfall" / "security").string();
}

std::string SubstituteEnvironment(const std::string& text, const std::string& where) {
  std::string out;
  out.reserve(text.size());
  size_t at = 0;
  while (true) {
    const size_t open = text.find("${", at);
    if (open == std::string::npos) break;
    const size_t close = text.find('}', open);
    if (close == std::string::npos)
      throw std::runtime_error(where + ": '${' at offset " + std::to_string(open) + " is not closed by '}'");
    out.append(text, at, open - at);
    const std::string inside = text.substr(open + 2, close - open - 2);
    const size_t dash = inside.find(":-");
    const std::string name = inside.substr(0, dash);
    const char* value = std::getenv(name.c_str());
    if (value != nullptr && *value != '\0') {
      out += value;
    } else if (dash != std::string::npos) {
      out += inside.substr(dash + 2);
    } else {
      throw std::runtime_error(where + " uses ${" + name + "}, but the environment variable " + name +
                               " is not set (${" + name + ":-default} gives a default)");
    }
    at = close + 1;
  }
  out.append(text, at, std::string::npos);
  return out;
}

}  // namespace footfall::services
