// The gateway's decisions without DDS: portfolio expansion, best-plan choice,
// worker bookkeeping with dead-worker requeue.
#include <gtest/gtest.h>

#include <set>

#include "footfall/gateway/portfolio.h"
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
