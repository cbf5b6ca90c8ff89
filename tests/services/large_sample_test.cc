// Large samples (a JobResult whose plan JSON is > 300 kB) arrive byte-equal: between two
// participants of this process over shared memory only and over UDP only (intraprocess delivery
// off, so the transport is really used), and through a second process (footfall_dds_echo).
// Round-trip times are printed and recorded as test properties; they are not asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <csignal>
#include <optional>
#include <sys/wait.h>

#include "dds_test_util.h"
#include "process.h"
#include "footfall/services/topics.h"

namespace footfall::services {
namespace {

using namespace std::chrono_literals;
using test::kDomainBase;
using test::EchoClient;
using test::ResultReader;
using test::ResultWriter;

const auto* const kWire = ::testing::AddGlobalTestEnvironment(new test::WireEnvironment);

constexpr size_t kLargeBytes = 300 * 1024;

using test::Options;


/// The echo inside this process (the peer process does the same in dds_echo.cc).
struct InProcessEcho {
  explicit InProcessEcho(Participant& participant)
      : replies(participant, test::kEchoReplyTopic, JobResultQos().writer),
        requests(participant, test::kEchoRequestTopic, JobResultQos().reader,
                 ResultReader::Callbacks{.on_sample = [this](const msg::JobResult& r, const auto&) {
                   EXPECT_TRUE(replies.WriteFinal(r));
                 }}) {}
  ResultWriter replies;
  ResultReader requests;
};

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// Both directions matched on both sides. `requests.WaitForMatch` only says that the client's
/// writer matched the echo's reader; the echo's reader may match the writer later and then miss
/// the first samples (a known Fast DDS gap: eProsima/Fast-DDS#2641, #3009). With the echo in this
/// process all four endpoints can be asked; across processes the test sends small pings until one
/// comes back (an application-level handshake, as a pipeline process would).
void WaitUntilEchoing(EchoClient& client, InProcessEcho* echo) {
  ASSERT_TRUE(client.requests.WaitForMatch(5s)) << "the echo's reader never matched";
  ASSERT_TRUE(client.replies.WaitForMatch(5s)) << "the echo's writer never matched";
  if (echo != nullptr) {
    ASSERT_TRUE(echo->requests.WaitForMatch(5s));
    ASSERT_TRUE(echo->replies.WaitForMatch(5s));
    return;
  }
  ASSERT_TRUE(test::PingUntilAnswered(client)) << "the echo process never answered a ping";
}

/// Sends `count` results of `bytes` bytes of plan JSON and checks each comes back byte-equal.
void ExpectRoundTripsIntact(EchoClient& client, const std::string& label, size_t bytes, int count) {
  std::vector<double> round_trip_us;
  for (int i = 0; i < count; ++i) {
    // Ids are never reused (as in the pipeline): rewriting an instance right after unregistering it
    // made Fast DDS 2.9.1 refuse the next unregister now and then (docs/topics.md).
    const std::string job_id = label + "/" + std::to_string(bytes) + "/" + std::to_string(i);
    const msg::JobResult sent = test::MakeJobResult(job_id, test::PlanLikeJson(bytes, 1000u + i));
    ASSERT_GE(sent.plan_json().size(), bytes);
    const auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(client.requests.WriteFinal(sent)) << job_id;  // one write per job, as a worker does
    std::optional<Sample<msg::JobResult>> reply;
    do reply = client.replies.Take(5s);
    while (reply && reply->data.job_id() != job_id);  // (nothing else is in flight)
    const auto stop = std::chrono::steady_clock::now();
    ASSERT_TRUE(reply.has_value()) << job_id << ": no reply within 5 s";
    round_trip_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
    ASSERT_EQ(reply->data.plan_json().size(), sent.plan_json().size()) << job_id;
    EXPECT_TRUE(reply->data.plan_json() == sent.plan_json()) << job_id << ": plan JSON differs";
    EXPECT_TRUE(reply->data == sent) << job_id << ": a field differs";
  }
  // The first round trip includes warming up (allocations, page faults of fresh buffers).
  const double first = round_trip_us.front();
  const std::vector<double> rest(round_trip_us.begin() + 1, round_trip_us.end());
  const double median = rest.empty() ? first : Median(rest);
  const double worst = rest.empty() ? first : *std::max_element(rest.begin(), rest.end());
  std::printf("[ timing   ] %s: %zu B plan JSON: first round trip %.0f us; next %zu: median %.0f us, max %.0f us\n",
              label.c_str(), bytes, first, rest.size(), median, worst);
  const std::string key = label + "_" + std::to_string(bytes) + "B_";
  ::testing::Test::RecordProperty(key + "first_us", std::to_string(first));
  ::testing::Test::RecordProperty(key + "median_us", std::to_string(median));
  ::testing::Test::RecordProperty(key + "max_us", std::to_string(worst));
}

/// 21 round trips of kLargeBytes (the first one warms up), then 3 of 1 MiB.
void ExpectLargeRoundTripsIntact(EchoClient& client, const std::string& label) {
  ExpectRoundTripsIntact(client, label, kLargeBytes, 21);
  ExpectRoundTripsIntact(client, label, 1024 * 1024, 3);
}

/// Two participants of this process on `domain` over `transport` only, one of them echoing.
void ExpectLargeRoundTripsInProcess(int domain, const std::string& what, Transport transport,
                                    const std::string& label) {
  const std::string partition = test::UniquePartition(what);
  Participant test_side(Options(domain, partition, "test", transport));
  Participant echo_side(Options(domain, partition, "echo", transport));
  InProcessEcho echo(echo_side);
  EchoClient client(test_side);
  WaitUntilEchoing(client, &echo);
  ExpectLargeRoundTripsIntact(client, label);
}

TEST(LargeSampleTest, JobResultOver300kBIntactOverSharedMemoryInProcess) {
  ExpectLargeRoundTripsInProcess(kDomainBase + 3, "large-shm", Transport::kSharedMemoryOnly, "shm_in_process");
}

TEST(LargeSampleTest, JobResultOver300kBIntactOverUdpInProcess) {
  ExpectLargeRoundTripsInProcess(kDomainBase + 4, "large-udp", Transport::kUdpOnly, "udp_in_process");
}

TEST(LargeSampleTest, JobResultOver300kBIntactAcrossProcesses) {
  const int domain = kDomainBase + 5;
  const std::string partition = test::UniquePartition("large-process");
  testing_support::Process echo({FOOTFALL_DDS_ECHO, "--echo", "--domain", std::to_string(domain), "--partition", partition});
  Participant test_side(Options(domain, partition, "test", Transport::kSharedMemoryAndUdp));
  EchoClient client(test_side);
  WaitUntilEchoing(client, nullptr);
  ExpectLargeRoundTripsIntact(client, "two_processes");
  echo.Signal(SIGTERM);
  int status = 0;
  ASSERT_TRUE(echo.Wait(5s, &status)) << "footfall_dds_echo did not exit on SIGTERM";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "footfall_dds_echo exit status " << status;
}

}  // namespace
}  // namespace footfall::services
