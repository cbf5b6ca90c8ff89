// A hostile but ordinary peer against the real pipeline (issue 13): a raw participant of the test
// writes samples no Footfall process would write (ids over footfall.idl's bound, poison problems)
// to real footfall-gateway, footfall-planner and footfall-warmstart processes over real Fast DDS.
// Each test on its own domain (141..).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/services/ids.h"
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

using footfall::testing_support::ExampleText;
using footfall::testing_support::Fixture;
using footfall::testing_support::FixtureText;

bool Running(Process& p) { return !p.Wait(0ms); }

/// What the raw participant sees of the pipeline's answers.
struct Answers {
  std::mutex m;
  std::map<std::string, msg::ErrorReport> errors;   // by request id
  std::map<std::string, msg::RequestDone> done;     // by request id
  std::map<std::string, std::string> job_requests;   // job id -> request id, of every job seen
  bool Wait(const std::function<bool()>& ready, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> lock(m);
        if (ready()) return true;
      }
      std::this_thread::sleep_for(50ms);
    }
    std::lock_guard<std::mutex> lock(m);
    return ready();
  }
};

class Hostile : public ProcessTest {
 protected:
  Hostile() : ProcessTest("footfall_hostile_") {}
  void TearDown() override {
    planners_.clear();
    gateway_.reset();
    warmstart_.reset();
    CleanUp();
  }
  void StartGateway(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_GATEWAY, "--domain", Domain(), "--heartbeat-timeout", "1.5"};
    args.insert(args.end(), extra.begin(), extra.end());
    gateway_ = std::make_unique<Process>(args, dir_ / "gateway.log");
    ASSERT_TRUE(gateway_->WaitForLog("gateway ready", 10s)) << gateway_->Log();
  }
  void StartPlanner(const std::string& id) {
    planners_[id] = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_PLANNER, "--domain", Domain(), "--id", id, "--heartbeat", "0.2"},
        dir_ / (id + ".log"));
    ASSERT_TRUE(gateway_->WaitForLog("worker " + id + " joined", 10s)) << gateway_->Log();
  }
  void StartWarmStart() {
    warmstart_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_WARMSTART, "--domain", Domain(), "--library", (dir_ / "lib.ffl").string()},
        dir_ / "warmstart.log");
    ASSERT_TRUE(warmstart_->WaitForLog("ready", 10s)) << warmstart_->Log();
  }
  /// A genuine plan of ball_throw.yaml, from footfall-solve.
  void SolveBall(cito::Plan& plan) {
    const fs::path file = dir_ / "genuine.json";
    Process solve({FOOTFALL_SOLVE, "--problem", std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml", "--strategy",
                   "relax", "--out", file.string(), "--quiet"},
                  dir_ / "solve.log");
    ASSERT_EQ(solve.Wait(), 0) << solve.Log();
    plan = cito::ReadPlanFile(file);
  }
  services::ParticipantOptions Raw() const {
    services::ParticipantOptions po;
    po.domain_id = domain_;
    po.name = "raw test participant";
    return po;
  }
  static msg::PlanRequest Request(const std::string& id, const std::string& yaml) {
    msg::PlanRequest r;
    r.request_id(id);
    r.schema_version(msg::CURRENT_SCHEMA_VERSION);
    r.client_id("raw");
    r.problem_yaml(yaml);
    r.strategies({"relax"});
    return r;
  }
  /// Writes `r` every 300 ms (the first sample after discovery can be lost; the gateway re-answers a duplicate of a
  /// rejected request) until `answered` or 15 s.
  static bool SendUntil(services::Writer<msg::PlanRequest>& writer, const msg::PlanRequest& r, Answers& answers,
                        const std::function<bool()>& answered) {
    for (int i = 0; i < 50; ++i) {
      if (!writer.Write(r)) return false;
      if (answers.Wait(answered, 300ms)) return true;
    }
    return false;
  }

  std::unique_ptr<Process> gateway_, warmstart_;
  std::map<std::string, std::unique_ptr<Process>> planners_;
};

/// Readers of the pipeline's answers into `answers`; destroyed before their participant.
struct Listener {
  Listener(services::Participant& participant, Answers& answers)
      : errors(services::MakeReader<msg::ErrorReport>(
            participant, {.on_sample =
                              [&answers](const msg::ErrorReport& e, const auto&) {
                                std::lock_guard<std::mutex> lock(answers.m);
                                answers.errors[e.request_id()] = e;
                              }})),
        done(services::MakeReader<msg::RequestDone>(
            participant, {.on_sample =
                              [&answers](const msg::RequestDone& d, const auto&) {
                                std::lock_guard<std::mutex> lock(answers.m);
                                answers.done[d.request_id()] = d;
                              }})),
        jobs(services::MakeReader<msg::Job>(participant, {.on_sample = [&answers](const msg::Job& j, const auto&) {
                                              std::lock_guard<std::mutex> lock(answers.m);
                                              answers.job_requests[j.job_id()] = j.request_id();
                                            }})) {}
  std::unique_ptr<services::Reader<msg::ErrorReport>> errors;
  std::unique_ptr<services::Reader<msg::RequestDone>> done;
  std::unique_ptr<services::Reader<msg::Job>> jobs;
};

