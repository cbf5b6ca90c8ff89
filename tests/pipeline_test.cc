// The pipeline as a user runs it: real footfall-gateway, footfall-planner and
// footfall processes talking over real Fast DDS, each test on its own domain.
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/services/conversions.h"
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

class Pipeline : public ProcessTest {
 protected:
  Pipeline() : ProcessTest("footfall_pipeline_") {
    domain_ = 100 + static_cast<int>(::testing::UnitTest::GetInstance()->random_seed() % 50);
  }
  void TearDown() override {
    planners_.clear();
    gateway_.reset();
    CleanUp();
  }

  void StartGateway(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_GATEWAY, "--domain", Domain(), "--state-dir", (dir_ / "state").string(),
                                  "--heartbeat-timeout", "1.5"};
    args.insert(args.end(), extra.begin(), extra.end());
    gateway_ = std::make_unique<Process>(args, dir_ / ("gateway" + std::to_string(gateway_starts_++) + ".log"));
    ASSERT_TRUE(gateway_->WaitForLog("gateway ready", 10s)) << gateway_->Log();
  }
  void StartPlanner(const std::string& id, const std::string& heartbeat_s = "0.2") {
    planners_[id] = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_PLANNER, "--domain", Domain(), "--id", id, "--heartbeat", heartbeat_s},
        dir_ / (id + ".log"));
    ASSERT_TRUE(planners_[id]->WaitForLog("ready", 10s)) << planners_[id]->Log();
  }
  /// The gateway (with `extra` flags) and planners w1..wN, all joined.
  void StartPipeline(int planners, const std::vector<std::string>& extra = {}) {
    ASSERT_NO_FATAL_FAILURE(StartGateway(extra));
    for (int i = 1; i <= planners; ++i) {
      std::string id = "w";  // (not "w" + ...: GCC 12's false -Wrestrict warning)
      id += std::to_string(i);
      ASSERT_NO_FATAL_FAILURE(StartPlanner(id));
    }
    ASSERT_TRUE(WaitWorkersJoined(planners)) << gateway_->Log();
  }
  /// A participant of this test's domain, for the test's own readers and writers.
  services::ParticipantOptions TestParticipant() const {
    services::ParticipantOptions po;
    po.domain_id = domain_;
    return po;
  }
  bool WaitWorkersJoined(int n) {
    for (int i = 0; i < 100; ++i) {
      const std::string log = gateway_->Log();
      int joined = 0;
      for (size_t p = log.find("joined"); p != std::string::npos; p = log.find("joined", p + 1)) ++joined;
      if (joined >= n) return true;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  /// Runs `footfall plan`; returns its exit code.
  int Plan(const std::string& problem, const fs::path& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem", problem,
                                  "--out", out.string(), "--timeout", "120"};
    args.insert(args.end(), extra.begin(), extra.end());
    Process client(args, out.string() + ".log");
    return client.Wait();
  }

  std::unique_ptr<Process> gateway_;
  std::map<std::string, std::unique_ptr<Process>> planners_;
  int gateway_starts_ = 0;
};

using footfall::testing_support::Example;
using footfall::testing_support::ExampleText;
using footfall::testing_support::Fixture;

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

int CountOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST_F(Pipeline, PortfolioOverTwoPlannersMatchesFootfallSolve) {
  domain_ = 101;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(2));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Example("ball_throw.yaml"), out, {"--strategies", "relax", "alm", "fb"}), 0)
      << std::ifstream(out.string() + ".log").rdbuf();
  const cito::Plan plan = cito::ReadPlanFile(out);
  EXPECT_TRUE(plan.check.valid);
  const std::string log = gateway_->Log();
  EXPECT_EQ(CountOf(log, "-> w1") + CountOf(log, "-> w2"), 3) << log;  // three variants
  EXPECT_GE(CountOf(log, "-> w1"), 1) << log;                          // spread over both planners
  EXPECT_GE(CountOf(log, "-> w2"), 1) << log;
  // The same best variant run alone gives the same cost.
  const fs::path alone = dir_ / "alone.json";
  Process solve({FOOTFALL_SOLVE, "--problem", Example("ball_throw.yaml"), "--strategy", plan.strategy, "--out",
                 alone.string(), "--quiet"},
                dir_ / "solve.log");
  ASSERT_EQ(solve.Wait(), 0) << solve.Log();
  EXPECT_NEAR(cito::ReadPlanFile(alone).cost, plan.cost, 1e-9 * std::max(1.0, std::abs(plan.cost)));
}

