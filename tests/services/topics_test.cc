// The topic table over real Fast DDS: samples arrive with every field intact, every topic's writer
// and reader QoS match, and keyed topics take more instances than Fast DDS's default limit of 10.
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <limits>
#include <set>
#include <thread>

#include "dds_test_util.h"
#include "footfall/services/topics.h"

namespace footfall::services {
namespace {

using namespace std::chrono_literals;
using test::kDomainBase;

const auto* const kWire = ::testing::AddGlobalTestEnvironment(new test::WireEnvironment);

using test::Options;

/// Whether every endpoint (writer or reader) matched, each waited for in turn up to 5 s; the
/// failure names the first that did not (0-based, in argument order).
template <class... Endpoints>
::testing::AssertionResult AllMatched(const Endpoints&... endpoints) {
  int matched = 0;  // stops at the first one that does not match, as consecutive ASSERTs would
  if ((... && (endpoints.WaitForMatch(5s) && ++matched > 0))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "endpoint " << matched << " never matched";
}

msg::PlanRequest FullPlanRequest() {
  msg::PlanRequest request;
  request.request_id("client-7/request-0042");
  request.schema_version(msg::CURRENT_SCHEMA_VERSION);
  request.client_id("client-7@bench-host");
  request.problem_name("hopper_platform.yaml");
  request.problem_yaml("model: planar_hopper\nsteps: 40\ncontact:\n  mu: 0.8   # μ, Coulomb\n"
                       "terrain:\n  boxes: [{x: 1.0, height: 0.2}]\n\tstrategy: relax\n");
  request.deadline_s(2.5);
  request.improve_after_deadline(true);
  request.strategies({"relax", "fb", "alm"});
  request.backends({"ipopt", "nlopt"});
  request.seeds_per_variant(3);
  request.warm_start_json("{\"model\": \"planar_hopper\", \"trajectory\": []}");
  request.submitted_unix_ns(std::numeric_limits<uint64_t>::max() - 1);
  return request;
}

TEST(TopicsTest, PlanRequestArrivesWithEveryFieldIntact) {
  const std::string partition = test::UniquePartition("plan-request");
  Participant client(Options(kDomainBase + 0, partition, "client"));
  Participant gateway(Options(kDomainBase + 0, partition, "gateway"));
  auto reader = MakeReader<msg::PlanRequest>(gateway);
  auto writer = MakeWriter<msg::PlanRequest>(client);
  // Both sides: the reader may match the writer after the writer matched it, and miss what was
  // written in between (Fast DDS #2641).
  ASSERT_TRUE(writer->WaitForMatch(5s)) << "the gateway's reader never matched";
  ASSERT_TRUE(reader->WaitForMatch(5s));

  const msg::PlanRequest sent = FullPlanRequest();
  ASSERT_TRUE(writer->Write(sent));
  auto received = reader->Take(5s);
  ASSERT_TRUE(received.has_value()) << "no PlanRequest within 5 s";
  const msg::PlanRequest& got = received->data;
  EXPECT_EQ(got.request_id(), sent.request_id());
  EXPECT_EQ(got.schema_version(), msg::CURRENT_SCHEMA_VERSION);
  EXPECT_EQ(got.client_id(), sent.client_id());
  EXPECT_EQ(got.problem_name(), sent.problem_name());
  EXPECT_EQ(got.problem_yaml(), sent.problem_yaml());
  EXPECT_EQ(got.deadline_s(), 2.5);
  EXPECT_TRUE(got.improve_after_deadline());
  EXPECT_EQ(got.strategies(), (std::vector<std::string>{"relax", "fb", "alm"}));
  EXPECT_EQ(got.backends(), (std::vector<std::string>{"ipopt", "nlopt"}));
  EXPECT_EQ(got.seeds_per_variant(), 3u);
  EXPECT_EQ(got.warm_start_json(), sent.warm_start_json());
  EXPECT_EQ(got.submitted_unix_ns(), std::numeric_limits<uint64_t>::max() - 1);
  EXPECT_TRUE(got == sent) << "a field not checked above differs";
  EXPECT_TRUE(received->info.valid_data);
  EXPECT_FALSE(reader->Take(100ms).has_value()) << "one write must give one sample";
}

// The generated getKey() keeps its buffers in the type object every endpoint of a participant shares;
// the participant registers types wrapped in KeySafePubSubType, which uses buffers of its own. Four threads computing keys at once
// must all get the single-threaded result (the bare generated type gives wrong handles here).
TEST(TopicsTest, InstanceKeysAreRightWhenComputedFromManyThreads) {
  using Handle = eprosima::fastrtps::rtps::InstanceHandle_t;
  KeySafePubSubType<msg::JobResultPubSubType> shared_type;
  msg::JobResultPubSubType reference;  // single-threaded only
  std::vector<msg::JobResult> samples(64);
  std::vector<Handle> expected(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    samples[i].job_id("request-" + std::string(i % 40, 'x') + "/" + std::to_string(i));
    ASSERT_TRUE(reference.getKey(&samples[i], &expected[i], false));
  }
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int n = 0; n < 20000; ++n) {
        const size_t k = static_cast<size_t>(n * 7 + t * 13) % samples.size();
        Handle handle;
        if (!shared_type.getKey(&samples[k], &handle, false) || !(handle == expected[k])) ++wrong;
      }
    });
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(wrong.load(), 0) << "instance keys corrupted by concurrent computation";

