// Known answers for the chapter's MPCC exercises (59.3b, 59.3.5a) with every
// complementarity strategy and both backends, and the stationarity analysis.
#include <gtest/gtest.h>

#include "strategy_cases.h"

#include <cmath>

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

// sum_i (v_i - t_i)^2 over (x0, x1, x2, y), t = (3, 0, 1, 1), and the identity over two variables:
// functors for the bound tests.
struct DistanceToTargets {
  static constexpr int kMaxVars = 4;
  template <class T>
  void operator()(const T* v, T* out) const {
    const double t[] = {3.0, 0.0, 1.0, 1.0};
    out[0] = T(0.0);
    for (int i = 0; i < 4; ++i) out[0] += (v[i] - t[i]) * (v[i] - t[i]);
  }
};
struct Identity2 {
  static constexpr bool kAffine = true;
  static constexpr int kMaxVars = 2;
  template <class T>
  void operator()(const T* v, T* out) const {
    out[0] = v[0];
    out[1] = v[1];
  }
};

// min sum_i (x_i - t_i)^2 + (y - 1)^2, t = (3, 0, 1), with one bound pair per element of x:
// -1 <= x0 <= 2, x1 >= 0.5, x2 <= 0.25, one bound pair per row of the block (x1, x2):
// x1 >= 0.6, x2 <= 0.2, and 0 <= x0 ⊥ y >= 0. The branch x0 = 0 costs 9 + ...; the optimum is
// x = (2, 0.6, 0.2), y = 0, f = 1 + 0.36 + 0.64 + 1 = 3.
Mpcc PerElementBoundsProblem() {
  Mpcc m;
  Problem& nlp = m.nlp();
  const int x = nlp.AddVariableSet("x", Eigen::Vector3d(-1.0, 0.5, -kInf), Eigen::Vector3d(2.0, kInf, 0.25),
                                   Eigen::Vector3d(1.5, 1.0, 0.0));
  const int y = nlp.AddVariableSet("y", 1, -kInf, kInf, 0.2);
  nlp.AddCost(MakeAutoDiff("distance", 1, {x, x + 1, x + 2, y}, DistanceToTargets{}));
  nlp.AddConstraint(MakeAutoDiff("x12", 2, {x + 1, x + 2}, Identity2{}), Eigen::Vector2d(0.6, -kInf),
                    Eigen::Vector2d(kInf, 0.2));
  m.AddComplementarity("x0_y", x, y);
  return m;
}

class PerElementBoundsTest : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(PerElementBoundsTest, EachElementAndRowKeepsItsOwnBounds) {
  Mpcc m = PerElementBoundsProblem();
  EXPECT_EQ(m.nlp().x_lower()[0], 0.0);  // tightened by the pair
  EXPECT_EQ(m.nlp().x_upper()[0], 2.0);
  auto solver = MakeSolver(GetParam().solver);
  PrimalDual start;
  start.x = m.nlp().x_initial();
  const MpccResult r = MakeStrategy(GetParam().method)->Solve(m, *solver, start, SolverOptions{});
  ASSERT_TRUE(Succeeded(r.status)) << r.message;
  EXPECT_NEAR(r.objective, 3.0, 1e-5);
  EXPECT_NEAR(r.solution.x[0], 2.0, 1e-5);
  EXPECT_NEAR(r.solution.x[1], 0.6, 1e-5);
  EXPECT_NEAR(r.solution.x[2], 0.2, 1e-5);
  EXPECT_NEAR(r.solution.x[3], 0.0, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(AllStrategies, PerElementBoundsTest, testing_cases::AllStrategyCases(),
                         testing_cases::StrategyCaseName);

TEST(PerElementBounds, ErrorsNameTheSetAndElement) {
  Problem nlp;
  const auto message = [&](auto&& add) -> std::string {
    try {
      add();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message([&] { nlp.AddVariableSet("q", Eigen::Vector2d(0.0, 1.0), Eigen::Vector3d::Zero()); }),
            "variable set q: 2 lower bounds, 3 upper bounds, 0 start values");
  EXPECT_EQ(message([&] { nlp.AddVariableSet("q", Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(1.0, 0.5)); }),
            "variable set q[1]: lower bound 1 > upper bound 0.5");
  EXPECT_EQ(message([&] { nlp.AddVariableSet("q", 2, 1.0, 0.0); }),
            "variable set q[0]: lower bound 1 > upper bound 0");
  EXPECT_EQ(message([&] {
              nlp.AddVariableSet("v", Eigen::Vector2d(0.0, std::nan("")), Eigen::Vector2d(1.0, 1.0));
            }),
            "variable set v[1]: bound is NaN");
  EXPECT_EQ(nlp.num_variables(), 0);  // a rejected set adds nothing
  const int v = nlp.AddVariableSet("v", Eigen::Vector2d(0.0, -kInf), Eigen::Vector2d(1.0, kInf));
  EXPECT_EQ(message([&] {
              nlp.AddConstraint(MakeAutoDiff("c", 2, {v, v + 1}, Identity2{}), Eigen::Vector2d(0.0, 2.0),
                                Eigen::Vector2d(1.0, 1.0));
            }),
            "constraint c[1]: lower bound 2 > upper bound 1");
  EXPECT_EQ(nlp.num_constraints(), 0);
}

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