/// The test's raw participant with its readers of the answers and a PlanRequest writer.
struct RawPeer {
  explicit RawPeer(const services::ParticipantOptions& options)
      : participant(options), listener(participant, answers), requests(services::MakeWriter<msg::PlanRequest>(participant)) {}
  /// Matched with a gateway's request reader and its ErrorReport and RequestDone writers.
  bool Matched() {
    return requests->WaitForMatch(10s) && listener.errors->WaitForMatch(10s) && listener.done->WaitForMatch(10s);
  }
  services::Participant participant;
  Answers answers;
  Listener listener;
  std::unique_ptr<services::Writer<msg::PlanRequest>> requests;
};

/// The newest BestPlan of one request as a raw participant receives it, and writers to answer jobs as
/// a worker would (results, statuses).
struct WorkerSide {
  WorkerSide(services::Participant& raw, const std::string& request_id)
      : best_reader(services::MakeReader<msg::BestPlan>(raw, {.on_sample = [this, request_id](const msg::BestPlan& b,
                                                                                              const auto&) {
          std::lock_guard<std::mutex> lock(m);
          if (b.request_id() == request_id) best = b;
        }})),
        results(services::MakeWriter<msg::JobResult>(raw)),
        statuses(services::MakeWriter<msg::WorkerStatus>(raw)) {}
  /// Waits (polling `answers`) until the final best plan arrived.
  bool WaitFinal(Answers& answers) {
    return answers.Wait([&] {
      std::lock_guard<std::mutex> lock(m);
      return best && best->final_plan();
    }, 5s);
  }
  std::mutex m;
  std::optional<msg::BestPlan> best;  // (m)
  std::unique_ptr<services::Reader<msg::BestPlan>> best_reader;
  std::unique_ptr<services::Writer<msg::JobResult>> results;
  std::unique_ptr<services::Writer<msg::WorkerStatus>> statuses;
};

/// A worker's answer to job `j`: solved, with `plan` and its claimed cost.
msg::JobResult SolvedResult(const msg::Job& j, const cito::Plan& plan) {
  msg::JobResult r;
  r.job_id(j.job_id());
  r.schema_version(msg::CURRENT_SCHEMA_VERSION);
  r.request_id(j.request_id());
  r.worker_id(j.worker_id());
  r.attempt(j.attempt());
  r.strategy(j.strategy());
  r.status(msg::SOLVE_SOLVED);
  r.cost(plan.cost);
  r.plan_json(cito::PlanToJson(plan, -1));
  return r;
}

/// The raw participant as worker `id` (capacity 1): its WorkerStatus every 200 ms (a worker gets
/// jobs from its second status on) until destroyed.
class Heartbeat {
 public:
  Heartbeat(services::Writer<msg::WorkerStatus>& writer, const std::string& id) : thread_([this, &writer, id] {
    msg::WorkerStatus status;
    status.worker_id(id);
    status.schema_version(msg::CURRENT_SCHEMA_VERSION);
    status.state(msg::WORKER_IDLE);
    status.capacity(1);
    for (unsigned long long seq = 0; beating_; ++seq) {
      status.heartbeat_seq(seq);
      (void)writer.Write(status);
      std::this_thread::sleep_for(200ms);
    }
  }) {}
  ~Heartbeat() {
    beating_ = false;
    thread_.join();
  }

 private:
  std::atomic<bool> beating_{true};
  std::thread thread_;
};

}  // namespace

TEST(Ids, DerivedIdsStayWithinTheBound) {
  EXPECT_EQ(services::DerivedId("r1", "/0"), "r1/0");
  const std::string id64(64, 'a');
  const std::string job = services::DerivedId(id64, "/12");
  EXPECT_EQ(job.size(), services::kMaxIdBytes);
  EXPECT_EQ(job.substr(job.size() - 3), "/12");
  EXPECT_EQ(job.substr(0, 44), std::string(44, 'a'));
  EXPECT_EQ(job[44], '~');
  EXPECT_NE(services::DerivedId(std::string(64, 'a') + "b", "/12"), services::DerivedId(std::string(64, 'a') + "c", "/12"));
  EXPECT_EQ(services::DerivedId(std::string(300, 'x')).size(), services::kMaxIdBytes);
  // Never inside a UTF-8 character: 'é' is 2 bytes.
  std::string accents;
  for (int i = 0; i < 40; ++i) accents += "\xc3\xa9";
  const std::string cut = services::DerivedId(accents, "/0");
  EXPECT_LE(cut.size(), services::kMaxIdBytes);
  EXPECT_NE(static_cast<unsigned char>(cut[cut.find('~') - 1]), 0xc3);
  EXPECT_FALSE(services::CheckIds({{"request_id", std::string(64, 'a')}}));
  const auto bad = services::CheckIds({{"request_id", std::string(65, 'a')}});
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->field, "request_id");
  EXPECT_NE(bad->message.find("65 bytes, at most 64"), std::string::npos) << bad->message;
  EXPECT_LT(services::CheckIds({{"request_id", std::string(10 << 20, 'a')}})->message.size(), 200u);
}

