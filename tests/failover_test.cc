// Restarts and a second gateway (issue 13 items 5 and 6), with real processes over real Fast DDS,
// each test on its own domain: the gateway is killed with SIGKILL at each stage of a request and
// every request is still answered, once; a hot standby takes over within 1 s of the active
// gateway's death.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "footfall/cito/plan/plan.h"
#include "footfall/services/topics.h"
#include "process.h"
#include "process_test_fixture.h"
#include "test_files.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace std::chrono_literals;

namespace {
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;
using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;

using footfall::testing_support::Example;
using footfall::testing_support::ExampleText;
using footfall::testing_support::Fixture;

int CountOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// Every answer on the domain, with the participant that wrote it.
struct AnswerLog {
  std::mutex m;
  std::map<std::string, std::vector<Prefix>> done;         // request id -> writers of its RequestDones
  std::map<std::string, std::vector<Prefix>> final_plans;  // request id -> writers of its final BestPlans
  std::map<std::string, std::set<Prefix>> job_writers;     // job id -> participants that wrote it
  std::map<std::string, msg::BestPlan> best;               // newest of each request
};

class Failover : public ProcessTest {
 protected:
  Failover() : ProcessTest("footfall_failover_") {}
  void TearDown() override {
    client_.reset();
    planners_.clear();
    gateways_.clear();
    observe_.reset();
    observer_.reset();
    CleanUp();
  }
  /// Gateway `name` on the test's domain with the state directory `state` (empty: none).
  Process& StartGateway(const std::string& name, const std::string& state, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_GATEWAY, "--domain", Domain(), "--heartbeat-timeout", "1.5", "--verify", "off"};
    if (!state.empty()) args.insert(args.end(), {"--state-dir", (dir_ / state).string()});
    args.insert(args.end(), extra.begin(), extra.end());
    auto p = std::make_unique<Process>(args, dir_ / (name + std::to_string(starts_++) + ".log"));
    return *(gateways_[name] = std::move(p));
  }
  void StartPlanner(const std::string& id) {
    planners_[id] = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_PLANNER, "--domain", Domain(), "--id", id, "--heartbeat", "0.2"},
        dir_ / (id + ".log"));
    ASSERT_TRUE(planners_[id]->WaitForLog("ready", 10s)) << planners_[id]->Log();
  }
  /// `footfall plan` in the background.
  void StartClient(const std::string& problem, const std::vector<std::string>& extra) {
    std::vector<std::string> args{FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem", problem, "--out",
                                  (dir_ / "plan.json").string(), "--timeout", "60"};
    args.insert(args.end(), extra.begin(), extra.end());
    client_ = std::make_unique<Process>(args, dir_ / "client.log");
  }
  services::ParticipantOptions Observer() const {
    services::ParticipantOptions po;
    po.domain_id = domain_;
    po.name = "failover test observer";
    return po;
  }
  /// Readers that record every answer into `log`; destroyed before their participant.
  struct Observe {
    Observe(services::Participant& p, AnswerLog& log)
        : done(services::MakeReader<msg::RequestDone>(p, {.on_sample = [&log](const msg::RequestDone& d, const auto& info) {
            std::lock_guard<std::mutex> lock(log.m);
            log.done[d.request_id()].push_back(info.sample_identity.writer_guid().guidPrefix);
          }})),
          best(services::MakeReader<msg::BestPlan>(p, {.on_sample = [&log](const msg::BestPlan& b, const auto& info) {
            std::lock_guard<std::mutex> lock(log.m);
            if (b.final_plan()) log.final_plans[b.request_id()].push_back(info.sample_identity.writer_guid().guidPrefix);
            log.best[b.request_id()] = b;
          }})),
          jobs(services::MakeReader<msg::Job>(p, {.on_sample = [&log](const msg::Job& j, const auto& info) {
            std::lock_guard<std::mutex> lock(log.m);
            log.job_writers[j.job_id()].insert(info.sample_identity.writer_guid().guidPrefix);
          }})) {}
    std::unique_ptr<services::Reader<msg::RequestDone>> done;
    std::unique_ptr<services::Reader<msg::BestPlan>> best;
    std::unique_ptr<services::Reader<msg::Job>> jobs;
  };
  static bool WaitFor(const std::function<bool()>& ready, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (ready()) return true;
      std::this_thread::sleep_for(20ms);
    }
    return ready();
  }
  /// Gateways "a" (active) and "b" (its standby; an older gateway says "ready" where this one says
  /// "standby": the tests' checks tell), without state directories.
  void StartActiveAndStandby(Process*& a, Process*& b) {
    a = &StartGateway("a", "");
    ASSERT_TRUE(a->WaitForLog("gateway ready", 10s)) << a->Log();
    b = &StartGateway("b", "");
    ASSERT_TRUE(WaitFor([&] { return b->Log().find("gateway standby") != std::string::npos ||
                                     b->Log().find("gateway ready") != std::string::npos; }, 10s)) << b->Log();
  }
  /// Waits for the first best plan of any request (the client's).
  static bool WaitFirstBest(AnswerLog& answers) {
    return WaitFor([&] {
      std::lock_guard<std::mutex> lock(answers.m);
      return !answers.best.empty();
    }, 30s);
  }
  bool RequestFileExists(const std::string& state) const {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_ / state, ec))
      if (e.path().extension() == ".request") return true;
    return false;
  }
  /// The client's exit code, and its plan read back (it re-checked the plan against its problem).
  void ExpectClientAnswered() {
    ASSERT_TRUE(client_);
    EXPECT_EQ(client_->Wait(), 0) << client_->Log();
    EXPECT_NO_THROW((void)cito::ReadPlanFile(dir_ / "plan.json")) << client_->Log();
  }

  /// The test's observer participant, recording every answer on the domain from now on.
  AnswerLog& Watch() {
    observer_ = std::make_unique<services::Participant>(Observer());
    observe_ = std::make_unique<Observe>(*observer_, answers_);
    return answers_;
  }

  std::map<std::string, std::unique_ptr<Process>> gateways_;
  std::map<std::string, std::unique_ptr<Process>> planners_;
  std::unique_ptr<Process> client_;
  int starts_ = 0;
  std::unique_ptr<services::Participant> observer_;
  AnswerLog answers_;
  std::unique_ptr<Observe> observe_;
};

}  // namespace