TEST_F(Pipeline, KilledPlannerJobRerunsElsewhere) {
  domain_ = 102;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(2));
  const fs::path out = dir_ / "plan.json";
  // fb (about 1.8 s here) and alm (0.55 s): both still running 300 ms in; relax (0.25 s) might not be.
  std::thread client([&] { EXPECT_EQ(Plan(Fixture("hopper_hop_euler.yaml"), out, {"--strategies", "fb", "alm"}), 0); });
  // Kill whichever planner got a job first, mid-solve.
  ASSERT_TRUE(gateway_->WaitForLog("-> w", 20s)) << gateway_->Log();
  std::this_thread::sleep_for(300ms);
  const std::string victim = gateway_->Log().find("-> w1") != std::string::npos ? "w1" : "w2";
  planners_[victim]->Stop(SIGKILL);
  client.join();
  EXPECT_TRUE(gateway_->WaitForLog("requeued", 1s)) << gateway_->Log();
  EXPECT_TRUE(cito::ReadPlanFile(out).check.valid);
}

// A per-request deadline: the best plan so far is final at the deadline, and the variant still
// running is cancelled on its planner. On the hop (main 3349e89, with the collision rows),
// footfall-solve alone takes 0.41-0.51 s for relax (cost 6.88) and 5.5-5.7 s for fb (cost 3.62,
// better); in the pipeline, with fb solving on the other core, relax's result came 0.74 s or
// more after the request (2 of 3 runs missed the former 0.9 s deadline, before any referee run).
// The gateway's referee run on relax's plan then took 190 ms (2 cores, 3 busy threads); a
// deadline that passes during it waits for it. The 2 s deadline leaves relax twice that time
// while fb would have to be 2.7 times faster to finish first.
TEST_F(Pipeline, DeadlinePublishesTheBestSoFarAndCancelsTheRest) {
  domain_ = 113;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(2));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Fixture("hopper_hop_euler.yaml"), out, {"--strategies", "relax", "fb", "--deadline", "2s"}), 0)
      << gateway_->Log();
  const cito::Plan plan = cito::ReadPlanFile(out);
  EXPECT_TRUE(plan.check.valid);
  EXPECT_EQ(plan.strategy, "relax") << "the fb variant should still have been running at the deadline\n"
                                    << gateway_->Log();
  EXPECT_TRUE(gateway_->WaitForLog("deadline: best so far published", 5s)) << gateway_->Log();
  // By either planner: both logs are watched at once (the test runs alone, so keep it short).
  auto cancelled = [&] {
    return std::any_of(planners_.begin(), planners_.end(), [](const auto& planner) {
      return planner.second->Log().find("cancelling job") != std::string::npos;
    });
  };
  for (const auto until = std::chrono::steady_clock::now() + 5s; !cancelled() && std::chrono::steady_clock::now() < until;)
    std::this_thread::sleep_for(50ms);
  EXPECT_TRUE(cancelled()) << "no planner cancelled the fb job";
}

TEST_F(Pipeline, LateConsumerGetsBestPlanAfterGatewayRestart) {
  domain_ = 103;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Example("ball_throw.yaml"), out, {"--strategies", "relax"}), 0);
  const double cost = cito::ReadPlanFile(out).cost;
  const nlohmann::json verdict = nlohmann::json::parse(std::ifstream(out))["referee"];
  ASSERT_EQ(gateway_->Stop(SIGTERM), 0);
  StartGateway();
  ASSERT_TRUE(gateway_->WaitForLog("republished 1", 5s)) << gateway_->Log();
  {
    // The republished best plan carries the referee's verdict it was published with.
    services::Participant participant(TestParticipant());
    std::mutex m;
    std::condition_variable cv;
    std::optional<msg::BestPlan> best;
    auto reader = services::MakeReader<msg::BestPlan>(participant, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
                                                        std::lock_guard<std::mutex> lock(m);
                                                        best = b;
                                                        cv.notify_all();
                                                      }});
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 15s, [&] { return best.has_value(); }));
    const std::string word = best->referee().verdict() == msg::REFEREE_PASS   ? "pass"
                             : best->referee().verdict() == msg::REFEREE_FAIL ? "fail"
                                                                               : "not_run";
    EXPECT_EQ(word, verdict["verdict"].get<std::string>());
    EXPECT_NE(word, "not_run") << best->referee().reason().to_string();
    EXPECT_EQ(best->referee().reason().to_string(), verdict["reason"].get<std::string>());
    EXPECT_DOUBLE_EQ(best->referee().max_defect_m(), verdict["max_defect_m"].get<double>());
  }
  // A consumer that joins only now still receives the last best plan (TRANSIENT_LOCAL).
  const fs::path csv = dir_ / "reference.csv";
  Process follow({FOOTFALL_FOLLOW, "--domain", Domain(), "--once", "--no-pace", "--wait", "15", "--csv", csv.string()},
                 dir_ / "follow.log");
  ASSERT_EQ(follow.Wait(), 0) << follow.Log();
  std::ifstream in(csv);
  std::string header, columns;
  std::getline(in, header);
  std::getline(in, columns);
  EXPECT_NE(header.find(std::to_string(cost).substr(0, 5)), std::string::npos) << header;
  EXPECT_EQ(columns.rfind("t,q0,q1,v0,v1", 0), 0u) << columns;
  int rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  EXPECT_EQ(rows, 1.2 * 500 + 1);  // 1.2 s horizon at 500 Hz
}