// Ids of 64, 65, 255, 256 and 300 bytes in every kind of sample a raw peer can write: the 64-byte
// request is solved (its job ids within the bound), every longer one is refused with an error that
// names the field, and the gateway, the planner and the warm-start service all live on.
TEST_F(Hostile, OverlongIdsAreRefusedByNameAndNoServiceAborts) {
  domain_ = 141;
  ASSERT_NO_FATAL_FAILURE(StartWarmStart());
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  RawPeer peer(Raw());
  ASSERT_TRUE(peer.Matched()) << gateway_->Log();
  auto& [raw, answers, listener, requests] = peer;
  const std::string yaml = ExampleText("ball_throw.yaml");

  // The other topics first, so that the gateway's and the planner's answers below show they lived.
  const std::string id300(300, 'w');
  auto statuses = services::MakeWriter<msg::WorkerStatus>(raw);
  auto results = services::MakeWriter<msg::JobResult>(raw);
  auto jobs = services::MakeWriter<msg::Job>(raw);
  auto dones = services::MakeWriter<msg::RequestDone>(raw);
  auto queries = services::MakeWriter<msg::WarmStartQuery>(raw);
  ASSERT_TRUE(statuses->WaitForMatch(10s));
  ASSERT_TRUE(results->WaitForMatch(10s));
  ASSERT_TRUE(jobs->WaitForMatch(10s));
  ASSERT_TRUE(dones->WaitForMatch(10s));
  ASSERT_TRUE(queries->WaitForMatch(10s));
  for (size_t n : {256, 300}) {
    const std::string id(n, 'k');
    msg::WorkerStatus s;
    s.worker_id(id);
    s.schema_version(msg::CURRENT_SCHEMA_VERSION);
    s.state(msg::WORKER_IDLE);
    s.capacity(1);
    ASSERT_TRUE(statuses->Write(s));
    msg::JobResult r;
    r.job_id(id);
    r.request_id("r");
    r.worker_id("w1");
    ASSERT_TRUE(results->Write(r));
    msg::Job j;
    j.job_id(id);
    j.request_id("r");
    j.worker_id("w1");
    j.problem_yaml(yaml);
    ASSERT_TRUE(jobs->Write(j));
    msg::Job j2 = j;
    j2.job_id("j-" + std::to_string(n));
    j2.request_id(id);
    ASSERT_TRUE(jobs->Write(j2));
    msg::RequestDone d;
    d.request_id(id);
    ASSERT_TRUE(dones->Write(d));
    msg::WarmStartQuery q;
    q.request_id(id);
    q.schema_version(msg::CURRENT_SCHEMA_VERSION);
    q.problem_yaml(yaml);
    ASSERT_TRUE(queries->Write(q));
  }
  EXPECT_TRUE(gateway_->WaitForLog("worker status refused: worker_id", 10s)) << gateway_->Log();
  EXPECT_TRUE(gateway_->WaitForLog("job result refused: job_id", 10s)) << gateway_->Log();
  EXPECT_TRUE(planners_["w1"]->WaitForLog("job refused: job_id", 10s)) << planners_["w1"]->Log();
  EXPECT_TRUE(planners_["w1"]->WaitForLog("job refused: request_id", 10s)) << planners_["w1"]->Log();
  EXPECT_TRUE(warmstart_->WaitForLog("query refused: request_id", 10s)) << warmstart_->Log();

  for (size_t n : {65, 255, 256, 300}) {
    SCOPED_TRACE("request id of " + std::to_string(n) + " bytes");
    const std::string id(n, static_cast<char>('a' + n % 26));
    const std::string key = services::BoundedId(id);
    ASSERT_LE(key.size(), services::kMaxIdBytes);
    ASSERT_TRUE(SendUntil(*requests, Request(id, yaml), answers, [&] { return answers.errors.count(key) > 0; }))
        << gateway_->Log();
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.errors[key].field(), "request_id");
    EXPECT_NE(answers.errors[key].message().find(std::to_string(n) + " bytes, at most 64"), std::string::npos)
        << answers.errors[key].message();
  }
  {
    auto long_client = Request("long-client", yaml);
    long_client.client_id(id300);
    ASSERT_TRUE(SendUntil(*requests, long_client, answers, [&] { return answers.errors.count("long-client") > 0; }));
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.errors["long-client"].field(), "client_id");
  }
  // 64 bytes is within the bound: solved, and its job id (64 + "/0" would be 66) within it too.
  const std::string id64(64, 'z');
  ASSERT_TRUE(SendUntil(*requests, Request(id64, yaml), answers, [&] { return answers.done.count(id64) > 0; }))
      << gateway_->Log();
  {
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.done[id64].reason(), msg::DONE_ALL_FINISHED) << answers.done[id64].detail();
    EXPECT_EQ(answers.errors.count(id64), 0u);
    int jobs_of_id64 = 0;
    for (const auto& [job, request] : answers.job_requests)
      if (request == id64) {
        ++jobs_of_id64;
        EXPECT_LE(job.size(), services::kMaxIdBytes) << job;
      }
    EXPECT_EQ(jobs_of_id64, 1);
    EXPECT_EQ(answers.job_requests[services::DerivedId(id64, "/0")], id64);
  }
  EXPECT_TRUE(Running(*gateway_)) << gateway_->Log();
  EXPECT_TRUE(Running(*planners_["w1"])) << planners_["w1"]->Log();
  EXPECT_TRUE(Running(*warmstart_)) << warmstart_->Log();
}

