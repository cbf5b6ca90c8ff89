// TRANSIENT_LOCAL topics: a sample written before any reader exists reaches a reader that joins
// later, and with KEEP_LAST 1 per instance only the newest sample of each instance.
#include <gtest/gtest.h>

#include <map>

#include "dds_test_util.h"
#include "footfall/services/topics.h"

namespace footfall::services {
namespace {

using namespace std::chrono_literals;
using test::kDomainBase;

const auto* const kWire = ::testing::AddGlobalTestEnvironment(new test::WireEnvironment);

using test::Options;

msg::BestPlan MakeBestPlan(const std::string& request_id, uint32_t revision, double cost) {
  msg::BestPlan plan;
  plan.request_id(request_id);
  plan.schema_version(msg::CURRENT_SCHEMA_VERSION);
  plan.revision(revision);
  plan.job_id(request_id + "/" + std::to_string(revision));
  plan.cost(cost);
  plan.improved_after_deadline(revision > 1);
  plan.plan_json(test::PlanLikeJson(20'000, revision));
  return plan;
}

TEST(DurabilityTest, LateJoiningClientGetsTheNewestBestPlanOfEachRequest) {
  const std::string partition = test::UniquePartition("best-plan");
  Participant gateway(Options(kDomainBase + 6, partition, "gateway"));
  auto writer = MakeWriter<msg::BestPlan>(gateway);
  // Written while no reader exists anywhere: only the writer's history can deliver them.
  ASSERT_TRUE(writer->Write(MakeBestPlan("request-a", 1, 30.0)));
  ASSERT_TRUE(writer->Write(MakeBestPlan("request-a", 2, 12.8)));  // replaces revision 1 (KEEP_LAST 1)
  ASSERT_TRUE(writer->Write(MakeBestPlan("request-b", 1, 5.0)));
  ASSERT_EQ(writer->matched_readers(), 0);

  Participant client(Options(kDomainBase + 6, partition, "late client"));
  auto reader = MakeReader<msg::BestPlan>(client);
  std::map<std::string, std::vector<uint32_t>> revisions;
  std::map<std::string, msg::BestPlan> latest;
  for (int i = 0; i < 2; ++i) {
    auto sample = reader->Take(5s);
    ASSERT_TRUE(sample.has_value()) << "the late reader received " << i << " of 2 best plans";
    revisions[sample->data.request_id()].push_back(sample->data.revision());
    latest[sample->data.request_id()] = sample->data;
  }
  EXPECT_FALSE(reader->Take(300ms).has_value()) << "more than the newest plan per request arrived";
  EXPECT_EQ(revisions["request-a"], std::vector<uint32_t>{2});
  EXPECT_EQ(revisions["request-b"], std::vector<uint32_t>{1});
  EXPECT_TRUE(latest["request-a"] == MakeBestPlan("request-a", 2, 12.8));
  EXPECT_TRUE(latest["request-b"] == MakeBestPlan("request-b", 1, 5.0));
}

// The race the Job topic's durability is there for: the gateway assigns a job as soon as it sees a
// worker, possibly before its job writer matched that worker's job reader.
TEST(DurabilityTest, JobWrittenBeforeTheWorkerReaderMatchedStillArrives) {
  const std::string partition = test::UniquePartition("job");
  Participant gateway(Options(kDomainBase + 7, partition, "gateway"));
  auto writer = MakeWriter<msg::Job>(gateway);
  msg::Job job;
  job.job_id("request-a/0");
  job.request_id("request-a");
  job.worker_id("worker-1");
  job.problem_yaml("model: bouncing_ball\n");
  ASSERT_TRUE(writer->Write(job));

  Participant worker(Options(kDomainBase + 7, partition, "worker"));
  auto reader = MakeReader<msg::Job>(worker);
  auto sample = reader->Take(5s);
  ASSERT_TRUE(sample.has_value()) << "a late worker reader did not receive the job written before it";
  EXPECT_TRUE(sample->data == job);
}

}  // namespace
}  // namespace footfall::services