TEST_F(Pipeline, MalformedRequestsGetErrorsAndTheGatewayKeepsServing) {
  domain_ = 104;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1));
  services::Participant participant(TestParticipant());
  std::mutex m;
  std::map<std::string, msg::ErrorReport> errors;
  std::set<std::string> done;
  auto error_reader = services::MakeReader<msg::ErrorReport>(
      participant, {.on_sample = [&](const msg::ErrorReport& e, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        errors[e.request_id()] = e;
      }});
  auto done_reader = services::MakeReader<msg::RequestDone>(
      participant, {.on_sample = [&](const msg::RequestDone& d, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        done.insert(d.request_id());
      }});
  auto writer = services::MakeWriter<msg::PlanRequest>(participant);
  ASSERT_TRUE(writer->WaitForMatch(10s));
  ASSERT_TRUE(error_reader->WaitForMatch(10s));
  auto request = [](const std::string& id, const std::string& yaml) {
    msg::PlanRequest r;
    r.request_id(id);
    r.schema_version(msg::CURRENT_SCHEMA_VERSION);
    r.problem_yaml(yaml);
    r.strategies({"relax"});
    return r;
  };
  const std::string good = ExampleText("ball_throw.yaml");
  // The error topic is volatile: an error reaches only readers the gateway's writer has matched,
  // which can be later than our reader matched the writer. Like the real client, resend a
  // probe (a rejected request's duplicate is answered again) until its error arrives.
  for (int i = 0;; ++i) {
    ASSERT_LT(i, 100) << "no error report for the probe";
    ASSERT_TRUE(writer->Write(request("probe", "model: [unclosed")));
    std::this_thread::sleep_for(100ms);
    std::lock_guard<std::mutex> lock(m);
    if (errors.count("probe")) break;
  }
  ASSERT_TRUE(writer->Write(request("bad-yaml", "model: [unclosed")));
  ASSERT_TRUE(writer->Write(request("bad-steps", "model: bouncing_ball\nhorizon: {steps: -3, dt: 0.1}\ninitial: {q: [0, 1]}\n")));
  auto bad_strategy = request("bad-strategy", good);
  bad_strategy.strategies({"relax", "magic"});
  ASSERT_TRUE(writer->Write(bad_strategy));
  auto bad_version = request("bad-version", good);
  bad_version.schema_version(99);
  ASSERT_TRUE(writer->Write(bad_version));
  ASSERT_TRUE(writer->Write(request("good", good)));
  for (int i = 0; i < 300; ++i) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (done.count("good") && errors.size() >= 5) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(errors["bad-steps"].field(), "problem_yaml: horizon.steps");
  EXPECT_EQ(errors["bad-yaml"].field(), "problem_yaml");
  EXPECT_NE(errors["bad-yaml"].message().find("line"), std::string::npos) << errors["bad-yaml"].message();
  EXPECT_EQ(errors["bad-strategy"].field(), "strategies[1]");
  EXPECT_EQ(errors["bad-version"].field(), "schema_version");
  EXPECT_EQ(errors.count("good"), 0u);
  EXPECT_TRUE(done.count("good")) << "the gateway stopped serving after malformed requests";
}