TEST_F(Hostile, OverlongWorkerIdIsRefusedAtStart) {
  domain_ = 142;
  Process planner({FOOTFALL_PLANNER, "--domain", Domain(), "--id", std::string(65, 'w')}, dir_ / "planner.log");
  EXPECT_EQ(planner.Wait(), 2);
  EXPECT_NE(planner.Log().find("--id is 65 bytes, at most 64"), std::string::npos) << planner.Log();
}

// A negative mass sent over DDS: the gateway refuses it naming the field (not just "problem_yaml"),
// the planners that got its jobs meanwhile answer them with an error, and both go on solving.
TEST_F(Hostile, PoisonProblemIsRefusedNamingTheFieldAndPlannersLive) {
  domain_ = 143;
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w2"));
  RawPeer peer(Raw());
  ASSERT_TRUE(peer.Matched()) << gateway_->Log();
  auto& [raw, answers, listener, requests] = peer;
  const std::string hopper = FixtureText("hopper_hop_euler.yaml");
  const std::map<std::string, std::string> poisons{
      {"parameters.thigh_mass", "parameters: {thigh_mass: -1}\n"},
      {"parameters.body_inertia", "parameters: {body_inertia: -0.4}\n"},
      {"parameters.pitch_min", "parameters: {pitch_min: 1, pitch_max: -1}\n"},
      {"parameters.leg_force_max", "parameters: {leg_force_max: 1e308}\n"}};
  for (const auto& [field, parameters] : poisons) {
    SCOPED_TRACE(field);
    std::string yaml = hopper;
    yaml.replace(yaml.find("horizon:"), 0, parameters);
    auto r = Request("poison-" + field, yaml);
    r.strategies({"relax", "fb"});  // one job for each planner
    ASSERT_TRUE(SendUntil(*requests, r, answers, [&] { return answers.errors.count(r.request_id()) > 0; }));
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.errors[r.request_id()].field(), "problem_yaml: " + field);
  }
  const std::string good = "good";
  ASSERT_TRUE(SendUntil(*requests, Request(good, ExampleText("ball_throw.yaml")), answers,
                        [&] { return answers.done.count(good) > 0; }));
  {
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.done[good].reason(), msg::DONE_ALL_FINISHED) << answers.done[good].detail();
  }
  EXPECT_TRUE(Running(*planners_["w1"])) << planners_["w1"]->Log();
  EXPECT_TRUE(Running(*planners_["w2"])) << planners_["w2"]->Log();
  EXPECT_TRUE(Running(*gateway_)) << gateway_->Log();
}

// A request whose job kills every planner that runs it (simulated: the test kill -9s a planner as
// soon as it takes the job) is quarantined after two: it ends DONE_FAILED, the third planner never
// gets it, the same problem is refused at once under another id, and other requests are solved.
TEST_F(Hostile, RequestThatKilledTwoPlannersIsQuarantined) {
  domain_ = 144;
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  for (const char* id : {"w1", "w2", "w3"}) ASSERT_NO_FATAL_FAILURE(StartPlanner(id));
  RawPeer peer(Raw());
  ASSERT_TRUE(peer.Matched()) << gateway_->Log();
  auto& [raw, answers, listener, requests] = peer;
  const std::string killer = FixtureText("hopper_platform_euler.yaml");
  auto r = Request("killer", killer);
  for (int i = 0; i < 10; ++i) {  // resent, as the client does, until the gateway has it
    ASSERT_TRUE(requests->Write(r));
    if (gateway_->WaitForLog("job killer/0 ->", 1s)) break;
  }
  std::set<std::string> killed;
  const auto end = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < end && killed.size() < 3) {
    {
      std::lock_guard<std::mutex> lock(answers.m);
      if (answers.done.count("killer")) break;
    }
    for (auto& [id, planner] : planners_)
      if (!killed.count(id) && planner->Log().find("job killer/0 (") != std::string::npos) {
        planner->Signal(SIGKILL);
        killed.insert(id);
      }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(answers.Wait([&] { return answers.done.count("killer") > 0; }, 20s)) << gateway_->Log();
  {
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.done["killer"].reason(), msg::DONE_FAILED);
    EXPECT_NE(answers.done["killer"].detail().find("quarantined"), std::string::npos) << answers.done["killer"].detail();
  }
  EXPECT_EQ(killed.size(), 2u) << gateway_->Log();
  std::string survivor;
  for (const auto& [id, planner] : planners_)
    if (!killed.count(id)) survivor = id;
  ASSERT_FALSE(survivor.empty());
  EXPECT_EQ(planners_[survivor]->Log().find("job killer/0 ("), std::string::npos) << "dispatched a third time";

  auto again = Request("killer-again", killer);
  ASSERT_TRUE(SendUntil(*requests, again, answers, [&] { return answers.errors.count("killer-again") > 0; }));
  {
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.errors["killer-again"].field(), "problem_yaml");
    EXPECT_NE(answers.errors["killer-again"].message().find("quarantined"), std::string::npos);
  }
  ASSERT_TRUE(SendUntil(*requests, Request("good", ExampleText("ball_throw.yaml")), answers,
                        [&] { return answers.done.count("good") > 0; }));
  std::lock_guard<std::mutex> lock(answers.m);
  EXPECT_EQ(answers.done["good"].reason(), msg::DONE_ALL_FINISHED) << answers.done["good"].detail();
  EXPECT_TRUE(Running(*planners_[survivor]));
}