// Killed after it accepted the request, before any planner existed to take a job: the restarted
// gateway finds the request in its state directory and runs it.
TEST_F(Failover, RequestAcceptedBeforeDispatchIsResumedAfterAKill) {
  domain_ = 151;
  Process& first = StartGateway("gw", "state");
  ASSERT_TRUE(first.WaitForLog("gateway ready", 10s)) << first.Log();
  StartClient(Example("ball_throw.yaml"), {"--strategies", "relax"});
  ASSERT_TRUE(first.WaitForLog("variants", 15s)) << first.Log();
  ASSERT_TRUE(WaitFor([&] { return RequestFileExists("state"); }, 5s)) << first.Log();
  first.Stop(SIGKILL);
  Process& second = StartGateway("gw", "state");
  ASSERT_TRUE(second.WaitForLog("resuming 1 request(s)", 10s)) << second.Log();
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  ASSERT_NO_FATAL_FAILURE(ExpectClientAnswered());
  EXPECT_FALSE(RequestFileExists("state")) << second.Log();  // finished: forgotten on disk
}

// Killed while the request's jobs run on the planners: the restarted gateway resumes it (the
// planners' results of the old gateway's jobs count for the same variants).
TEST_F(Failover, RequestWhoseJobsRunIsAnsweredAfterAKill) {
  domain_ = 152;
  Process& first = StartGateway("gw", "state");
  ASSERT_TRUE(first.WaitForLog("gateway ready", 10s)) << first.Log();
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w2"));
  ASSERT_TRUE(first.WaitForLog("worker w2 joined", 10s)) << first.Log();
  StartClient(Fixture("hopper_hop_euler.yaml"), {"--strategies", "relax", "alm"});
  ASSERT_TRUE(planners_["w1"]->WaitForLog("received", 15s)) << first.Log();
  first.Stop(SIGKILL);
  Process& second = StartGateway("gw", "state");
  ASSERT_TRUE(second.WaitForLog("resuming 1 request(s)", 10s)) << second.Log();
  ASSERT_NO_FATAL_FAILURE(ExpectClientAnswered());
}

// The known defect: a request whose first, non-final best plan was out when the gateway was killed
// was never finished by the restarted gateway (the client had stopped resending and did not believe
// another participant). Now the restarted gateway resumes it from that plan and finishes it.
TEST_F(Failover, RequestWithANonFinalBestPlanIsFinishedAfterAKill) {
  domain_ = 153;
  AnswerLog& answers = Watch();
  Process& first = StartGateway("gw", "state");
  ASSERT_TRUE(first.WaitForLog("gateway ready", 10s)) << first.Log();
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  // Six variants one after the other on one planner: a best plan is out long before the last.
  StartClient(Example("ball_throw.yaml"), {"--strategies", "relax", "--seeds", "6"});
  ASSERT_TRUE(WaitFirstBest(answers)) << first.Log();
  first.Stop(SIGKILL);
  {
    std::lock_guard<std::mutex> lock(answers.m);
    ASSERT_FALSE(answers.best.begin()->second.final_plan()) << "the request ended before the kill";
  }
  Process& second = StartGateway("gw", "state");
  ASSERT_TRUE(second.WaitForLog("resumed from its best plan", 10s)) << second.Log();
  ASSERT_NO_FATAL_FAILURE(ExpectClientAnswered());
  std::lock_guard<std::mutex> lock(answers.m);
  ASSERT_EQ(answers.done.size(), 1u);
  EXPECT_EQ(answers.done.begin()->second.size(), 1u);  // answered once
  EXPECT_GE(answers.best.begin()->second.revision(), 2u);  // its revisions went on
}

