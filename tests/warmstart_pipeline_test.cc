// The three processes of the design card together: footfall-warmstart, footfall-gateway and
// footfall-planner over real Fast DDS (each test on its own domain). A request draws a warm start
// from the library, the library grows from the result, and a bad library file or a dead
// warm-start service never stops the pipeline.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "footfall/cito/plan/plan.h"
#include "footfall/services/topics.h"
#include "footfall/warmstart/trajectory_library.h"
#include "process.h"
#include "process_test_fixture.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace std::chrono_literals;
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;

namespace {

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A ball problem like examples/ball_throw.yaml with another goal.
fs::path BallWithGoal(const fs::path& dir, double x) {
  std::string text = ReadText(std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml");
  const std::string from = "q: [2.0, null]";
  text.replace(text.find(from), from.size(), "q: [" + std::to_string(x) + ", null]");
  const fs::path p = dir / ("ball_" + std::to_string(x) + ".yaml");
  std::ofstream(p) << text;
  return p;
}

struct JobLine {
  std::string job;
  int iterations;
  bool warm;
};

/// The gateway's result lines for one request: "job R/i from W: solved cost C (valid, N iterations, warm ...)".
std::vector<JobLine> Results(const std::string& log, const std::string& request_prefix) {
  std::vector<JobLine> out;
  const std::regex re("job (\\S+) from \\S+: \\S+ cost \\S+ \\(valid, (\\d+) iterations, (warm|cold)");
  for (std::sregex_iterator it(log.begin(), log.end(), re), end; it != end; ++it)
    if ((*it)[1].str().rfind(request_prefix, 0) == 0)
      out.push_back({(*it)[1].str(), std::stoi((*it)[2].str()), (*it)[3].str() == "warm"});
  return out;
}

class WarmStartPipeline : public ProcessTest {
 protected:
  WarmStartPipeline() : ProcessTest("footfall_warmstart_pipeline_") {}
  void SetUp() override {
    ProcessTest::SetUp();
    library_ = dir_ / "library.ffl";
  }
  void TearDown() override {
    client_.reset();
    planner_.reset();
    gateway_.reset();
    warmstart_.reset();
    CleanUp();
  }
  void StartWarmStart(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_WARMSTART, "--domain", Domain(), "--library", library_.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    warmstart_ = std::make_unique<Process>(args, dir_ / ("warmstart" + std::to_string(warmstart_starts_++) + ".log"));
    ASSERT_TRUE(warmstart_->WaitForLog("ready", 10s)) << warmstart_->Log();
  }
  void StartGatewayAndPlanner() {
    gateway_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_GATEWAY, "--domain", Domain(), "--heartbeat-timeout", "1.5"},
        dir_ / "gateway.log");
    ASSERT_TRUE(gateway_->WaitForLog("gateway ready", 10s)) << gateway_->Log();
    planner_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_PLANNER, "--domain", Domain(), "--id", "w1", "--heartbeat", "0.2"},
        dir_ / "w1.log");
    ASSERT_TRUE(gateway_->WaitForLog("worker w1 joined", 10s)) << gateway_->Log();
  }
  int Plan(const fs::path& problem, const std::string& name) {
    Process client({FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem", problem.string(), "--out",
                    (dir_ / (name + ".json")).string(), "--timeout", "120", "--strategies", "relax"},
                   dir_ / (name + ".log"));
    return client.Wait();
  }

  fs::path library_;
  std::unique_ptr<Process> warmstart_, gateway_, planner_, client_;
  int warmstart_starts_ = 0;
};

}  // namespace

// These tests need a library that grows from the pipeline's plans. No plan passes the MuJoCo
// referee today (semi-implicit Euler at dt 0.05, docs/referee.md), so with the default
// --library-requires-referee on nothing would be added: they turn it off, and
// LibraryRequiresTheRefereeByDefault tests the default.
const std::vector<std::string> kGrowWithoutReferee{"--library-requires-referee", "off"};

TEST_F(WarmStartPipeline, SecondSimilarRequestIsWarmStartedAndTheLibraryGrows) {
  domain_ = 131;
  StartWarmStart(kGrowWithoutReferee);
  StartGatewayAndPlanner();
  // First request: the library is empty, so it solves cold; its best plan joins the library.
  ASSERT_EQ(Plan(BallWithGoal(dir_, 2.0), "first"), 0) << ReadText(dir_ / "first.log") << gateway_->Log();
  ASSERT_TRUE(warmstart_->WaitForLog("library saved: 1 entries", 10s)) << warmstart_->Log();
  EXPECT_NE(warmstart_->Log().find("the library is empty"), std::string::npos) << warmstart_->Log();
  // Second, similar request: a warm candidate from the first one joins the portfolio.
  ASSERT_EQ(Plan(BallWithGoal(dir_, 2.2), "second"), 0) << ReadText(dir_ / "second.log");
  const std::string log = gateway_->Log();
  const std::string second_id = [&] {
    std::smatch m;
    std::regex re("request (\\S+) \\(\\S*ball_2\\.2\\S*\\): \\d+ variants");
    return std::regex_search(log, m, re) ? m[1].str() : std::string("?");
  }();
  const auto results = Results(log, second_id + "/");
  ASSERT_EQ(results.size(), 2u) << log;  // one warm, one cold
  const JobLine& warm = results[0].warm ? results[0] : results[1];
  const JobLine& cold = results[0].warm ? results[1] : results[0];
  ASSERT_TRUE(warm.warm && !cold.warm) << log;
  EXPECT_LT(warm.iterations, cold.iterations) << log;
  ASSERT_TRUE(warmstart_->WaitForLog("library saved: 2 entries", 10s)) << warmstart_->Log();
  // The file is a valid library with both plans; a restarted service reloads it.
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(library_.string()).size(), 2u);
  ASSERT_EQ(warmstart_->Stop(SIGTERM), 0);
  StartWarmStart(kGrowWithoutReferee);
  EXPECT_TRUE(warmstart_->WaitForLog("2 entries", 5s)) << warmstart_->Log();
}