TEST_F(Pipeline, BurstOfFiftyRequestsEachAnsweredOnce) {
  domain_ = 105;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(2));
  services::Participant participant(TestParticipant());
  std::mutex m;
  std::map<std::string, int> done_count, final_count;
  auto done_reader = services::MakeReader<msg::RequestDone>(
      participant, {.on_sample = [&](const msg::RequestDone& d, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        ++done_count[d.request_id()];
      }});
  auto best_reader = services::MakeReader<msg::BestPlan>(
      participant, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        if (b.final_plan()) ++final_count[b.request_id()];
      }});
  auto writer = services::MakeWriter<msg::PlanRequest>(participant);
  ASSERT_TRUE(writer->WaitForMatch(10s));
  ASSERT_TRUE(done_reader->WaitForMatch(10s));
  // The thrown ball of the examples (about 0.3 s per solve).
  const std::string yaml = ExampleText("ball_throw.yaml");
  const int n = 50;
  for (int i = 0; i < n; ++i) {
    msg::PlanRequest r;
    r.request_id("burst-" + std::to_string(i));
    r.schema_version(msg::CURRENT_SCHEMA_VERSION);
    r.problem_yaml(yaml);
    r.strategies({"relax"});
    ASSERT_TRUE(writer->Write(r));
  }
  for (int i = 0; i < 1200; ++i) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (static_cast<int>(done_count.size()) == n) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(500ms);  // duplicates, if any, would arrive now
  std::lock_guard<std::mutex> lock(m);
  ASSERT_EQ(static_cast<int>(done_count.size()), n) << gateway_->Log().substr(0, 4000);
  for (const auto& [id, count] : done_count) EXPECT_EQ(count, 1) << id;
  int with_plan = 0;
  for (const auto& [id, count] : final_count) {
    EXPECT_EQ(count, 1) << id;
    ++with_plan;
  }
  EXPECT_EQ(with_plan, n);
}

namespace {

msg::PlanRequest BallRequest(const std::string& id) {
  msg::PlanRequest r;
  r.request_id(id);
  r.schema_version(msg::CURRENT_SCHEMA_VERSION);
  r.problem_yaml(ExampleText("ball_throw.yaml"));
  r.strategies({"relax"});
  return r;
}

}  // namespace

// Leftover (a): a finished request's state is dropped after the grace period, its job and best-plan
// instances are unregistered (a consumer that joins later gets none of them), and a duplicate of it
// is still ignored.
TEST_F(Pipeline, FinishedRequestIsForgottenAndItsInstancesReleased) {
  domain_ = 110;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1, {"--forget-after", "1"}));
  services::Participant participant(TestParticipant());
  std::mutex m;
  std::condition_variable cv;
  std::set<std::string> done;
  auto done_reader = services::MakeReader<msg::RequestDone>(
      participant, {.on_sample = [&](const msg::RequestDone& d, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        done.insert(d.request_id());
        cv.notify_all();
      }});
  auto writer = services::MakeWriter<msg::PlanRequest>(participant);
  ASSERT_TRUE(writer->WaitForMatch(10s));
  ASSERT_TRUE(done_reader->WaitForMatch(10s));
  const msg::PlanRequest first = BallRequest("forget-a");
  ASSERT_TRUE(writer->Write(first));
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 60s, [&] { return done.count("forget-a") > 0; })) << gateway_->Log();
  }
  ASSERT_TRUE(gateway_->WaitForLog("request forget-a forgotten", 20s)) << gateway_->Log();

  // A consumer joining now: transient-local job and best-plan history must not hold forget-a any more.
  services::Participant late_participant(TestParticipant());
  std::vector<std::string> jobs, bests;
  auto job_reader = services::MakeReader<msg::Job>(late_participant, {.on_sample = [&](const msg::Job& j, const auto&) {
                                                     std::lock_guard<std::mutex> lock(m);
                                                     jobs.push_back(j.job_id());
                                                     cv.notify_all();
                                                   }});
  auto best_reader = services::MakeReader<msg::BestPlan>(
      late_participant, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        bests.push_back(b.request_id());
        cv.notify_all();
      }});
  ASSERT_TRUE(job_reader->WaitForMatch(10s));
  ASSERT_TRUE(best_reader->WaitForMatch(10s));
  // The duplicate first (ignored), then a new request: its best plan reaches the late reader after
  // whatever history it was sent on matching. (Its job need not: the reader's WaitForMatch does not
  // say the gateway's writer has matched it too, and a ball solve now takes 70 ms, after which the
  // job's instance is released; with the writer matched late, the reader gets only that release.)
  ASSERT_TRUE(writer->Write(first));
  ASSERT_TRUE(writer->Write(BallRequest("forget-b")));
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 60s, [&] {
      return done.count("forget-b") > 0 && std::count(bests.begin(), bests.end(), "forget-b") > 0;
    })) << "done " << done.count("forget-b") << ", best plans " << std::count(bests.begin(), bests.end(), "forget-b")
        << "\n"
        << gateway_->Log();
  }
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), "forget-a/0"), 0) << "the finished job is still in the writer's history";
  EXPECT_EQ(std::count(bests.begin(), bests.end(), "forget-a"), 0) << "the forgotten best plan is still published";
  const std::string log = gateway_->Log();
  EXPECT_EQ(CountOf(log, "job forget-a/0 ->"), 1) << "the duplicate of a forgotten request ran again\n" << log;
  EXPECT_EQ(CountOf(log, "job forget-b/0 ->"), 1) << log;
}

