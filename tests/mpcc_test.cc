// Known answers for the chapter's MPCC exercises (59.3b, 59.3.5a) with every
// complementarity strategy and both backends, and the stationarity analysis.
#include <gtest/gtest.h>

#include "strategy_cases.h"

#include "footfall/cito/mpcc/complementarity.h"
#include "footfall/cito/models/complementarity_exercise.h"
#include "footfall/cito/mpcc/stationarity.h"

using namespace footfall::cito;

namespace {

using Case = testing_cases::StrategyCase;

class ExerciseTest : public ::testing::TestWithParam<Case> {};

MpccResult SolveExercise(const ComplementarityExercise& ex, const Case& c) {
  Mpcc m = ex.Build();
  auto solver = MakeSolver(c.solver);
  auto strategy = MakeStrategy(c.method);
  PrimalDual start;
  start.x = m.nlp().x_initial();
  return strategy->Solve(m, *solver, start, SolverOptions{});
}

}  // namespace

TEST_P(ExerciseTest, Exercise59_3b_GlobalOptimum) {
  // min (a-2)^2 + (b-3)^2, 0 <= a ⊥ b >= 0: global optimum (0, 3), cost 4.
  ComplementarityExercise ex{2.0, 3.0, 1.0, 1.0};
  MpccResult r = SolveExercise(ex, GetParam());
  ASSERT_TRUE(Succeeded(r.status)) << r.message;
  EXPECT_NEAR(r.solution.x[0], 0.0, 1e-5);
  EXPECT_NEAR(r.solution.x[1], 3.0, 1e-5);
  EXPECT_NEAR(r.objective, 4.0, 1e-5);
  EXPECT_LE(r.complementarity_violation, 1e-6);
}

TEST_P(ExerciseTest, Exercise59_3b_LocalOptimumFromTheOtherBranch) {
  // Started deep in the a-branch, the methods end at the local optimum (2, 0), cost 9:
  // CITO is local (59.3.5), which is why portfolios of starts exist.
  ComplementarityExercise ex{2.0, 3.0, 3.0, 0.01};
  MpccResult r = SolveExercise(ex, GetParam());
  ASSERT_TRUE(Succeeded(r.status)) << r.message;
  const bool global = std::abs(r.objective - 4.0) < 1e-5, local = std::abs(r.objective - 9.0) < 1e-5;
  EXPECT_TRUE(global || local) << "cost " << r.objective;
  EXPECT_LE(r.complementarity_violation, 1e-6);
}

TEST_P(ExerciseTest, Exercise59_3_5a) {
  // min (a-1)^2 + (b-1)^2: optima (1, 0) and (0, 1), cost 1.
  ComplementarityExercise ex{1.0, 1.0, 0.9, 0.3};
  MpccResult r = SolveExercise(ex, GetParam());
  ASSERT_TRUE(Succeeded(r.status)) << r.message;
  EXPECT_NEAR(r.objective, 1.0, 1e-5);
  // either optimum: one coordinate 1, the other 0
  EXPECT_NEAR(std::max(r.solution.x[0], r.solution.x[1]), 1.0, 1e-5);
  EXPECT_NEAR(std::min(r.solution.x[0], r.solution.x[1]), 0.0, 1e-5);
  EXPECT_LE(r.complementarity_violation, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    AllStrategies, ExerciseTest,
    testing_cases::AllStrategyCases(), testing_cases::StrategyCaseName);

TEST(Stationarity, OptimumOfExercise59_3_5aIsStrong) {
  Mpcc m = ComplementarityExercise{1.0, 1.0}.Build();
  auto ipopt = MakeIpoptSolver();
  StationarityReport rep = AnalyzeStationarity(m, Eigen::Vector2d(1.0, 0.0), *ipopt);
  ASSERT_TRUE(rep.tnlp_solved) << rep.detail;
  EXPECT_TRUE(rep.biactive.empty());
  EXPECT_EQ(rep.type, StationarityType::kStrong);
  EXPECT_EQ(rep.pairs[0].index_set, 'H');
}

TEST(Stationarity, OriginOfExercise59_3_5aIsClarkeNotStrong) {
  // At (0,0) both multipliers are -2 (grad f = (-2,-2)): nu_G nu_H = 4 >= 0 but
  // neither is >= 0, so C-stationary and not M or S (59.3.5b).
  Mpcc m = ComplementarityExercise{1.0, 1.0}.Build();
  auto ipopt = MakeIpoptSolver();
  StationarityReport rep = AnalyzeStationarity(m, Eigen::Vector2d(0.0, 0.0), *ipopt);
  ASSERT_TRUE(rep.tnlp_solved) << rep.detail;
  ASSERT_EQ(rep.biactive.size(), 1u);
  EXPECT_EQ(rep.type, StationarityType::kClarke);
  EXPECT_NEAR(rep.pairs[0].nu_a, -2.0, 1e-8);
  EXPECT_NEAR(rep.pairs[0].nu_b, -2.0, 1e-8);
}

TEST(Stationarity, BiactiveMinimumIsStrong) {
  // min (a+1)^2 + (b+1)^2: the optimum is the origin, biactive, nu = (2, 2) >= 0: S-stationary.
  Mpcc m = ComplementarityExercise{-1.0, -1.0}.Build();
  auto ipopt = MakeIpoptSolver();
  StationarityReport rep = AnalyzeStationarity(m, Eigen::Vector2d(0.0, 0.0), *ipopt);
  ASSERT_TRUE(rep.tnlp_solved) << rep.detail;
  ASSERT_EQ(rep.biactive.size(), 1u);
  EXPECT_EQ(rep.type, StationarityType::kStrong);
}
