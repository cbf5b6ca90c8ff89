#pragma once
/// @file security.h
/// @brief Footfall's DDS Security profile (docs/security.md): the Fast DDS built-in plugins
///        PKI-DH (authentication), Access-Permissions (governance and a permissions document per
///        role) and AES-GCM-GMAC (encryption), configured from one directory of credentials.
///
/// The directory (made for tests by deploy/security/make_test_pki.sh) holds
///   ca.cert.pem                  identity CA and permissions CA
///   governance.p7s               signed governance (deploy/security/governance.xml)
///   <role>.cert.pem, <role>.key.pem, <role>.permissions.p7s   for each role below

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>

namespace footfall::services {

/// What a process may publish and read under the secure profile (one permissions grant each).
enum class Role {
  kNone,       ///< no role: no credentials (a participant with security_dir set must have one)
  kClient,     ///< footfall, footfall-follow: writes plan requests and cancels, reads answers
  kGateway,    ///< footfall-gateway: writes jobs, best plans, done messages, errors, warm-start queries
  kPlanner,    ///< footfall-planner: writes job results, progress, worker status, errors
  kWarmStart,  ///< footfall-warmstart: writes warm-start replies
};

/// "client", "gateway", "planner", "warmstart" (the credential files' prefix); "" for kNone.
std::string RoleName(Role role);

/// The environment variable that turns the secure profile on when --security is not given.
inline constexpr const char* kSecurityEnv = "FOOTFALL_SECURITY";

/// Adds the security plugins' properties for `role`'s credentials in `directory` to `qos`.
/// @throws std::runtime_error naming the file if one of the credentials is missing, or the role
///         if it is kNone.
void AddSecurityProperties(eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& directory,
                           Role role);

}  // namespace footfall::services
