#include "footfall/services/security.h"

#include <filesystem>
#include <stdexcept>

namespace footfall::services {

std::string RoleName(Role role) {
  switch (role) {
    case Role::kClient: return "client";
    case Role::kGateway: return "gateway";
    case Role::kPlanner: return "planner";
    case Role::kWarmStart: return "warmstart";
    case Role::kNone: break;
  }
  return "";
}

void AddSecurityProperties(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& directory,
                           Role role) {
  if (role == Role::kNone) throw std::runtime_error("--security " + directory + ": this participant has no role");
  const std::filesystem::path dir = std::filesystem::absolute(directory);
  const std::string prefix = RoleName(role);
  // Fast DDS takes "file://PATH" URIs; a missing file would only show as a failed participant creation.
  auto uri = [&dir](const std::string& name) {
    const std::filesystem::path file = dir / name;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
      throw std::runtime_error("--security " + dir.string() + ": no " + name +
                               " (deploy/security/make_test_pki.sh makes a test set)");
    return "file://" + file.string();
  };
  auto& properties = qos.properties().properties();
  properties.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  properties.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri("ca.cert.pem"));
  properties.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(prefix + ".cert.pem"));
  properties.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(prefix + ".key.pem"));
  properties.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  properties.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri("ca.cert.pem"));
  properties.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri("governance.p7s"));
  properties.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(prefix + ".permissions.p7s"));
  properties.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace footfall::services