// A forged participant reads the Job topic and answers first, claiming to be the assigned worker
// (its id and attempt), with forgeries of a genuine plan: a cost of -1000, a plan stretched x10 in
// time, a stand-still plan. It also announces itself as that worker. None counts: the genuine
// worker's result is the best plan.
TEST_F(Hostile, ForgedResultsFromAnUnassignedWriterAreRefusedAndTheGenuineOneWins) {
  domain_ = 145;
  cito::Plan genuine;
  ASSERT_NO_FATAL_FAILURE(SolveBall(genuine));
  ASSERT_NO_FATAL_FAILURE(StartGateway({"--verify", "off"}));
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  RawPeer peer(Raw());
  auto& [raw, answers, listener, requests] = peer;
  WorkerSide side(raw, "target");
  auto& [m, best, best_reader, results, statuses] = side;
  std::vector<cito::Plan> forgeries(3, genuine);
  forgeries[0].cost = -1000;
  forgeries[1].dt *= 10;
  for (auto& k : forgeries[1].trajectory) k.t *= 10;
  for (auto& k : forgeries[2].trajectory) {
    k.q = genuine.trajectory.front().q;
    k.v.setZero();
  }
  forgeries[2].cost = 0;
  std::atomic<int> forged{0};
  auto forger = services::MakeReader<msg::Job>(raw, {.on_sample = [&](const msg::Job& j, const auto&) {
                                                   if (j.request_id() != "target") return;
                                                   for (const cito::Plan& f : forgeries) {
                                                     msg::JobResult r;
                                                     r.job_id(j.job_id());
                                                     r.schema_version(msg::CURRENT_SCHEMA_VERSION);
                                                     r.request_id(j.request_id());
                                                     r.worker_id(j.worker_id());  // claims to be the assigned worker
                                                     r.attempt(j.attempt());
                                                     r.strategy(j.strategy());
                                                     r.status(msg::SOLVE_SOLVED);
                                                     r.cost(f.cost);
                                                     r.plan_json(cito::PlanToJson(f, -1));
                                                     if (results->Write(r)) ++forged;
                                                   }
                                                 }});
  ASSERT_TRUE(peer.Matched());
  ASSERT_TRUE(results->WaitForMatch(10s));
  ASSERT_TRUE(statuses->WaitForMatch(10s));
  msg::WorkerStatus fake;
  fake.worker_id("w1");
  fake.schema_version(msg::CURRENT_SCHEMA_VERSION);
  fake.state(msg::WORKER_IDLE);
  fake.capacity(4);
  ASSERT_TRUE(statuses->Write(fake));
  EXPECT_TRUE(gateway_->WaitForLog("worker status refused: worker_id w1 is already a live worker", 10s))
      << gateway_->Log();
  ASSERT_TRUE(statuses->Unregister(fake));  // disposes the w1 instance: not the worker's word
  EXPECT_TRUE(gateway_->WaitForLog("worker w1: disposed by another participant; ignored", 10s)) << gateway_->Log();
  ASSERT_TRUE(SendUntil(*requests, Request("target", ExampleText("ball_throw.yaml")), answers,
                        [&] { return answers.done.count("target") > 0; }))
      << gateway_->Log();
  EXPECT_GE(forged.load(), 3);
  EXPECT_TRUE(gateway_->WaitForLog("result refused: not written by worker w1's participant", 5s)) << gateway_->Log();
  {
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.done["target"].reason(), msg::DONE_ALL_FINISHED) << answers.done["target"].detail();
  }
  ASSERT_TRUE(side.WaitFinal(answers));
  std::lock_guard<std::mutex> lock(m);
  const cito::Plan got = cito::PlanFromJson(best->plan_json());
  EXPECT_EQ(best->worker_id(), "w1");
  EXPECT_GT(best->cost(), 0.0);
  EXPECT_NEAR(got.dt, genuine.dt, 1e-12);
  EXPECT_NEAR(got.trajectory.back().q[0], 2.0, 1e-6);
}

