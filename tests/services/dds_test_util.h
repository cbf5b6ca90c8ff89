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
#include "footfall/services/topics.h"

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

using ResultWriter = services::TypedWriter<msg::JobResult, msg::JobResultPubSubType>;
using ResultReader = services::TypedReader<msg::JobResult, msg::JobResultPubSubType>;

/// The test's side of the echo: writes requests, reads replies.
struct EchoClient {
  explicit EchoClient(services::Participant& participant)
      : requests(participant, kEchoRequestTopic, services::JobResultQos().writer),
        replies(participant, kEchoReplyTopic, services::JobResultQos().reader) {}
  ResultWriter requests;
  ResultReader replies;
};

/// Pings the echo peer ("ping/<i>" JobResults, 0.5 s apart, up to `pings` of them) until one comes
/// back, then drains later pongs. False if none came back. A process's first samples can be lost
/// right after discovery (docs/topics.md "Discovery"), hence several pings.
bool PingUntilAnswered(EchoClient& client, int pings = 20);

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


}  // namespace footfall::test
