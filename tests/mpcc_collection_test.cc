// The MPCC collection (mpcc_collection/): every strategy x backend, real solves.
//  - never `solved`/`acceptable` at a point whose natural residual exceeds 1e-6 (recomputed here);
//  - a success status only at a known optimum or known local minimizer (else "wrong");
//  - stationarity types at known points equal the hand-derived ones, with Ipopt and NLopt
//    solving the TNLP;
//  - both ways of stating a pair give the same answer.
#include <gtest/gtest.h>

#include "strategy_cases.h"

#include <cstdio>

#include "footfall/cito/mpcc/complementarity.h"
#include "footfall/cito/mpcc/stationarity.h"
#include "mpcc_collection/mpcc_collection.h"

using namespace footfall::cito;
using namespace footfall::cito::collection;

namespace {

using Case = testing_cases::StrategyCase;

MpccResult SolveProblem(const CollectionProblem& p, const Case& c, bool pairs_on_functions = false) {
  Mpcc m = p.build(pairs_on_functions);
  auto solver = MakeSolver(c.solver);
  PrimalDual start;
  start.x = p.start;  // the user's own variables; the strategy fills the slacks
  return MakeStrategy(c.method)->Solve(m, *solver, start, SolverOptions{});
}

class CollectionTest : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST(Collection, HasAtLeastTwentyProblems) { EXPECT_GE(Problems().size(), 20u); }

TEST_P(CollectionTest, NeverSolvedWhereComplementarityFails) {
  int counts[4] = {0, 0, 0, 0};
  for (const auto& p : Problems()) {
    SCOPED_TRACE(p.name);
    const MpccResult r = SolveProblem(p, GetParam());
    const Mpcc m = p.build(false);
    // Recompute at the returned point, independently of the result's own numbers.
    Mpcc lifted = p.build(false);
    const ComplementarityMeasure cm = lifted.Measure(r.solution.x.data());
    const double cviol = lifted.nlp().ConstraintViolation(r.solution.x.data());
    const Outcome o = Classify(p, Succeeded(r.status), lifted.nlp().Cost(r.solution.x.data()), cm.natural_residual, cviol);
    ++counts[static_cast<int>(o)];
    if (Succeeded(r.status)) {
      EXPECT_LE(cm.natural_residual, 1e-6) << ToString(r.status) << ": " << r.message;
      EXPECT_LE(cviol, 1e-6) << r.message;
      EXPECT_NE(o, Outcome::kWrong) << "f = " << r.objective << " (known optimum " << p.f_global << "), "
                                    << ToString(r.status) << ": " << r.message;
      EXPECT_NEAR(r.complementarity_violation, cm.natural_residual, 1e-12);
    } else {
      EXPECT_FALSE(r.message.empty());
    }
    // At the known global minimizer the reported type is the hand-derived one.
    if (Succeeded(r.status) && o == Outcome::kOptimal && r.stationarity.type != StationarityType::kUndecided) {
      const Eigen::VectorXd xs = m.ExpandUserStart(p.solution.x);
      if ((r.solution.x - xs).cwiseAbs().maxCoeff() < 1e-4) {
        EXPECT_EQ(ToString(r.stationarity.type), ToString(p.solution.type)) << r.stationarity.detail;
        EXPECT_EQ(r.stationarity.multipliers_unique, p.solution.multipliers_unique);
      }
    }
  }
  std::printf("%s/%s: optimal %d, local %d, wrong %d, failed %d\n", ToString(GetParam().method).c_str(),
              GetParam().solver.c_str(), counts[0], counts[1], counts[2], counts[3]);
  // Ipopt with the endgame reaches the known optimum on most of the set.
  if (GetParam().solver == "ipopt") {
    EXPECT_GE(counts[0], 18);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllStrategies, CollectionTest,
    testing_cases::AllStrategyCases(), testing_cases::StrategyCaseName);

TEST(CollectionStationarity, KnownPointsHaveTheirHandDerivedTypes) {
  for (const std::string backend : {"ipopt", "nlopt"}) {
    auto solver = MakeSolver(backend);
    for (const auto& p : Problems()) {
      std::vector<KnownPoint> points = p.other_points;
      points.insert(points.begin(), p.solution);
      for (const auto& kp : points) {
        SCOPED_TRACE(p.name + " with " + backend);
        const Mpcc m = p.build(false);
        const StationarityReport rep = AnalyzeStationarity(m, m.ExpandUserStart(kp.x), *solver);
        ASSERT_TRUE(rep.tnlp_solved) << rep.detail;
        EXPECT_EQ(ToString(rep.type), ToString(kp.type)) << rep.detail;
        EXPECT_EQ(rep.method, "multiplier set");
        EXPECT_EQ(rep.multipliers_unique, kp.multipliers_unique) << rep.detail;
      }
    }
  }
}

TEST(CollectionStationarity, SolverMultipliersAloneUnderstateScholtes4) {
  // Ipopt's one multiplier vector at scholtes4's origin is the central one, mu = (1/2, 1/2),
  // nu = (-1, -1): C. Over the multiplier set the point is M (mu1 = 1/4).
  const auto& p = *std::find_if(Problems().begin(), Problems().end(), [](const auto& q) { return q.name == "scholtes4"; });
  const Mpcc m = p.build(false);
  auto ipopt = MakeIpoptSolver();
  StationarityOptions one_vector;
  one_vector.max_dense_variables = 0;  // force the solver-multiplier path
  const StationarityReport weak = AnalyzeStationarity(m, m.ExpandUserStart(p.solution.x), *ipopt, one_vector);
  const StationarityReport full = AnalyzeStationarity(m, m.ExpandUserStart(p.solution.x), *ipopt);
  EXPECT_EQ(weak.method, "solver multipliers");
  EXPECT_EQ(ToString(full.type), "M");
  EXPECT_GT(static_cast<int>(weak.type), static_cast<int>(full.type)) << ToString(weak.type);
  EXPECT_FALSE(full.multipliers_unique);
}

TEST(CollectionApi, BothWaysOfStatingAPairGiveTheSameAnswer) {
  for (const auto& p : Problems()) {
    const Mpcc on_variables = p.build(false), on_functions = p.build(true);
    if (on_variables.nlp().num_variables() == on_functions.nlp().num_variables()) continue;  // one way only
    SCOPED_TRACE(p.name);
    for (const auto method : {ComplementarityMethod::kRelaxation, ComplementarityMethod::kFischerBurmeister}) {
      const MpccResult a = SolveProblem(p, {method, "ipopt"}, false);
      const MpccResult b = SolveProblem(p, {method, "ipopt"}, true);
      EXPECT_EQ(ToString(a.status), ToString(b.status)) << a.message << " | " << b.message;
      EXPECT_NEAR(a.objective, b.objective, 1e-6 * (1.0 + std::abs(a.objective)));
    }
  }
}

TEST(CollectionApi, FischerBurmeisterReachesTheBiactiveSolution) {
  // kth1's solution is the biactive origin; FB's path stops at a = b = sigma / sqrt(2) = 7.1e-4,
  // and the endgame's TNLP puts both exactly at 0.
  const auto& p = Problems().front();
  ASSERT_EQ(p.name, "kth1");
  const MpccResult r = SolveProblem(p, {ComplementarityMethod::kFischerBurmeister, "ipopt"});
  ASSERT_EQ(ToString(r.status), "solved") << r.message;
  EXPECT_TRUE(r.endgame.accepted) << r.endgame.reason;
  EXPECT_LE(r.complementarity.natural_residual, 1e-9);
  EXPECT_LE(r.solution.x.cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_GT(r.stages.back().complementarity, 1e-4);  // the homotopy alone was not complementary
  EXPECT_EQ(ToString(r.stationarity.type), "S");
}

TEST(CollectionApi, WholeSolveTimeLimit) {
  ContinuationOptions o;
  o.time_limit_s = 1e-9;
  Mpcc m = Problems().front().build(false);
  auto ipopt = MakeIpoptSolver();
  PrimalDual start;
  start.x = Problems().front().start;
  const MpccResult r = ComplementarityRelaxation(o).Solve(m, *ipopt, start, SolverOptions{});
  EXPECT_EQ(ToString(r.status), "max_iter");
  EXPECT_NE(r.message.find("time limit"), std::string::npos) << r.message;
}

TEST(CollectionApi, FullAndUserStartsAgree) {
  const auto& p = *std::find_if(Problems().begin(), Problems().end(), [](const auto& q) { return q.name == "gauvin"; });
  Mpcc m = p.build(false);
  auto ipopt = MakeIpoptSolver();
  PrimalDual user, full;
  user.x = p.start;
  full.x = m.ExpandUserStart(p.start);
  EXPECT_GT(full.x.size(), user.x.size());
  const MpccResult a = MakeStrategy(ComplementarityMethod::kRelaxation)->Solve(m, *ipopt, user, SolverOptions{});
  const MpccResult b = MakeStrategy(ComplementarityMethod::kRelaxation)->Solve(m, *ipopt, full, SolverOptions{});
  EXPECT_EQ(ToString(a.status), ToString(b.status));
  EXPECT_NEAR(a.objective, b.objective, 1e-9);
  PrimalDual wrong;
  wrong.x = Eigen::VectorXd::Zero(1);
  const MpccResult c = MakeStrategy(ComplementarityMethod::kRelaxation)->Solve(m, *ipopt, wrong, SolverOptions{});
  EXPECT_EQ(ToString(c.status), "error");
  EXPECT_NE(c.message.find("user variables"), std::string::npos) << c.message;
}