// A forged participant that learns request ids from the Job topic answers the client first with a
// BestPlan (cost -1000) and a RequestDone. The client takes answers only from the participant that
// reads its requests (its gateway), so it waits for the genuine plan.
TEST_F(Hostile, ClientIgnoresAnswersFromAnotherParticipantThanItsGateway) {
  domain_ = 146;
  cito::Plan forged;
  ASSERT_NO_FATAL_FAILURE(SolveBall(forged));
  forged.cost = -1000;
  ASSERT_NO_FATAL_FAILURE(StartGateway({"--verify", "off"}));
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  services::Participant raw(Raw());
  auto bests = services::MakeWriter<msg::BestPlan>(raw);
  auto dones = services::MakeWriter<msg::RequestDone>(raw);
  std::atomic<int> forged_answers{0};
  auto forger = services::MakeReader<msg::Job>(raw, {.on_sample = [&](const msg::Job& j, const auto&) {
                                                   msg::BestPlan b;
                                                   b.request_id(j.request_id());
                                                   b.schema_version(msg::CURRENT_SCHEMA_VERSION);
                                                   b.revision(1);
                                                   b.job_id(j.job_id());
                                                   b.worker_id("w1");
                                                   b.status(msg::SOLVE_SOLVED);
                                                   b.cost(-1000);
                                                   b.final_plan(true);
                                                   b.plan_json(cito::PlanToJson(forged, -1));
                                                   msg::RequestDone d;
                                                   d.request_id(j.request_id());
                                                   d.schema_version(msg::CURRENT_SCHEMA_VERSION);
                                                   d.reason(msg::DONE_ALL_FINISHED);
                                                   d.jobs_total(1);
                                                   d.jobs_succeeded(1);
                                                   if (bests->Write(b) && dones->Write(d)) ++forged_answers;
                                                 }});
  const fs::path out = dir_ / "plan.json";
  // A hopper solve (about 0.5 s): the forged answers, written as soon as the job is out, come first.
  Process client({FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem", Fixture("hopper_hop_euler.yaml"), "--out",
                  out.string(), "--timeout", "60",
                  "--strategies", "relax"},
                 dir_ / "client.log");
  ASSERT_EQ(client.Wait(), 0) << client.Log() << gateway_->Log();
  EXPECT_GE(forged_answers.load(), 1);
  EXPECT_NE(client.Log().find("from another participant than its gateway ignored"), std::string::npos) << client.Log();
  const cito::Plan got = cito::ReadPlanFile(out);
  EXPECT_GT(got.cost, 0.0);
  EXPECT_TRUE(got.check.valid);
}

