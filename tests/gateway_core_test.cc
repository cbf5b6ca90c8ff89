// The gateway's decisions without DDS: portfolio expansion, best-plan choice,
// worker bookkeeping with dead-worker requeue.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "footfall/cito/transcription/problem_file.h"
#include "footfall/gateway/election.h"
#include "footfall/gateway/portfolio.h"
#include "footfall/gateway/request_store.h"
#include "footfall/gateway/referee_verdict.h"
#include "footfall/gateway/selection.h"
#include "footfall/gateway/worker_registry.h"

using namespace footfall::gateway;
using namespace std::chrono_literals;

TEST(Portfolio, ColdOnlyCoversEveryStrategyAndSeed) {
  PortfolioConfig c;
  c.seeds = 2;
  const auto v = ExpandPortfolio("r1", c, 0);
  ASSERT_EQ(v.size(), 6u);  // 3 strategies x 2 seeds
  std::set<std::string> ids;
  for (const auto& x : v) {
    ids.insert(x.job_id);
    EXPECT_EQ(x.warm_candidate, -1);
    EXPECT_EQ(x.job_id.rfind("r1/", 0), 0u);
  }
  EXPECT_EQ(ids.size(), v.size());
}

// A request with a gait (contact.phases) is also solved once without it, so the gateway weighs a
// fixed-schedule plan against a discovered one (59.9); --weigh-gaits off leaves the portfolio as is.
TEST(Portfolio, AGivenGaitIsWeighedAgainstOneDiscoveredGait) {
  PortfolioConfig c;  // relax, alm, fb
  EXPECT_FALSE(c.weigh_gaits) << "off by default: one more job per request";
  c.weigh_gaits = true;
  auto v = ExpandPortfolio("r", c, 0, 64, true);
  ASSERT_EQ(v.size(), 4u);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(v[i].discover_gait);
  EXPECT_TRUE(v[3].discover_gait);
  EXPECT_EQ(v[3].strategy, "relax");
  EXPECT_EQ(v[3].warm_candidate, -1);
  EXPECT_EQ(v[3].job_id, "r/3");
  EXPECT_EQ(ExpandPortfolio("r", c, 0, 64, false).size(), 3u);
  c.weigh_gaits = false;
  EXPECT_EQ(ExpandPortfolio("r", c, 0, 64, true).size(), 3u);
}

TEST(Portfolio, WarmCandidatesComeFirstAndAreNotReseeded) {
  PortfolioConfig c;
  c.strategies = {"relax"};
  c.seeds = 3;
  const auto v = ExpandPortfolio("r", c, 2);
  ASSERT_EQ(v.size(), 5u);  // 2 warm + 3 cold seeds
  EXPECT_EQ(v[0].warm_candidate, 0);
  EXPECT_EQ(v[1].warm_candidate, 1);
  for (size_t i = 2; i < v.size(); ++i) EXPECT_EQ(v[i].warm_candidate, -1);
}

TEST(Portfolio, WarmCandidatesUseTheFirstStrategyAndAreCapped) {
  PortfolioConfig c;  // relax, alm, fb on ipopt
  c.max_warm_candidates = 2;
  const auto v = ExpandPortfolio("r", c, 4);
  ASSERT_EQ(v.size(), 5u);  // 2 warm (capped) + 3 cold strategies
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(v[i].warm_candidate, i);
    EXPECT_EQ(v[i].strategy, "relax");
  }
  EXPECT_EQ(v[2].strategy, "relax");
  EXPECT_EQ(v[3].strategy, "alm");
  EXPECT_EQ(v[4].strategy, "fb");
  c.cold_start = false;
  EXPECT_EQ(ExpandPortfolio("r", c, 4).size(), 2u);
  EXPECT_EQ(ExpandPortfolio("r", c, 0).size(), 3u);  // nothing warm: cold anyway
}

namespace {
Candidate Make(const std::string& id, double cost, double time, bool valid, std::string status = "solved") {
  Candidate c;
  c.job_id = id;
  c.plan.status = status;
  c.plan.cost = cost;
  c.cost = cost;  // the gateway's recomputation, here equal to the claim
  c.plan.solve_time_s = time;
  c.plan.check.valid = valid;
  return c;
}
}  // namespace