TEST_F(WarmStartPipeline, CorruptLibraryFileMeansAnEmptyLibraryNotACrash) {
  domain_ = 132;
  std::ofstream(library_) << "footfall-trajectory-library 1 3 0123456789abcdef\n{\"entries\": [";
  StartWarmStart(kGrowWithoutReferee);
  EXPECT_NE(warmstart_->Log().find("checksum"), std::string::npos) << warmstart_->Log();
  EXPECT_TRUE(fs::exists(library_.string() + ".corrupt"));
  StartGatewayAndPlanner();
  ASSERT_EQ(Plan(BallWithGoal(dir_, 2.0), "first"), 0) << ReadText(dir_ / "first.log") << gateway_->Log();
  ASSERT_TRUE(warmstart_->WaitForLog("library saved: 1 entries", 10s)) << warmstart_->Log();
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(library_.string()).size(), 1u);
}

TEST_F(WarmStartPipeline, DeadWarmStartServiceMeansColdSolves) {
  domain_ = 133;
  StartWarmStart();
  StartGatewayAndPlanner();
  std::this_thread::sleep_for(1s);  // let the gateway discover the service
  warmstart_->Stop(SIGKILL);
  // The gateway may still believe the service is there: it waits its window, then solves cold.
  ASSERT_EQ(Plan(BallWithGoal(dir_, 2.0), "first"), 0) << ReadText(dir_ / "first.log") << gateway_->Log();
  const auto results = Results(gateway_->Log(), "");
  ASSERT_EQ(results.size(), 1u) << gateway_->Log();
  EXPECT_FALSE(results[0].warm);
}

// --library-requires-referee on (the default): the service replays the gateway's final best plan
// in MuJoCo itself and adds it only if it passes. The ball plan fails today (it lands late and
// slides past x = 2, docs/referee.md); a 1e-9 m defect bound makes sure it fails whatever a
// future integrator does, since no discretized plan replays to a nanometre.
TEST_F(WarmStartPipeline, LibraryRequiresTheRefereeByDefault) {
  domain_ = 134;
  StartWarmStart({"--referee-max-defect", "1e-9"});
  EXPECT_NE(warmstart_->Log().find("library requires the referee: on"), std::string::npos) << warmstart_->Log();
  StartGatewayAndPlanner();
  ASSERT_EQ(Plan(BallWithGoal(dir_, 2.0), "first"), 0) << ReadText(dir_ / "first.log") << gateway_->Log();
  ASSERT_TRUE(warmstart_->WaitForLog("not added to the library (--library-requires-referee on)", 10s))
      << warmstart_->Log();
  const std::string log = warmstart_->Log();
  EXPECT_NE(log.find("fails the referee ("), std::string::npos) << log;
  EXPECT_NE(log.find("defect: one-step position defect"), std::string::npos) << "the log says why\n" << log;
  EXPECT_EQ(log.find("library saved"), std::string::npos) << log;
  EXPECT_EQ(log.find("passes the referee"), std::string::npos) << log;
  // A second request finds the library still empty: nothing to warm-start from.
  ASSERT_EQ(Plan(BallWithGoal(dir_, 2.2), "second"), 0) << ReadText(dir_ / "second.log");
  const auto results = Results(gateway_->Log(), "");
  ASSERT_EQ(results.size(), 2u) << gateway_->Log();  // one cold variant per request, no warm one
  EXPECT_FALSE(results[0].warm || results[1].warm) << gateway_->Log();
  EXPECT_FALSE(fs::exists(library_)) << "nothing was added, so nothing was saved";

  // The service never takes the verdict on the wire: a final best plan that claims a pass (written
  // here, for a problem the service was queried about) is replayed and refused all the same.
  services::ParticipantOptions po;
  po.domain_id = domain_;
  services::Participant participant(po);
  auto query_writer = services::MakeWriter<msg::WarmStartQuery>(participant);
  auto best_writer = services::MakeWriter<msg::BestPlan>(participant);
  ASSERT_TRUE(query_writer->WaitForMatch(10s));
  ASSERT_TRUE(best_writer->WaitForMatch(10s));  // the service's reader (the gateway only writes best plans)
  msg::WarmStartQuery q;
  q.request_id("forged");
  q.schema_version(msg::CURRENT_SCHEMA_VERSION);
  q.problem_yaml(ReadText(BallWithGoal(dir_, 2.0)));
  ASSERT_TRUE(query_writer->Write(q));
  ASSERT_TRUE(warmstart_->WaitForLog("query forged", 10s)) << warmstart_->Log();
  msg::BestPlan forged;
  forged.request_id("forged");
  forged.schema_version(msg::CURRENT_SCHEMA_VERSION);
  forged.final_plan(true);
  msg::RefereeNumbers claim;
  claim.verdict(msg::REFEREE_PASS);
  claim.task_success(true);
  forged.referee(claim);
  forged.plan_json(ReadText(dir_ / "first.json"));  // the pipeline's (failing) plan of that problem
  ASSERT_TRUE(best_writer->Write(forged));
  ASSERT_TRUE(warmstart_->WaitForLog("best plan of forged fails the referee", 10s)) << warmstart_->Log();
  EXPECT_EQ(warmstart_->Log().find("library saved"), std::string::npos) << warmstart_->Log();
}