// Two gateways on one domain used to answer 4 of 9 requests twice and cancel each other's jobs
// (same job ids). Now the second is a hot standby: every request is answered once, by one gateway,
// and every job is written by one gateway.
TEST_F(Failover, TwoGatewaysAnswerEachRequestOnce) {
  domain_ = 154;
  AnswerLog& answers = Watch();
  Process *pa = nullptr, *pb = nullptr;
  ASSERT_NO_FATAL_FAILURE(StartActiveAndStandby(pa, pb));
  Process &a = *pa, &b = *pb;
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w2"));
  ASSERT_TRUE(a.WaitForLog("worker w2 joined", 10s)) << a.Log();
  auto requests = services::MakeWriter<msg::PlanRequest>(*observer_);
  ASSERT_TRUE(requests->WaitForMatch(10s, 2));
  const int n = 9;
  for (int i = 0; i < n; ++i) {
    msg::PlanRequest r;
    r.request_id("twice-" + std::to_string(i));
    r.schema_version(msg::CURRENT_SCHEMA_VERSION);
    r.problem_yaml(ExampleText("ball_throw.yaml"));
    r.strategies({"relax"});
    ASSERT_TRUE(requests->Write(r));
  }
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> lock(answers.m);
    return static_cast<int>(answers.done.size()) == n;
  }, 60s)) << a.Log();
  std::this_thread::sleep_for(1s);  // a second answer, if any, would come now
  std::lock_guard<std::mutex> lock(answers.m);
  for (const auto& [id, writers] : answers.done) EXPECT_EQ(writers.size(), 1u) << id;
  for (const auto& [id, writers] : answers.final_plans) EXPECT_EQ(writers.size(), 1u) << id;
  for (const auto& [job, writers] : answers.job_writers) EXPECT_EQ(writers.size(), 1u) << job;
  EXPECT_EQ(CountOf(b.Log(), "variants"), 0) << b.Log();
  EXPECT_NE(b.Log().find("gateway standby"), std::string::npos) << b.Log();
}

// kill -9 of the active gateway while a request runs: the standby takes over within 1 s of the
// death, resumes the request from the active one's best plan, and the client accepts the successor
// (its gateway went unheard for the lease, the successor announced itself active).
TEST_F(Failover, StandbyTakesOverWithinASecondAndTheClientFollowsIt) {
  domain_ = 155;
  AnswerLog& answers = Watch();
  Process *pa = nullptr, *pb = nullptr;
  ASSERT_NO_FATAL_FAILURE(StartActiveAndStandby(pa, pb));
  Process &a = *pa, &b = *pb;
  ASSERT_TRUE(b.WaitForLog("gateway standby", 1s)) << b.Log();
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  ASSERT_TRUE(a.WaitForLog("worker w1 joined", 10s)) << a.Log();
  StartClient(Example("ball_throw.yaml"), {"--strategies", "relax", "--seeds", "6"});
  ASSERT_TRUE(WaitFirstBest(answers)) << a.Log();
  const auto killed = std::chrono::steady_clock::now();
  a.Stop(SIGKILL);
  ASSERT_TRUE(b.WaitForLog("took over from", 5s)) << b.Log();
  const double takeover_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  RecordProperty("takeover_ms", static_cast<int>(takeover_s * 1000));
  EXPECT_LT(takeover_s, 1.0) << b.Log();
  ASSERT_NO_FATAL_FAILURE(ExpectClientAnswered());
  EXPECT_NE(client_->Log().find("a successor took over"), std::string::npos) << client_->Log();
  EXPECT_TRUE(b.WaitForLog("resumed from its best plan", 1s)) << b.Log();
  std::lock_guard<std::mutex> lock(answers.m);
  ASSERT_EQ(answers.done.size(), 1u);
  EXPECT_EQ(answers.done.begin()->second.size(), 1u);  // answered once, by the successor
}