TEST(Selection, LowestValidCostWinsTiesGoToTheFasterSolve) {
  BestPlanSelector s;
  EXPECT_TRUE(s.Offer(Make("a", 5.0, 1.0, true)));
  EXPECT_FALSE(s.Offer(Make("b", 1.0, 1.0, false)));              // invalid: never chosen
  EXPECT_FALSE(s.Offer(Make("c", 0.5, 1.0, true, "max_iter")));   // not solved
  EXPECT_TRUE(s.Offer(Make("d", 4.0, 2.0, true)));
  EXPECT_FALSE(s.Offer(Make("e", 4.0 + 1e-12, 3.0, true)));       // tie, slower
  EXPECT_TRUE(s.Offer(Make("f", 4.0 - 1e-12, 0.5, true)));        // tie, faster
  EXPECT_EQ(s.best()->job_id, "f");
  EXPECT_EQ(s.offered(), 6);
  EXPECT_EQ(s.valid(), 4);
}

// Issue 13: the plan's claimed cost decided the best plan. A worker's objective carries the friction
// multipliers' regularization on top of the trajectory's cost, so a claim may be anywhere above it:
// only the gateway's recomputation (Candidate::cost, TrajectoryCost) may decide.
TEST(Selection, TheRecomputedCostDecidesNeverTheClaimedOne) {
  BestPlanSelector s;
  Candidate cheap_claim = Make("claims-1-costs-9", 1.0, 1.0, true);
  cheap_claim.cost = 9.0;
  Candidate dear_claim = Make("claims-50-costs-2", 50.0, 1.0, true);
  dear_claim.cost = 2.0;
  EXPECT_TRUE(s.Offer(cheap_claim));
  EXPECT_TRUE(s.Offer(dear_claim));
  EXPECT_EQ(s.best()->job_id, "claims-50-costs-2");
  Candidate unknown = Make("not-recomputed", 0.1, 0.1, true);
  unknown.cost = std::nan("");  // the trajectory's cost could not be recomputed: never chosen
  EXPECT_FALSE(s.Offer(unknown));
  EXPECT_EQ(s.valid(), 2);
}

namespace {
Candidate Judged(const std::string& id, double cost, RefereeVerdict::Kind kind, double time = 1.0) {
  Candidate c = Make(id, cost, time, true);
  c.referee.kind = kind;
  return c;
}
constexpr auto kPass = RefereeVerdict::Kind::kPass;
constexpr auto kFail = RefereeVerdict::Kind::kFail;
constexpr auto kNotRun = RefereeVerdict::Kind::kNotRun;
}  // namespace

TEST(Selection, RefereePassBeatsFailWhateverTheCost) {
  BestPlanSelector s;
  EXPECT_TRUE(s.Offer(Judged("cheap-fail", 1.0, kFail)));
  EXPECT_TRUE(s.Offer(Judged("dear-pass", 100.0, kPass)));   // a pass beats a fail 100 times cheaper
  EXPECT_FALSE(s.Offer(Judged("cheaper-fail", 0.5, kFail)));  // a fail never displaces a pass
  EXPECT_FALSE(s.Offer(Judged("not-run", 0.5, kNotRun)));     // nor does an unjudged plan
  EXPECT_EQ(s.best()->job_id, "dear-pass");
  // Among passes the cost decides, as before.
  EXPECT_FALSE(s.Offer(Judged("dearer-pass", 150.0, kPass)));
  EXPECT_TRUE(s.Offer(Judged("cheaper-pass", 50.0, kPass)));
  EXPECT_EQ(s.best()->job_id, "cheaper-pass");
  // An invalid plan (CheckPlan) is never chosen, even with a pass.
  Candidate invalid = Judged("invalid-pass", 1.0, kPass);
  invalid.plan.check.valid = false;
  EXPECT_FALSE(s.Offer(std::move(invalid)));
  EXPECT_EQ(s.offered(), 7);
  EXPECT_EQ(s.valid(), 6);
  EXPECT_EQ(s.passed(), 3);
}