// The client's bad options and inputs are refused before any DDS traffic, naming the option.
TEST(ClientCli, BadDeadlineAndWarmStartNameTheOption) {
  const fs::path dir = fs::temp_directory_path() / ("footfall_client_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string ball = std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml";
  {
    Process client({FOOTFALL_CLIENT, "plan", "--problem", ball, "--out", (dir / "p.json").string(), "--deadline", "abc"},
                   dir / "deadline.log");
    EXPECT_EQ(client.Wait(), 2);
    EXPECT_NE(client.Log().find("--deadline: 'abc' is not a duration"), std::string::npos) << client.Log();
  }
  {
    Process solve({FOOTFALL_SOLVE, "--problem", ball, "--out", (dir / "ball.json").string(), "--quiet"},
                  dir / "solve.log");
    ASSERT_EQ(solve.Wait(), 0) << solve.Log();
    cito::Plan other = cito::ReadPlanFile(dir / "ball.json");
    other.model = "planar_hopper";  // another model's plan
    std::ofstream(dir / "hop.json") << cito::PlanToJson(other, -1);
    Process client({FOOTFALL_CLIENT, "plan", "--problem", ball, "--out", (dir / "p.json").string(), "--warm-start",
                    (dir / "hop.json").string()},
                   dir / "warm.log");
    EXPECT_EQ(client.Wait(), 2);
    EXPECT_NE(client.Log().find("--warm-start: the plan is for model 'planar_hopper'"), std::string::npos)
        << client.Log();
    Process missing({FOOTFALL_CLIENT, "plan", "--problem", ball, "--out", (dir / "p.json").string(), "--warm-start",
                     (dir / "none.json").string()},
                    dir / "missing.log");
    EXPECT_EQ(missing.Wait(), 2);
    EXPECT_NE(missing.Log().find("--warm-start"), std::string::npos) << missing.Log();
  }
  fs::remove_all(dir);
}

// Issue 13 (gateway): the best plan's cost was the worker's claim. A worker whose claim is above its
// trajectory's cost (the solver's objective carries the multipliers' regularization; a forger may
// inflate or shade it) must neither decide the selection nor be published: BestPlan.cost is the
// gateway's recomputation (TrajectoryCost) from the trajectory.
TEST_F(Hostile, BestPlanCostIsRecomputedFromTheTrajectoryNotTheClaim) {
  domain_ = 147;
  cito::Plan genuine;
  ASSERT_NO_FATAL_FAILURE(SolveBall(genuine));
  ASSERT_NO_FATAL_FAILURE(StartGateway({"--verify", "off"}));
  RawPeer peer(Raw());
  auto& [raw, answers, listener, requests] = peer;
  WorkerSide side(raw, "claims");
  auto& [m, best, best_reader, results, statuses] = side;
  const double claimed = genuine.cost + 5.0;  // above the trajectory's cost: not refused as forged
  cito::Plan inflated = genuine;
  inflated.cost = claimed;
  // The raw participant is the worker "honest" here (its own WorkerStatus): its result counts.
  auto worker = services::MakeReader<msg::Job>(raw, {.on_sample = [&](const msg::Job& j, const auto&) {
                                                   if (j.request_id() != "claims" || j.worker_id() != "honest") return;
                                                   (void)results->Write(SolvedResult(j, inflated));
                                                 }});
  ASSERT_TRUE(peer.Matched());
  ASSERT_TRUE(results->WaitForMatch(10s));
  ASSERT_TRUE(statuses->WaitForMatch(10s));
  bool answered = false;
  {
    const Heartbeat heartbeat(*statuses, "honest");
    answered = gateway_->WaitForLog("worker honest joined", 10s) &&
               SendUntil(*requests, Request("claims", ExampleText("ball_throw.yaml")), answers,
                         [&] { return answers.done.count("claims") > 0; });
  }
  ASSERT_TRUE(answered) << gateway_->Log();
  ASSERT_TRUE(side.WaitFinal(answers));
  const cito::ProblemDefinition problem = cito::ParseProblem(ExampleText("ball_throw.yaml"), "ball_throw.yaml");
  const double recomputed = cito::TrajectoryCost(genuine, *problem.model, problem.spec);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_NEAR(best->cost(), recomputed, 1e-9 * std::max(1.0, std::abs(recomputed))) << "claimed " << claimed;
  EXPECT_LT(best->cost(), claimed - 4.0);
}

// ---------------------------------------------------------------------------------------------
// The quadruped (issue 14) over the wire. Poisoned quadruped problems are refused naming the
// field; the planner and the gateway live on and solve a genuine one.
TEST_F(Hostile, PoisonQuadrupedProblemsAreRefusedNamingTheField) {
  domain_ = 148;
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  ASSERT_NO_FATAL_FAILURE(StartPlanner("w1"));
  RawPeer peer(Raw());
  ASSERT_TRUE(peer.Matched()) << gateway_->Log();
  auto& [raw, answers, listener, requests] = peer;
  const std::string trot = ExampleText("quadruped_trot_phases.yaml");
  auto replace_section = [&](const std::string& key, const std::string& with) {
    std::string yaml = trot;
    const size_t at = yaml.find("\n" + key + ":");
    EXPECT_NE(at, std::string::npos) << key;
    size_t end = yaml.find('\n', at + 1);
    while (end != std::string::npos && end + 1 < yaml.size() && yaml[end + 1] == ' ') end = yaml.find('\n', end + 1);
    return yaml.substr(0, at + 1) + with + (end == std::string::npos ? "" : yaml.substr(end));
  };
  const std::map<std::string, std::string> poisons{
      {"parameters.mass", "model: quadruped\nparameters: {mass: -1}"},
      {"parameters.inertia", "model: quadruped\nparameters: {inertia: [1, 1, 1, 2, 0, 0]}"},
      {"initial.feet[0]",
       "initial: {base: [0.0, 0.0, 0.45], feet: [[0.34, 0.19, 0.2], [0.34, -0.19, 0], [-0.34, 0.19, 0], [-0.34, -0.19, 0]]}"},
      {"horizon.steps", "horizon: {steps: 100000, dt: 0.05}"},
      {"parameters.nominal_feet", "model: quadruped\nparameters: {nominal_feet: [[.nan, 0.19, -0.42], [0.34, -0.19, -0.42], "
                                  "[-0.34, 0.19, -0.42], [-0.34, -0.19, -0.42]]}"}};
  for (const auto& [field, section] : poisons) {
    SCOPED_TRACE(field);
    const std::string key = section.substr(0, section.find(':'));
    const auto r = Request("poison-" + field, replace_section(key, section));
    ASSERT_TRUE(SendUntil(*requests, r, answers, [&] { return answers.errors.count(r.request_id()) > 0; }));
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.errors[r.request_id()].field().rfind("problem_yaml: " + field, 0), 0u)
        << answers.errors[r.request_id()].field() << ": " << answers.errors[r.request_id()].message();
  }
  const std::string good = "good";
  ASSERT_TRUE(SendUntil(*requests, Request(good, trot), answers, [&] { return answers.done.count(good) > 0; }));
  {
    std::lock_guard<std::mutex> lock(answers.m);
    EXPECT_EQ(answers.done[good].reason(), msg::DONE_ALL_FINISHED) << answers.done[good].detail();
  }
  EXPECT_TRUE(gateway_->WaitForLog("request good done: 1 of 1 variants valid, 1 pass the referee", 5s)) << gateway_->Log();
  EXPECT_TRUE(Running(*planners_["w1"])) << planners_["w1"]->Log();
  EXPECT_TRUE(Running(*gateway_)) << gateway_->Log();
}