// Leftover (b): a job whose worker never shows it started (here a fake worker that heartbeats but
// has no job reader) is requeued after --start-timeout, on another worker.
TEST_F(Pipeline, UnconfirmedJobIsRequeuedOnAnotherWorker) {
  domain_ = 111;
  StartGateway({"--start-timeout", "1"});
  services::Participant participant(TestParticipant());
  auto status_writer = services::MakeWriter<msg::WorkerStatus>(participant);
  std::atomic<bool> stop{false};
  std::thread ghost([&] {
    for (unsigned long long seq = 1; !stop; ++seq) {
      msg::WorkerStatus s;
      s.worker_id("ghost");
      s.schema_version(msg::CURRENT_SCHEMA_VERSION);
      s.state(msg::WORKER_IDLE);
      s.capacity(1);
      s.heartbeat_seq(seq);
      (void)status_writer->Write(s);
      std::this_thread::sleep_for(200ms);
    }
  });
  ASSERT_TRUE(gateway_->WaitForLog("worker ghost joined", 10s)) << gateway_->Log();
  const fs::path out = dir_ / "plan.json";
  int code = -1;
  std::thread client([&] { code = Plan(Example("ball_throw.yaml"), out, {"--strategies", "relax"}); });
  const bool assigned_to_ghost = gateway_->WaitForLog("-> ghost", 20s);
  StartPlanner("w1");
  client.join();
  stop = true;
  ghost.join();
  ASSERT_TRUE(assigned_to_ghost) << gateway_->Log();
  ASSERT_EQ(code, 0) << gateway_->Log();
  EXPECT_TRUE(cito::ReadPlanFile(out).check.valid);
  const std::string log = gateway_->Log();
  EXPECT_GE(CountOf(log, "not confirmed by ghost"), 1) << log;
  EXPECT_GE(CountOf(log, "-> w1 (attempt"), 1) << log;
  EXPECT_EQ(CountOf(log, "not confirmed by w1"), 0) << "a real worker's start was not seen\n" << log;
}

// The start confirmation (docs/topics.md): a worker shows a job that still runs 50 ms after it
// started, not only on its next heartbeat. With heartbeats 1 s apart and a 0.3 s --start-timeout,
// only that status can confirm the job in time (a heartbeat would do it in 3 of 10 starts): the
// Fischer-Burmeister hop (about 1.5 s here) must not be requeued.
TEST_F(Pipeline, LongJobIsConfirmedBeforeTheStartTimeoutBetweenHeartbeats) {
  domain_ = 114;
  StartGateway({"--start-timeout", "0.3"});
  StartPlanner("w1", "1");
  ASSERT_TRUE(gateway_->WaitForLog("worker w1 joined", 10s)) << gateway_->Log();
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Fixture("hopper_hop_euler.yaml"), out, {"--strategies", "fb"}), 0) << gateway_->Log();
  EXPECT_TRUE(cito::ReadPlanFile(out).check.valid);
  const std::string log = gateway_->Log();
  EXPECT_EQ(CountOf(log, "not confirmed by w1"), 0) << "the long job's start was not confirmed in time\n" << log;
  EXPECT_EQ(CountOf(log, "(attempt 1"), 0) << log;
}