TEST(Selection, AmongFailsTheCheapestWinsAndNotRunRanksBetween) {
  BestPlanSelector s;
  EXPECT_TRUE(s.Offer(Judged("fail-5", 5.0, kFail)));
  EXPECT_TRUE(s.Offer(Judged("fail-3", 3.0, kFail)));  // nothing passes: the best failing plan by cost
  EXPECT_FALSE(s.Offer(Judged("fail-4", 4.0, kFail)));
  EXPECT_EQ(s.best()->job_id, "fail-3");
  EXPECT_EQ(s.passed(), 0);
  EXPECT_TRUE(s.Offer(Judged("not-run-9", 9.0, kNotRun)));  // unjudged may still pass: above a fail
  EXPECT_TRUE(s.Offer(Judged("pass-20", 20.0, kPass)));
  EXPECT_EQ(s.best()->job_id, "pass-20");
}

TEST(Selection, VerificationOffKeepsTheOldOrder) {
  // --verify off: every verdict is not_run, so cost and solve time alone decide.
  BestPlanSelector s;
  EXPECT_TRUE(s.Offer(Judged("a", 5.0, kNotRun, 1.0)));
  EXPECT_TRUE(s.Offer(Judged("b", 4.0, kNotRun, 2.0)));
  EXPECT_FALSE(s.Offer(Judged("c", 4.0 + 1e-12, kNotRun, 3.0)));
  EXPECT_TRUE(s.Offer(Judged("d", 4.0 - 1e-12, kNotRun, 0.5)));
  EXPECT_EQ(s.best()->job_id, "d");
}

TEST(RefereeVerdict, WordsRoundTripAndReasonsAreBounded) {
  for (auto k : {kPass, kFail, kNotRun}) EXPECT_EQ(VerdictKindFromString(ToString(k)), k);
  EXPECT_THROW(VerdictKindFromString("maybe"), std::invalid_argument);
  EXPECT_EQ(Bounded("short"), "short");
  const std::string long_text(1000, 'x');
  EXPECT_EQ(Bounded(long_text).size(), kMaxReasonBytes);
  EXPECT_EQ(Bounded(long_text).substr(kMaxReasonBytes - 3), "...");
  // Never cut inside a UTF-8 character: "±" is two bytes, placed across the cut.
  std::string utf8(kMaxReasonBytes - 4, 'a');
  utf8 += "\u00b1\u00b1\u00b1";
  const std::string cut = Bounded(utf8);
  EXPECT_LE(cut.size(), kMaxReasonBytes);
  EXPECT_EQ(cut.substr(cut.size() - 3), "...");
  EXPECT_NE(static_cast<unsigned char>(cut[cut.size() - 4]), 0xC2) << "a lead byte without its continuation";
}

// ---- the referee itself (MuJoCo), as the gateway runs it ----
namespace {
constexpr double kG = 9.81;
// A ball far above the ground with nothing asked of its end: free fall only.
const char* kFallingBall = R"(model: bouncing_ball
horizon: {steps: 10, dt: 0.05}
friction: {mu: 0.5}
initial: {q: [0.0, 5.0], v: [1.0, 2.0]}
)";

// Free fall from (q0, v0): exact knots, or semi-implicit Euler knots (today's transcription).
footfall::cito::Plan FreeFall(const footfall::cito::ProblemDefinition& p, bool exact) {
  footfall::cito::Plan plan;
  plan.model = p.model->name();
  plan.status = "solved";
  plan.dt = p.spec.dt;
  plan.trajectory.resize(p.spec.steps + 1);
  Eigen::Vector2d q = p.spec.q_initial, v = p.spec.v_initial;
  for (int k = 0; k <= p.spec.steps; ++k) {
    footfall::cito::Knot& kn = plan.trajectory[k];
    const double t = k * p.spec.dt;
    kn.t = t;
    kn.u = Eigen::VectorXd::Zero(p.model->nu());
    kn.lambda_n = Eigen::VectorXd::Zero(p.model->num_contacts());
    kn.lambda_t = Eigen::VectorXd::Zero(p.model->num_contacts());
    if (exact) {
      kn.q = p.spec.q_initial + t * p.spec.v_initial + Eigen::Vector2d(0, -0.5 * kG * t * t);
      kn.v = p.spec.v_initial + Eigen::Vector2d(0, -kG * t);
    } else {
      kn.q = q;
      kn.v = v;
      v.y() -= kG * p.spec.dt;
      q += p.spec.dt * v;
    }
  }
  return plan;
}
}  // namespace

