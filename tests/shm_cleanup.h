#pragma once
// Shared-memory cleanup after a test whose processes have stopped (docs/topics.md "Build notes").
// Only the test's own domain: a `fastdds shm clean` during the run would also free the ports a
// killed process of another test left while that test's gateway still writes to them, and a new
// participant there could then take them over (services/src/participant.cc). The ctest fixture
// footfall_shm runs `fastdds shm clean` once, after every test.
#include <fastdds/rtps/common/PortParameters.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "footfall/services/participant.h"

namespace footfall::testing_support {

/// The Fast DDS shared-memory files of `domain`'s ports: "fastrtps_port<N>" with its "_el"/"_sl"
/// lock files and "sem.fastrtps_port<N>_mutex", N in the domain's RTPS port range (the default
/// mapping: portBase + domainIDGain * domain, domainIDGain ports).
inline bool IsDomainPortFile(const std::string& name, int domain) {
  const std::string tag = services::kSharedMemoryPortFilePrefix;
  const size_t at = name.rfind("sem.", 0) == 0 ? 4 : 0;
  if (name.compare(at, tag.size(), tag) != 0) return false;
  int port = 0;
  if (std::sscanf(name.c_str() + at + tag.size(), "%d", &port) != 1) return false;
  const eprosima::fastrtps::rtps::PortParameters mapping;
  const int first = mapping.portBase + mapping.domainIDGain * domain;
  return port >= first && port < first + mapping.domainIDGain;
}

/// Removes every shared-memory port file of `domain`. Call only once no participant of `domain`
/// runs any more: then each one is left by a killed process, or by a participant a killed
/// process had written to. Returns how many files were removed.
inline int RemoveDomainPortFiles(int domain) {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    std::error_code remove_ec;
    if (IsDomainPortFile(name, domain) && std::filesystem::remove(entry.path(), remove_ec)) ++removed;
  }
  return removed;
}

}  // namespace footfall::testing_support