// The referee in the pipeline (docs/referee.md, docs/topics.md "best_plan"): the gateway replays
// every valid result in MuJoCo against the request's own problem, and the best plan carries the
// verdict into the plan file the client writes. The verdict must be footfall-verify's own on that
// file (same defaults), so the test holds whether the plan passes or, as every Euler plan does
// today, fails; a failing best plan must still come back, flagged.
TEST_F(Pipeline, BestPlanCarriesTheRefereeVerdictOfFootfallVerify) {
  domain_ = 115;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Fixture("hopper_hop_euler.yaml"), out, {"--strategies", "relax"}), 0) << gateway_->Log();
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(out));
  ASSERT_TRUE(plan.contains("referee")) << plan.dump().substr(0, 2000);
  const nlohmann::json& referee = plan["referee"];
  const std::string verdict = referee.at("verdict").get<std::string>();
  ASSERT_TRUE(verdict == "pass" || verdict == "fail") << referee.dump();
  EXPECT_TRUE(cito::ReadPlanFile(out).check.valid);  // the core still reads the file

  // The independent tool on the very file the client wrote.
  const fs::path report_path = dir_ / "report.json";
  Process verify({FOOTFALL_VERIFY, "--problem", Fixture("hopper_hop_euler.yaml"), "--plan", out.string(), "--json",
                  report_path.string()},
                 dir_ / "verify.log");
  const int verify_code = verify.Wait();
  ASSERT_TRUE(verify_code == 0 || verify_code == 1) << verify.Log();
  EXPECT_EQ(verdict, verify_code == 0 ? "pass" : "fail") << verify.Log();
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(report_path));
  EXPECT_NEAR(referee.at("max_defect_m").get<double>(), report["defect"]["max_position"].get<double>(), 1e-12);
  EXPECT_NEAR(referee.at("max_base_error_m").get<double>(), report["tracking"]["max_base_error"].get<double>(), 1e-12);
  EXPECT_EQ(referee.at("task_success").get<bool>(), report["task"]["success"].get<bool>());
  EXPECT_GT(referee.at("time_s").get<double>(), 0.0);
  const std::string reason = referee.at("reason").get<std::string>();
  EXPECT_LE(reason.size(), 255u);
  const std::string log = gateway_->Log();
  EXPECT_NE(log.find("referee " + verdict + " in "), std::string::npos) << log;
  const std::string client_log = ReadTextFile(out.string() + ".log");
  EXPECT_NE(client_log.find("referee " + verdict), std::string::npos) << client_log;
  if (verdict == "fail") {
    // Nothing passed, yet the best failing plan came back, with its reason and the note.
    ASSERT_FALSE(report["reasons"].empty());
    std::string lead = "task: ";  // tracking and defect reasons lead, the task's checks follow
    for (const auto& why : report["reasons"])
      if (why.get<std::string>().rfind("task: ", 0) != 0) {
        lead = why.get<std::string>().substr(0, 20);
        break;
      }
    EXPECT_EQ(reason.rfind(lead, 0), 0u) << "expected the reason to lead with '" << lead << "': " << reason;
    EXPECT_NE(referee.value("note", "").find("no plan of this request passed"), std::string::npos) << referee.dump();
    EXPECT_NE(log.find("no plan passed the referee"), std::string::npos) << log;
    EXPECT_NE(client_log.find("no plan passed the referee"), std::string::npos) << client_log;
  } else {
    EXPECT_TRUE(reason.empty()) << reason;
    EXPECT_EQ(log.find("no plan passed the referee"), std::string::npos) << log;
  }
}

// A legged robot through the pipeline (issue 14): the biped's step (7 coordinates, 2 feet, no
// schedule) crosses the topics, comes back valid, and the referee passes it there as it does
// alone (PlanarBiped.OneStepIsValidAndMujocoExecutesIt).
TEST_F(Pipeline, BipedStepComesBackValidAndPassesTheReferee) {
  domain_ = 108;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Fixture("biped_step.yaml"), out, {"--strategies", "relax"}), 0) << gateway_->Log();
  const cito::Plan plan = cito::ReadPlanFile(out);
  EXPECT_EQ(plan.model, "planar_biped");
  EXPECT_TRUE(plan.check.valid);
  ASSERT_EQ(plan.trajectory.size(), 41u);
  EXPECT_EQ(plan.trajectory[0].q.size(), 7);
  EXPECT_EQ(plan.trajectory[0].lambda_n.size(), 2);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out));
  EXPECT_EQ(j["referee"]["verdict"], "pass") << j["referee"].dump();
}