TEST(RefereeVerdict, ExactFreeFallPassesEulerFreeFallFailsOnTheDefect) {
  const auto p = footfall::cito::ParseProblem(kFallingBall, "falling ball");
  const RefereeVerdict pass = JudgeWithReferee(p, FreeFall(p, true), "", {});
  EXPECT_EQ(pass.kind, kPass) << pass.reason;
  EXPECT_TRUE(pass.reason.empty()) << pass.reason;
  EXPECT_LT(pass.max_defect_m, 1e-4);
  EXPECT_TRUE(pass.task_success);
  EXPECT_GT(pass.time_s, 0.0);
  // Semi-implicit Euler at dt 0.05 is off by g dt^2 / 2 = 12 mm per step: above the 1 cm bound.
  const RefereeVerdict fail = JudgeWithReferee(p, FreeFall(p, false), "", {});
  EXPECT_EQ(fail.kind, kFail);
  EXPECT_NEAR(fail.max_defect_m, 0.5 * kG * 0.05 * 0.05, 1e-3);
  EXPECT_NE(fail.reason.find("defect: one-step position defect"), std::string::npos) << fail.reason;
  // Tracking drifts too (12 cm by t = 0.5 s), and the referee names it before the defect.
  EXPECT_EQ(fail.reason.rfind("tracking: ", 0), 0u) << fail.reason;
  // The thresholds are the gateway's (--referee-max-defect, --referee-max-base-error): loose enough,
  // the same plan passes.
  footfall::referee::RefereeOptions loose;
  loose.max_position_defect = 0.02;
  loose.max_base_error = 0.2;
  EXPECT_EQ(JudgeWithReferee(p, FreeFall(p, false), "", loose).kind, kPass);
}

TEST(RefereeVerdict, PlatformFixtureFailsWithItsReasonsTrackingFirst) {
  const auto p = footfall::cito::LoadProblemFile(std::string(FOOTFALL_FIXTURES) + "/hopper_platform_euler.yaml");
  const auto plan = footfall::cito::ReadPlanFile(std::string(FOOTFALL_FIXTURES) + "/hopper_platform_euler_relax_2026-12.json");
  const RefereeVerdict v = JudgeWithReferee(p, plan, "", {});
  EXPECT_EQ(v.kind, kFail);
  EXPECT_FALSE(v.task_success);
  EXPECT_GT(v.max_base_error_m, 0.05);
  EXPECT_GT(v.max_defect_m, 0.01);
  EXPECT_EQ(v.reason.rfind("tracking: ", 0), 0u) << v.reason;  // the task's many checks come last
  EXPECT_NE(v.reason.find("task: "), std::string::npos) << v.reason;
  EXPECT_LE(v.reason.size(), kMaxReasonBytes);
  std::printf("referee on the platform fixture (hopper, 30 steps of 0.05 s): %.0f ms\n", 1e3 * v.time_s);
}

TEST(RefereeVerdict, APlanThatDoesNotFitIsNotRunWithTheReason) {
  const auto p = footfall::cito::ParseProblem(kFallingBall, "falling ball");
  auto plan = FreeFall(p, true);
  plan.trajectory.pop_back();
  const RefereeVerdict v = JudgeWithReferee(p, plan, "", {});
  EXPECT_EQ(v.kind, kNotRun);
  EXPECT_NE(v.reason.find("referee could not run"), std::string::npos) << v.reason;
  EXPECT_NE(v.reason.find("knots"), std::string::npos) << v.reason;
}

TEST(WorkerRegistry, LeastLoadedFirstAndRequeueOfSilentWorkers) {
  WorkerRegistry r(500ms);
  const auto t0 = Clock::now();
  r.Heartbeat("w1", 1, t0);
  r.Heartbeat("w2", 2, t0);
  EXPECT_FALSE(r.PickWorker());  // one heartbeat is not enough yet
  r.Heartbeat("w1", 1, t0);
  r.Heartbeat("w2", 2, t0);
  auto a = r.PickWorker();
  ASSERT_TRUE(a);
  EXPECT_EQ(*a, "w2");  // most free slots
  r.Assign("j1", *a);
  auto b = r.PickWorker();
  ASSERT_TRUE(b);
  r.Assign("j2", *b);
  auto c = r.PickWorker();
  ASSERT_TRUE(c);
  r.Assign("j3", *c);
  EXPECT_FALSE(r.PickWorker());  // all full
  EXPECT_EQ(r.Complete("j1"), std::optional<std::string>("w2"));
  EXPECT_TRUE(r.PickWorker());

  r.Heartbeat("w2", 2, t0 + 400ms);  // w1 goes silent
  const auto orphans = r.ExpireSilent(t0 + 600ms);
  EXPECT_FALSE(r.alive("w1"));
  EXPECT_TRUE(r.alive("w2"));
  ASSERT_EQ(orphans.size(), 1u);
  EXPECT_FALSE(r.WorkerOf(orphans[0]));
  const auto gone = r.Remove("w2");
  EXPECT_EQ(gone.size(), 1u);
  EXPECT_EQ(r.size(), 0u);
}