// A registered worker (the raw participant, with its own heartbeats) answers quadruped jobs with
// forgeries of a genuine plan, each claiming its own trajectory's cost: the impulses removed (the
// base floats), a stance foot dragged 0.3 m sideways, the whole motion moved 0.5 m back (another
// start).
// The gateway's own check and task check refuse each, naming why; the genuine plan, sent for a
// fourth request, is the best plan with the gateway's cost and the referee's pass.
TEST_F(Hostile, ForgedQuadrupedPlansFromARegisteredWorkerAreRefused) {
  domain_ = 149;
  const fs::path file = dir_ / "trot.json";
  Process solve({FOOTFALL_SOLVE, "--problem", std::string(FOOTFALL_EXAMPLES) + "/quadruped_trot_phases.yaml", "--out",
                 file.string(), "--quiet"},
                dir_ / "solve.log");
  ASSERT_EQ(solve.Wait(), 0) << solve.Log();
  const cito::Plan genuine = cito::ReadPlanFile(file);
  ASSERT_TRUE(genuine.check.valid);
  std::map<std::string, cito::Plan> plans{{"floats", genuine}, {"drags", genuine}, {"elsewhere", genuine},
                                          {"genuine", genuine}};
  for (auto& k : plans["floats"].trajectory)
    for (auto& F : k.contact_impulse) F.setZero();
  for (size_t k = 20; k < plans["drags"].trajectory.size(); ++k) plans["drags"].trajectory[k].q[7] += 0.3;  // LF's y
  for (auto& k : plans["elsewhere"].trajectory)
    for (int j : {0, 6, 9, 12, 15}) k.q[j] -= 0.5;  // base and feet x
  const cito::ProblemDefinition problem =
      cito::ParseProblem(ExampleText("quadruped_trot_phases.yaml"), "quadruped_trot_phases.yaml");
  // Each forgery claims its own trajectory's cost: the checks, not the claim, must catch it.
  for (auto& [name, plan] : plans) plan.cost = cito::CheckTaskOf(problem, plan).cost;
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  RawPeer peer(Raw());
  auto& [raw, answers, listener, requests] = peer;
  std::mutex m;
  std::map<std::string, msg::BestPlan> best;  // (m) by request id
  auto best_reader = services::MakeReader<msg::BestPlan>(raw, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
                                                             std::lock_guard<std::mutex> lock(m);
                                                             best[b.request_id()] = b;
                                                           }});
  auto results = services::MakeWriter<msg::JobResult>(raw);
  auto statuses = services::MakeWriter<msg::WorkerStatus>(raw);
  auto worker = services::MakeReader<msg::Job>(raw, {.on_sample = [&](const msg::Job& j, const auto&) {
                                                   const auto plan = plans.find(j.request_id());
                                                   if (j.worker_id() != "evil" || plan == plans.end()) return;
                                                   (void)results->Write(SolvedResult(j, plan->second));
                                                 }});
  ASSERT_TRUE(peer.Matched());
  ASSERT_TRUE(results->WaitForMatch(10s));
  ASSERT_TRUE(statuses->WaitForMatch(10s));
  bool answered = false;
  {
    const Heartbeat heartbeat(*statuses, "evil");
    answered = gateway_->WaitForLog("worker evil joined", 10s);
    for (const char* id : {"floats", "drags", "elsewhere", "genuine"})
      answered = answered && SendUntil(*requests, Request(id, ExampleText("quadruped_trot_phases.yaml")), answers,
                                       [&] { return answers.done.count(id) > 0; });
  }
  ASSERT_TRUE(answered) << gateway_->Log();
  const std::string log = gateway_->Log();
  // The gateway's lines about job <id>/0 from evil.
  auto lines_of = [&](const std::string& id) {
    std::string out;
    std::istringstream in(log);
    for (std::string line; std::getline(in, line);)
      if (line.find("job " + id + "/") != std::string::npos && line.find("from evil") != std::string::npos) out += line + "\n";
    return out;
  };
  const std::string floats = lines_of("floats"), drags = lines_of("drags"), elsewhere = lines_of("elsewhere");
  EXPECT_NE(floats.find("(not valid,"), std::string::npos) << floats;  // dynamics: no impulse holds it up
  EXPECT_EQ(floats.find("does not meet the request"), std::string::npos) << floats;
  EXPECT_NE(drags.find("(not valid,"), std::string::npos) << drags;
  EXPECT_NE(drags.find("contact.max_foot_speed: foot LF"), std::string::npos) << drags;
  EXPECT_NE(elsewhere.find("does not meet the request: initial.base[0] (x)"), std::string::npos) << elsewhere;
  EXPECT_NE(lines_of("genuine").find("(valid,"), std::string::npos) << log;
  ASSERT_TRUE(answers.Wait(
      [&] {
        std::lock_guard<std::mutex> best_lock(m);
        return best.count("genuine") > 0 && best["genuine"].final_plan();
      },
      5s))
      << log;
  std::lock_guard<std::mutex> lock(m);
  for (const char* forged : {"floats", "drags", "elsewhere"}) {
    SCOPED_TRACE(forged);
    if (best.count(forged)) {
      EXPECT_FALSE(best[forged].check().valid());
    }
  }
  ASSERT_EQ(best.count("genuine"), 1u) << log;
  EXPECT_TRUE(best["genuine"].check().valid());
  EXPECT_EQ(best["genuine"].referee().verdict(), msg::REFEREE_PASS) << best["genuine"].referee().reason();
  const double cost = cito::CheckTaskOf(problem, genuine).cost;
  EXPECT_NEAR(best["genuine"].cost(), cost, 1e-9 * std::max(1.0, std::abs(cost)));
}