// The quadruped through the pipeline (issue 14): TOWR's flat task (examples/quadruped_trot.yaml,
// no gait given) crosses the topics as any problem; the gateway re-checks the plan with the
// quadruped's own check and task, the referee replays it on the MuJoCo counterpart, and the best
// plan comes back valid, with a discovered gait and the verdict pass. With --weigh-gaits the
// discovered gait seeds one phase-based refinement (59.9), warm-started from the plan.
TEST_F(Pipeline, QuadrupedTrotComesBackValidAndPassesTheReferee) {
  domain_ = 119;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1, {"--weigh-gaits", "on"}));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Example("quadruped_trot.yaml"), out, {"--strategies", "alm"}), 0) << gateway_->Log();
  cito::Plan plan = cito::ReadPlanFile(out);
  EXPECT_EQ(plan.model, "quadruped");
  EXPECT_TRUE(plan.check.valid);
  ASSERT_EQ(plan.trajectory.size(), 49u);
  EXPECT_EQ(plan.trajectory[0].q.size(), 18);
  EXPECT_EQ(plan.trajectory[0].contact_impulse[0].size(), 3);
  const cito::ProblemDefinition problem = cito::LoadProblemFile(Example("quadruped_trot.yaml"));
  EXPECT_TRUE(cito::CheckTaskOf(problem, plan).ok());
  EXPECT_FALSE(cito::RecomputeDerivedFields(problem, plan)) << "the fields it carries follow from its impulses";
  // Discovered: some foot is off the ground for a while.
  int swing_steps = 0;
  for (size_t k = 0; k + 1 < plan.trajectory.size(); ++k)
    for (int i = 0; i < 4; ++i) swing_steps += plan.trajectory[k].lambda_n[i] < 1e-6;
  EXPECT_GT(swing_steps, 20);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out));
  EXPECT_EQ(j["referee"]["verdict"], "pass") << j["referee"].dump();
  const std::string log = gateway_->Log();
  EXPECT_EQ(CountOf(log, "-> w1 (attempt 0, warm, phase-based refinement of"), 1) << log;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("job \\S+/1 from w1: (\\S+) cost \\S+ \\((valid|not valid)")))
      << log;
  EXPECT_EQ(m[2], "valid") << log;
}

// --weigh-gaits on (59.9): the first valid discovered gait of a request without one comes back
// as one more job, phase-based (its contact timeline as contact.phases) and warm-started from the
// plan; the request ends after it, and its plan is judged as any other.
TEST_F(Pipeline, DiscoveredGaitIsRefinedPhaseBased) {
  domain_ = 107;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1, {"--weigh-gaits", "on"}));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Fixture("hopper_short_hop.yaml"), out, {"--strategies", "relax"}), 0) << gateway_->Log();
  const std::string log = gateway_->Log();
  EXPECT_EQ(CountOf(log, "refines the gait of job"), 1) << log;
  EXPECT_EQ(CountOf(log, "-> w1"), 2) << log;  // the variant and its refinement
  EXPECT_EQ(CountOf(log, "-> w1 (attempt 0, warm, phase-based refinement of"), 1) << log;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("job \\S+/1 from w1: (\\S+) cost \\S+ \\((valid|not valid)")))
      << log;
  EXPECT_EQ(m[2], "valid") << log;
  const cito::Plan plan = cito::ReadPlanFile(out);
  EXPECT_TRUE(plan.check.valid);
}

// A request that gives a gait also gets one contact-implicit variant, the gait dropped, so the
// best plan is chosen between the given and a discovered gait; a given gait is not refined.
TEST_F(Pipeline, GivenGaitIsWeighedAgainstADiscoveredOne) {
  domain_ = 109;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1, {"--weigh-gaits", "on"}));
  const fs::path problem = dir_ / "short_hop_phases.yaml";
  std::ofstream(problem) << cito::WithContactPhases(ReadTextFile(Fixture("hopper_short_hop.yaml")), {{0.3, 0.2, 0.3}});
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(problem.string(), out, {"--strategies", "relax"}), 0) << gateway_->Log();
  const std::string log = gateway_->Log();
  EXPECT_EQ(CountOf(log, "-> w1"), 2) << log;
  EXPECT_EQ(CountOf(log, "-> w1 (attempt 0, cold, the request's gait dropped: discovered)"), 1) << log;
  EXPECT_EQ(CountOf(log, "refines the gait of job"), 0) << log;
  EXPECT_TRUE(cito::ReadPlanFile(out).check.valid);
}