  // Longer than the generated key buffer (255 bytes): still a handle, the MD5 of the whole key, so
  // that the sample reaches the service that refuses the id by name.
  msg::JobResult too_long, other;
  too_long.job_id(std::string(300, 'k'));
  other.job_id(std::string(299, 'k'));
  Handle handle, other_handle;
  ASSERT_TRUE(shared_type.getKey(&too_long, &handle, false));
  ASSERT_TRUE(shared_type.getKey(&other, &other_handle, false));
  EXPECT_TRUE(handle.isDefined());
  EXPECT_FALSE(handle == other_handle);
}

// One sample through each topic of the table, with the table's writer and reader QoS: catches a
// writer/reader pair that does not match (e.g. reliable reader, best-effort writer) or a QoS that
// Fast DDS refuses.
template <class T>
void ExpectTopicDelivers(Participant& writer_side, Participant& reader_side, const T& sample) {
  SCOPED_TRACE(TopicTraits<T>::kName);
  auto reader = MakeReader<T>(reader_side);
  auto writer = MakeWriter<T>(writer_side);
  ASSERT_TRUE(writer->WaitForMatch(5s)) << "writer and reader never matched";
  ASSERT_TRUE(reader->WaitForMatch(5s));
  ASSERT_TRUE(writer->Write(sample));
  auto received = reader->Take(5s);
  ASSERT_TRUE(received.has_value()) << "nothing received";
  EXPECT_TRUE(received->data == sample);
}

