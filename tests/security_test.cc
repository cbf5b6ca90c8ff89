// The DDS Security profile (docs/security.md, issue 13 item 2) on real footfall-gateway,
// footfall-planner and footfall client processes over real Fast DDS: a test PKI made by
// deploy/security/make_test_pki.sh, then the pipeline with --security; a participant without
// credentials and one with a client certificate try what they may not. Each test on its own domain
// (160..).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "footfall/services/topics.h"
#include "process.h"
#include "process_test_fixture.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace std::chrono_literals;

namespace {
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;
using footfall::testing_support::ReadText;

std::string ExampleText(const std::string& name) { return ReadText(fs::path(FOOTFALL_EXAMPLES) / name); }

class Security : public ProcessTest {
 protected:
  Security() : ProcessTest("footfall_security_") {}

  /// One test PKI for the whole suite (fresh keys each run; nothing private is committed).
  static void SetUpTestSuite() {
    pki_ = fs::temp_directory_path() / ("footfall_security_pki_" + std::to_string(getpid()));
    Process make({"/bin/bash", FOOTFALL_MAKE_TEST_PKI, pki_.string()}, pki_.string() + ".log");
    ASSERT_EQ(make.Wait(), 0) << make.Log();
  }
  static void TearDownTestSuite() {
    fs::remove_all(pki_);
    fs::remove(pki_.string() + ".log");
  }
  void TearDown() override {
    planner_.reset();
    gateway_.reset();
    warmstart_.reset();
    CleanUp();
  }
  void StartPipeline() {
    warmstart_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_WARMSTART, "--domain", Domain(), "--security", pki_.string(), "--library",
                                 (dir_ / "lib.ffl").string()},
        dir_ / "warmstart.log");
    ASSERT_TRUE(warmstart_->WaitForLog("ready", 20s)) << warmstart_->Log();
    gateway_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_GATEWAY, "--domain", Domain(), "--security", pki_.string(), "--verify", "off"},
        dir_ / "gateway.log");
    ASSERT_TRUE(gateway_->WaitForLog("gateway ready", 20s)) << gateway_->Log();
    planner_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_PLANNER, "--domain", Domain(), "--security", pki_.string(), "--id", "w1"},
        dir_ / "w1.log");
    ASSERT_TRUE(gateway_->WaitForLog("worker w1 joined", 20s)) << gateway_->Log();
  }
  /// `footfall plan` for ball_throw with the client's credentials; its exit code.
  int SecureClientSolves() {
    Process client({FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--security", pki_.string(), "--problem",
                    std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml", "--strategies", "relax", "--out",
                    (dir_ / "plan.json").string(), "--timeout", "60", "--quiet",
                    // The security handshakes with every pipeline participant took over 10 s in a
                    // CI run with a second test beside it (the client's default wait).
                    "--connect-timeout", "40"},
                   dir_ / "client.log");
    return client.Wait();
  }
  services::ParticipantOptions Peer(services::Role role) const {
    services::ParticipantOptions po;
    po.domain_id = domain_;
    po.name = "security test participant";
    if (role != services::Role::kNone) {
      po.security_dir = pki_.string();
      po.role = role;
    }
    return po;
  }

  static fs::path pki_;
  std::unique_ptr<Process> gateway_, planner_, warmstart_;
};
fs::path Security::pki_;

}  // namespace

