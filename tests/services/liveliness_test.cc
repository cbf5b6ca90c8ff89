// WorkerStatus liveliness: a worker process that is SIGKILLed (no goodbye, no unregister) is
// reported not alive by the gateway's reader within the lease (2 s) plus a margin, while a running
// worker is never reported lost. Cleans the shared-memory files the killed process left behind.
#include <gtest/gtest.h>

#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <optional>
#include <sys/wait.h>
#include <thread>

#include "dds_test_util.h"
#include "process.h"
#include "shm_cleanup.h"
#include "footfall/services/topics.h"

namespace footfall::services {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using eprosima::fastdds::dds::LivelinessChangedStatus;
using eprosima::fastdds::dds::SampleInfo;
using eprosima::fastrtps::rtps::InstanceHandle_t;

constexpr auto kMargin = 1500ms;

TEST(LivelinessTest, SigkilledWorkerIsReportedNotAliveWithinTheLease) {
  const int domain = test::kDomainBase + 8;
  const std::string partition = test::UniquePartition("liveliness");
  const std::string worker_id = "worker-" + partition;

  std::mutex mutex;
  std::condition_variable changed;
  std::optional<InstanceHandle_t> worker_writer;  // the publication handle of the worker's status writer
  uint64_t heartbeats = 0;
  std::vector<std::pair<Clock::time_point, LivelinessChangedStatus>> events;
  int instance_notifications = 0;  // informational: instance-state samples (e.g. NOT_ALIVE_NO_WRITERS)
  auto lost = [&](const LivelinessChangedStatus& status) {
    return status.not_alive_count_change > 0 && worker_writer && status.last_publication_handle == *worker_writer;
  };

  ParticipantOptions options;
  options.domain_id = domain;
  options.partition = partition;
  options.name = "gateway";
  {  // the gateway's participant lives in this scope; the shared-memory cleanup comes after it
  Participant gateway(options);
  auto reader = MakeReader<msg::WorkerStatus>(
      gateway, {.on_sample =
                    [&](const msg::WorkerStatus& status, const SampleInfo& info) {
                      if (status.worker_id() != worker_id) return;
                      std::lock_guard<std::mutex> lock(mutex);
                      worker_writer = info.publication_handle;
                      heartbeats = status.heartbeat_seq();
                      changed.notify_all();
                    },
                .on_liveliness_changed =
                    [&](const LivelinessChangedStatus& status) {
                      std::lock_guard<std::mutex> lock(mutex);
                      events.emplace_back(Clock::now(), status);
                      changed.notify_all();
                    },
                .on_instance_state =
                    [&](const SampleInfo&) {
                      std::lock_guard<std::mutex> lock(mutex);
                      ++instance_notifications;
                    }});

  testing_support::Process worker(
      {FOOTFALL_DDS_ECHO, "--worker-id", worker_id, "--domain", std::to_string(domain), "--partition", partition});
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(changed.wait_for(lock, 5s, [&] { return worker_writer.has_value(); }))
        << "no WorkerStatus from the worker process within 5 s";
  }

  // Alive for longer than a lease: automatic liveliness must keep it alive.
  std::this_thread::sleep_for(kWorkerLivelinessLease + 500ms);
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [when, status] : events) EXPECT_FALSE(lost(status)) << "a running worker was reported lost";
    EXPECT_GE(heartbeats, 5u) << "the worker's heartbeats stopped arriving";
    EXPECT_EQ(reader->liveliness().alive_count, 1);
  }

  const auto killed_at = Clock::now();
  worker.Signal(SIGKILL);
  std::optional<Clock::time_point> lost_at;
  {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait_for(lock, kWorkerLivelinessLease + kMargin, [&] {
      for (const auto& [when, status] : events)
        if (lost(status)) {
          lost_at = when;
          return true;
        }
      return false;
    });
  }
  ASSERT_TRUE(lost_at.has_value()) << "liveliness not lost within lease "
                                   << kWorkerLivelinessLease.count() << " ms + " << kMargin.count() << " ms";
  const double detect_ms = std::chrono::duration<double, std::milli>(*lost_at - killed_at).count();
  std::printf("[ timing   ] worker SIGKILLed; liveliness lost after %.0f ms (lease %lld ms)\n", detect_ms,
              static_cast<long long>(kWorkerLivelinessLease.count()));
  RecordProperty("liveliness_lost_after_ms", std::to_string(detect_ms));
  EXPECT_EQ(reader->liveliness().alive_count, 0);
  std::this_thread::sleep_for(100ms);
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::printf("[ info     ] instance-state notifications after the kill: %d\n", instance_notifications);
  }

  int status = 0;
  ASSERT_TRUE(worker.Wait(2s, &status));
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  }

  // The killed process could not remove its shared-memory ports (what ParticipantIdWithFreshPorts
  // relies on), and it left references to the gateway's ports, which therefore stay behind too.
  // The domain's port files go now; the killed process's segment goes with the fixture footfall_shm.
  const int removed = testing_support::RemoveDomainPortFiles(domain);
  std::printf("[ shm      ] removed %d port files of domain %d\n", removed, domain);
  EXPECT_GE(removed, 2) << "the killed worker's unicast ports were not left behind";
}

}  // namespace
}  // namespace footfall::services