TEST(TopicsTest, EveryTopicOfTheTableMatchesAndDelivers) {
  const std::string partition = test::UniquePartition("every-topic");
  Participant a(Options(kDomainBase + 1, partition, "a"));
  Participant b(Options(kDomainBase + 1, partition, "b"));

  ExpectTopicDelivers(a, b, FullPlanRequest());
  msg::Job job;
  job.job_id("r1/0");
  job.request_id("r1");
  job.worker_id("w1");
  job.strategy(msg::STRATEGY_ALM);
  job.backend(msg::BACKEND_IPOPT);
  job.problem_yaml("model: bouncing_ball\n");
  job.seed(7);
  ExpectTopicDelivers(a, b, job);
  msg::JobProgress progress;
  progress.job_id("r1/0");
  progress.iteration(12);
  progress.objective(3.25);
  ExpectTopicDelivers(a, b, progress);
  ExpectTopicDelivers(a, b, test::MakeJobResult("r1/0", "{\"trajectory\": []}"));
  msg::BestPlan best;
  best.request_id("r1");
  best.revision(2);
  best.improved_after_deadline(true);
  best.plan_json("{}");
  ExpectTopicDelivers(a, b, best);
  msg::WorkerStatus status;
  status.worker_id("w1");
  status.state(msg::WORKER_BUSY);
  status.backends({msg::BACKEND_IPOPT, msg::BACKEND_NLOPT});
  ExpectTopicDelivers(a, b, status);
  msg::ErrorReport error;
  error.request_id("r1");
  error.field("strategies[1]");
  error.message("unknown strategy 'fbx'");
  ExpectTopicDelivers(a, b, error);
  msg::RequestDone done;
  done.request_id("r1");
  done.reason(msg::DONE_DEADLINE);
  ExpectTopicDelivers(a, b, done);
}

// Fast DDS's default ResourceLimitsQosPolicy allows 10 instances; a gateway sees far more requests
// and workers. All 25 instances of each keyed topic must arrive.
TEST(TopicsTest, KeyedTopicsTakeMoreThanTenInstances) {
  constexpr int kInstances = 25;
  const std::string partition = test::UniquePartition("instances");
  Participant a(Options(kDomainBase + 2, partition, "a"));
  Participant b(Options(kDomainBase + 2, partition, "b"));
  auto status_reader = MakeReader<msg::WorkerStatus>(b);
  auto status_writer = MakeWriter<msg::WorkerStatus>(a);
  auto request_reader = MakeReader<msg::PlanRequest>(b);
  auto request_writer = MakeWriter<msg::PlanRequest>(a);
  ASSERT_TRUE(AllMatched(*status_writer, *request_writer, *status_reader, *request_reader));
  for (int i = 0; i < kInstances; ++i) {
    msg::WorkerStatus status;
    status.worker_id("worker-" + std::to_string(i));
    ASSERT_TRUE(status_writer->Write(status)) << "worker instance " << i;
    msg::PlanRequest request;
    request.request_id("request-" + std::to_string(i));
    ASSERT_TRUE(request_writer->Write(request)) << "request instance " << i;
  }
  std::set<std::string> workers, requests;
  while (workers.size() < kInstances) {
    auto sample = status_reader->Take(5s);
    ASSERT_TRUE(sample.has_value()) << "only " << workers.size() << " worker instances arrived";
    workers.insert(sample->data.worker_id());
  }
  while (requests.size() < kInstances) {
    auto sample = request_reader->Take(5s);
    ASSERT_TRUE(sample.has_value()) << "only " << requests.size() << " request instances arrived";
    requests.insert(sample->data.request_id());
  }
}