// --verify off: no MuJoCo run, the verdict is "not_run" and says why, and no best plan is
// flagged for failing.
TEST_F(Pipeline, VerifyOffGivesNotRun) {
  domain_ = 116;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1, {"--verify", "off"}));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Example("ball_throw.yaml"), out, {"--strategies", "relax"}), 0) << gateway_->Log();
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(out));
  ASSERT_TRUE(plan.contains("referee"));
  EXPECT_EQ(plan["referee"]["verdict"], "not_run") << plan["referee"].dump();
  EXPECT_NE(plan["referee"]["reason"].get<std::string>().find("--verify off"), std::string::npos);
  EXPECT_FALSE(plan["referee"].contains("note"));
  const std::string log = gateway_->Log();
  EXPECT_EQ(log.find("referee fail"), std::string::npos) << log;
  EXPECT_EQ(log.find("referee pass"), std::string::npos) << log;
  EXPECT_EQ(log.find("no plan passed the referee"), std::string::npos) << log;
  EXPECT_NE(ReadTextFile(out.string() + ".log").find("referee not_run"), std::string::npos);
}

// A deadline that passes while a valid result is being refereed waits for that run: the plan that
// came in before the deadline is published (with its verdict), not lost to its own verification.
// --referee-max-timestep 1e-6 makes the ball's replay 250 times longer than at the default
// 0.25 ms (about 2 s here; the variational throw passes with one tracking run, 0.93 s at 2e-6)
// while the ball solves in 0.05-0.3 s: the 1 s deadline falls inside the replay.
TEST_F(Pipeline, DeadlineDuringARefereeRunWaitsForIt) {
  domain_ = 118;
  ASSERT_NO_FATAL_FAILURE(StartPipeline(1, {"--referee-max-timestep", "1e-6"}));
  const fs::path out = dir_ / "plan.json";
  ASSERT_EQ(Plan(Example("ball_throw.yaml"), out, {"--strategies", "relax", "--deadline", "1s"}), 0)
      << gateway_->Log();
  const std::string log = gateway_->Log();
  ASSERT_NE(log.find("deadline; waiting for 1 referee run(s)"), std::string::npos) << log;
  EXPECT_NE(log.find("deadline: best so far published"), std::string::npos) << log;
  const nlohmann::json plan = nlohmann::json::parse(std::ifstream(out));
  EXPECT_NE(plan["referee"]["verdict"], "not_run") << plan["referee"].dump();
  EXPECT_GT(plan["referee"]["time_s"].get<double>(), 0.5) << plan["referee"].dump();
}

// The MuJoCo referee used to run on the Fast DDS receive thread: a replay with the LQR fallbacks
// (1-3 s for a failing hopper plan) held back every worker status behind it, so that live planners
// looked dead (heartbeat timeout) and rejoined. On its own thread, statuses go on arriving.
TEST_F(Pipeline, LivePlannersStayJoinedWhileTheRefereeRunsLong) {
  domain_ = 106;
  gateway_ = std::make_unique<Process>(
      std::vector<std::string>{FOOTFALL_GATEWAY, "--domain", Domain(), "--heartbeat-timeout", "0.6",
                               "--referee-controller", "auto"},
      dir_ / "gateway.log");
  ASSERT_TRUE(gateway_->WaitForLog("gateway ready", 10s)) << gateway_->Log();
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1", "0.1"));
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w2", "0.1"));
  ASSERT_TRUE(WaitWorkersJoined(2)) << gateway_->Log();
  ASSERT_EQ(Plan(Fixture("hopper_hop_euler.yaml"), dir_ / "plan.json", {"--strategies", "relax", "alm"}), 0)
      << ReadTextFile((dir_ / "plan.json").string() + ".log");
  const std::string log = gateway_->Log();
  // The test means something only if a replay outlasted the heartbeat timeout.
  double longest_ms = 0;
  for (size_t p = log.find("referee fail in "); p != std::string::npos; p = log.find("referee fail in ", p + 1))
    longest_ms = std::max(longest_ms, std::stod(log.substr(p + 16)));
  RecordProperty("longest_referee_ms", static_cast<int>(longest_ms));
  EXPECT_GT(longest_ms, 600) << log;
  EXPECT_EQ(CountOf(log, "worker w1 joined"), 1) << log;
  EXPECT_EQ(CountOf(log, "worker w2 joined"), 1) << log;
  EXPECT_EQ(CountOf(log, "requeued"), 0) << log;
}