// ---- one gateway answers (election.h) ----

TEST(Election, AStartingGatewayWaitsThenDefersToALiveActiveOne) {
  const ElectionPeer self{"b", Role::kElecting, 200, true};
  const ElectionPeer active{"a", Role::kActive, 300, true};
  EXPECT_EQ(Elect(Role::kElecting, self, {}, false), Role::kElecting);  // an active one may not be discovered yet
  EXPECT_EQ(Elect(Role::kElecting, self, {}, true), Role::kActive);
  // Even one that started later: there is one active gateway, and it stays.
  EXPECT_EQ(Elect(Role::kElecting, self, {active}, true), Role::kStandby);
  EXPECT_EQ(Elect(Role::kElecting, self, {active}, false), Role::kStandby);
  EXPECT_EQ(Elect(Role::kActive, self, {active}, true), Role::kActive);  // never steps down
}

TEST(Election, TheEarliestLiveStandbyTakesOverWhenTheActiveOneDies) {
  const ElectionPeer dead_active{"a", Role::kActive, 100, false};
  const ElectionPeer older{"b", Role::kStandby, 200, true}, self{"c", Role::kStandby, 300, true};
  EXPECT_EQ(Elect(Role::kStandby, self, {dead_active, older}, true), Role::kStandby);  // b goes first
  EXPECT_EQ(Elect(Role::kStandby, older, {dead_active, self}, true), Role::kActive);
  ElectionPeer dead_older = older;
  dead_older.alive = false;
  EXPECT_EQ(Elect(Role::kStandby, self, {dead_active, dead_older}, true), Role::kActive);
  // Equal start times: the smaller id.
  const ElectionPeer twin{"bb", Role::kStandby, 300, true};
  EXPECT_EQ(Elect(Role::kStandby, self, {twin}, true), Role::kStandby);
  EXPECT_EQ(Elect(Role::kStandby, twin, {self}, true), Role::kActive);
}

// ---- accepted requests on disk (request_store.h) ----

TEST(RequestStore, SavesLoadsAndRemovesRequestsAndNamesWhatIsWrong) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("footfall_request_store_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const RequestStore store(dir);
  StoredRequest a;
  a.request_id = "a/b";
  a.problem_yaml = "model: x\n";
  a.deadline_s = 2.5;
  a.strategies = {"relax", "alm"};
  a.received_unix_ns = 20;
  StoredRequest b = a;
  b.request_id = "a_b";  // the same file-safe spelling: another file all the same
  b.received_unix_ns = 10;
  store.Save(a);
  store.Save(b);
  EXPECT_NE(store.PathOf(a.request_id), store.PathOf(b.request_id));
  {
    std::ofstream bad(dir / "x.request");
    bad << R"({"request_id": "x", "client_id": 3})";
  }
  const RequestStore::Loaded loaded = store.LoadAll();
  ASSERT_EQ(loaded.requests.size(), 2u);
  EXPECT_EQ(loaded.requests[0].request_id, "a_b");  // in order of receipt
  EXPECT_EQ(loaded.requests[1].request_id, "a/b");
  EXPECT_EQ(loaded.requests[1].strategies, a.strategies);
  EXPECT_DOUBLE_EQ(loaded.requests[1].deadline_s, 2.5);
  ASSERT_EQ(loaded.errors.size(), 1u);
  EXPECT_NE(loaded.errors[0].find("x.request: client_id: has the wrong type"), std::string::npos) << loaded.errors[0];
  store.Remove("a/b");
  store.Remove("never-stored");
  EXPECT_EQ(store.LoadAll().requests.size(), 1u);
  EXPECT_THROW(StoredRequestFromJson(R"({"request_id": "y"})"), std::invalid_argument);
  fs::remove_all(dir);
}