// A participant without credentials on the secure pipeline's domain (gateway, planner and warm-start
// service with their credentials): none of its endpoints matches
// (it receives no job, best plan or answer, not even of the genuine request solved meanwhile), and
// its plan requests and worker heartbeats reach no one (the gateway never hears of them, and no job
// goes to the would-be worker), while a client with its certificate is answered.
TEST_F(Security, ParticipantWithoutCredentialsReceivesNothingAndIsNotHeard) {
  domain_ = 160;
  ASSERT_NO_FATAL_FAILURE(StartPipeline());
  services::Participant plain(Peer(services::Role::kNone));
  std::atomic<int> received{0};
  auto count = [&received](const auto&, const auto&) { ++received; };
  auto jobs = services::MakeReader<msg::Job>(plain, {.on_sample = count});
  auto best = services::MakeReader<msg::BestPlan>(plain, {.on_sample = count});
  auto done = services::MakeReader<msg::RequestDone>(plain, {.on_sample = count});
  auto requests = services::MakeWriter<msg::PlanRequest>(plain);
  auto fake_worker = services::MakeWriter<msg::WorkerStatus>(plain);  // a would-be planner that takes jobs
  msg::WorkerStatus intruder;
  intruder.worker_id("intruder");
  intruder.schema_version(msg::CURRENT_SCHEMA_VERSION);
  intruder.state(msg::WORKER_IDLE);
  intruder.capacity(1);
  msg::PlanRequest forged;
  forged.request_id("uncredentialed-1");
  forged.schema_version(msg::CURRENT_SCHEMA_VERSION);
  forged.client_id("uncredentialed");
  forged.problem_yaml(ExampleText("ball_throw.yaml"));
  forged.strategies({"relax"});
  std::atomic<bool> stop{false};
  std::thread writer([&] {  // best effort all along the genuine solve: nothing may get through
    while (!stop) {
      (void)requests->Write(forged);
      intruder.heartbeat_seq(intruder.heartbeat_seq() + 1);
      (void)fake_worker->Write(intruder);
      std::this_thread::sleep_for(200ms);
    }
  });
  EXPECT_EQ(SecureClientSolves(), 0) << ReadText(dir_ / "client.log") << gateway_->Log();
  stop = true;
  writer.join();
  EXPECT_FALSE(requests->WaitForMatch(0ms)) << "the gateway's request reader matched a participant without credentials";
  EXPECT_FALSE(fake_worker->WaitForMatch(0ms));
  EXPECT_FALSE(jobs->WaitForMatch(0ms));
  EXPECT_FALSE(best->WaitForMatch(0ms));
  EXPECT_FALSE(done->WaitForMatch(0ms));
  EXPECT_EQ(received.load(), 0);
  EXPECT_EQ(gateway_->Log().find("uncredentialed"), std::string::npos) << gateway_->Log();
  EXPECT_EQ(gateway_->Log().find("intruder"), std::string::npos) << gateway_->Log();
  // The warm-start service's role works too: its reply reached the gateway.
  EXPECT_NE(gateway_->Log().find("warm-start candidate(s) from"), std::string::npos) << gateway_->Log();
  jobs.reset();
  best.reset();
  done.reset();
  requests.reset();
  fake_worker.reset();
}

// A participant with a genuine client certificate may write plan requests and read answers, but
// Fast DDS refuses it a writer on the topics of planners (job results, worker status) and of the
// gateway (jobs, best plans, done messages), and a planner certificate no gateway topic.
TEST_F(Security, ClientCertificateCannotPublishResults) {
  domain_ = 161;
  services::Participant client(Peer(services::Role::kClient));
  EXPECT_THROW(services::MakeWriter<msg::JobResult>(client), std::runtime_error);
  EXPECT_THROW(services::MakeWriter<msg::WorkerStatus>(client), std::runtime_error);
  EXPECT_THROW(services::MakeWriter<msg::Job>(client), std::runtime_error);
  EXPECT_THROW(services::MakeWriter<msg::BestPlan>(client), std::runtime_error);
  EXPECT_THROW(services::MakeWriter<msg::RequestDone>(client), std::runtime_error);
  EXPECT_THROW(services::MakeWriter<msg::WarmStartReply>(client), std::runtime_error);
  EXPECT_THROW(services::MakeReader<msg::Job>(client), std::runtime_error);  // nor read the jobs
  EXPECT_NO_THROW(services::MakeWriter<msg::PlanRequest>(client));
  EXPECT_NO_THROW(services::MakeReader<msg::BestPlan>(client));
  services::Participant planner(Peer(services::Role::kPlanner));
  EXPECT_THROW(services::MakeWriter<msg::BestPlan>(planner), std::runtime_error);
  EXPECT_THROW(services::MakeWriter<msg::Job>(planner), std::runtime_error);
  EXPECT_NO_THROW(services::MakeWriter<msg::JobResult>(planner));
}

// The secure pipeline end to end, started from the environment variable instead of the flag.
TEST_F(Security, EnvironmentVariableSelectsTheSecureProfile) {
  domain_ = 162;
  const std::string env = std::string(services::kSecurityEnv) + "=" + pki_.string();  // through env(1)
  gateway_ = std::make_unique<Process>(
      std::vector<std::string>{"/usr/bin/env", env, FOOTFALL_GATEWAY, "--domain", Domain(), "--verify", "off"},
      dir_ / "gateway.log");
  planner_ = std::make_unique<Process>(
      std::vector<std::string>{"/usr/bin/env", env, FOOTFALL_PLANNER, "--domain", Domain(), "--id", "w1"},
      dir_ / "w1.log");
  ASSERT_TRUE(gateway_->WaitForLog("worker w1 joined", 20s)) << gateway_->Log();
  // A client without credentials finds no gateway.
  Process plain({FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem",
                 std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml", "--out", (dir_ / "plain.json").string(),
                 "--connect-timeout", "3", "--quiet"},
                dir_ / "plain.log");
  EXPECT_EQ(plain.Wait(), 1);
  EXPECT_NE(plain.Log().find("no gateway answered"), std::string::npos) << plain.Log();
  EXPECT_EQ(SecureClientSolves(), 0) << ReadText(dir_ / "client.log") << gateway_->Log();
}