// Write-once instances are unregistered once acknowledged (WriteFinal) so the writer frees its copy;
// the unregister notification must not evict the data from a reader that takes it late (reader
// depth >= 2), later instances must still flow (Fast DDS 2.9's DYNAMIC memory policies lost them),
// and every instance must end up unregistered (readers see it disposed).
TEST(TopicsTest, WriteFinalSamplesReachAReaderThatTakesThemLate) {
  constexpr int kSamples = 10;
  const std::string partition = test::UniquePartition("write-final");
  Participant a(Options(kDomainBase + 10, partition, "a"));
  Participant b(Options(kDomainBase + 10, partition, "b"));
  std::atomic<int> request_notifications{0};
  auto request_reader = MakeReader<msg::PlanRequest>(
      b, {.on_instance_state = [&](const eprosima::fastdds::dds::SampleInfo&) { ++request_notifications; }});
  auto result_reader = MakeReader<msg::JobResult>(b);
  auto request_writer = MakeWriter<msg::PlanRequest>(a);
  auto result_writer = MakeWriter<msg::JobResult>(a);
  ASSERT_TRUE(AllMatched(*request_writer, *result_writer, *request_reader, *result_reader));
  for (int i = 0; i < kSamples; ++i) {
    msg::PlanRequest request = FullPlanRequest();
    request.request_id("request-" + std::to_string(i));
    ASSERT_TRUE(request_writer->WriteFinal(request)) << i;
    ASSERT_TRUE(result_writer->WriteFinal(test::MakeJobResult("job-" + std::to_string(i), test::PlanLikeJson(40'000, i))))
        << i;
  }
  // Take late: by now the samples are acknowledged and (mostly) unregistered.
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while ((request_writer->pending_final_instances() > 0 || result_writer->pending_final_instances() > 0) &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  EXPECT_EQ(request_writer->pending_final_instances(), 0u) << "instances not unregistered within 3 s";
  EXPECT_EQ(result_writer->pending_final_instances(), 0u);
  std::this_thread::sleep_for(200ms);  // let the unregister notifications arrive
  std::set<std::string> requests, results;
  while (auto sample = request_reader->Take(300ms)) requests.insert(sample->data.request_id());
  while (auto sample = result_reader->Take(300ms)) results.insert(sample->data.job_id());
  EXPECT_EQ(requests.size(), static_cast<size_t>(kSamples));
  EXPECT_EQ(results.size(), static_cast<size_t>(kSamples));
  EXPECT_EQ(request_notifications.load(), kSamples) << "every request instance should be seen disposed";
}

// on_listener_thread: on_sample runs inside Fast DDS's on_data_available (no dispatch thread). Every
// sample still arrives once, in order, and instance-state notifications (WriteFinal's unregister)
// reach on_instance_state; destroying the reader while a writer keeps writing is safe.
TEST(TopicsTest, ListenerThreadReaderGetsEverySampleAndNotification) {
  const std::string partition = test::UniquePartition("listener-thread");
  Participant a(Options(112, partition, "a"));
  Participant b(Options(112, partition, "b"));
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::string> got;
  std::set<std::thread::id> threads;
  int disposed = 0;
  auto reader = MakeReader<msg::PlanRequest>(
      b, {.on_sample =
              [&](const msg::PlanRequest& r, const auto&) {
                std::lock_guard<std::mutex> lock(m);
                got.push_back(r.request_id());
                threads.insert(std::this_thread::get_id());
                cv.notify_all();
              },
          .on_instance_state =
              [&](const eprosima::fastdds::dds::SampleInfo&) {
                std::lock_guard<std::mutex> lock(m);
                ++disposed;
                cv.notify_all();
              },
          .on_listener_thread = true});
  auto writer = MakeWriter<msg::PlanRequest>(a);
  ASSERT_TRUE(writer->WaitForMatch(5s));
  ASSERT_TRUE(reader->WaitForMatch(5s));
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    msg::PlanRequest r = FullPlanRequest();
    r.request_id("inline-" + std::to_string(i));
    ASSERT_TRUE(writer->WriteFinal(r));
  }
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return static_cast<int>(got.size()) >= n && disposed >= n; }))
        << got.size() << " samples, " << disposed << " notifications";
    for (int i = 0; i < n; ++i) EXPECT_EQ(got[i], "inline-" + std::to_string(i));
    EXPECT_EQ(static_cast<int>(got.size()), n);
    EXPECT_EQ(threads.count(std::this_thread::get_id()), 0u);
  }
  std::atomic<bool> stop{false};
  std::thread more([&] {
    for (int i = 0; !stop; ++i) {
      msg::PlanRequest r = FullPlanRequest();
      r.request_id("more-" + std::to_string(i));
      (void)writer->Write(r);
      std::this_thread::sleep_for(1ms);
    }
  });
  std::this_thread::sleep_for(50ms);
  reader.reset();  // while samples keep arriving
  stop = true;
  more.join();
}

}  // namespace
}  // namespace footfall::services
