#pragma once
// Helpers shared by the DDS tests and their peer process footfall_dds_echo.
//
// Isolation: every test uses its own domain id (kDomainBase + index) AND a partition unique to the
// run (test name + pid + clock), so parallel ctest jobs and another engineer running the same tests
// on this host at the same time never match each other's endpoints.

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "footfall/idl/footfall.h"
#include "footfall/services/participant.h"

namespace footfall::test {

inline constexpr int kDomainBase = 40;

/// Participant options of a test endpoint: its domain, its run-unique partition, a name.
inline services::ParticipantOptions Options(int domain, const std::string& partition, const std::string& name,
                                            services::Transport transport = services::Transport::kSharedMemoryAndUdp) {
  services::ParticipantOptions options;
  options.domain_id = domain;
  options.partition = partition;
  options.transport = transport;
  options.name = name;
  return options;
}

/// Topics of the echo peer (JobResult type, JobResult QoS): the test writes requests, the peer
/// writes every received sample back unchanged as a reply.
inline constexpr const char* kEchoRequestTopic = "footfall/test/echo_request";
inline constexpr const char* kEchoReplyTopic = "footfall/test/echo_reply";

/// "footfall-test-<what>-<pid>-<ns>": unique per call.
std::string UniquePartition(const std::string& what);

/// Turns Fast DDS's intraprocess shortcut off so that participants of one process talk through the
/// transports (shared memory / UDP), as separate processes do. Call before creating participants.
void DisableIntraprocessDelivery();

/// A gtest environment that calls DisableIntraprocessDelivery() before any test of the binary runs.
/// Register it once per test file: `::testing::AddGlobalTestEnvironment(new test::WireEnvironment)`.
class WireEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { DisableIntraprocessDelivery(); }
};

/// Deterministic text of about `bytes` bytes shaped like the core's plan JSON (knots of q, v, u,
/// lambda with full-precision doubles), with some non-ASCII UTF-8 in it.
std::string PlanLikeJson(size_t bytes, unsigned seed);

/// A JobResult with every field set to something recognisable; plan_json = `plan_json`.
msg::JobResult MakeJobResult(const std::string& job_id, std::string plan_json);


/// Cleans the shared-memory files a killed Fast DDS process leaves: runs `fastdds shm clean` (segments
/// and ports whose owner died; returns its exit code, -1 if it could not run), then removes the ports
/// of `domain` that nobody listens on any more (no "_el" lock file: the tool skips those, but a
/// killed process that had opened a live participant's port leaves them behind when that
/// participant closes) with their "sem.*_mutex" files.
int CleanSharedMemory(int domain);

/// Port files of `domain` ("fastrtps_port<N>", N in the domain's RTPS port range) without a lock file.
std::vector<std::string> OrphanPortFiles(int domain);

/// Names in /dev/shm starting with "fastrtps_" or "sem.fastrtps_".
std::vector<std::string> FastDdsShmFiles();

}  // namespace footfall::test
