// Tests of the NLopt (dense) backend on small NLPs with known answers,
// cross-checked against the Ipopt backend.
#include <gtest/gtest.h>

// Eigen/Core first: footfall/cito/nlp/autodiff.h includes unsupported/Eigen/AutoDiff
// before Eigen/Core and is not self-contained.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "footfall/cito/nlp/local_function.h"
#include "footfall/cito/nlp/problem.h"
#include "footfall/cito/nlp/solver.h"

namespace footfall::cito {
namespace {

const std::vector<std::string> kAlgorithms = {"slsqp", "auglag"};

// ---- Hock–Schittkowski 71 (the Ipopt example) ----
//   min x0 x3 (x0 + x1 + x2) + x2
//   s.t. x0 x1 x2 x3 >= 25,  x0^2 + x1^2 + x2^2 + x3^2 = 40,  1 <= x <= 5
struct Hs071Objective {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  }
};
struct Hs071Product {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] * x[1] * x[2] * x[3];
  }
};
struct Hs071Sphere {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  }
};

Problem MakeHs071() {
  Problem p;
  p.AddVariableSet("x", 4, 1.0, 5.0);
  p.AddCost(MakeAutoDiff("hs071_cost", 1, {0, 1, 2, 3}, Hs071Objective{}));
  p.AddConstraint(MakeAutoDiff("product", 1, {0, 1, 2, 3}, Hs071Product{}), 25.0, kInf);
  p.AddConstraint(MakeAutoDiff("sphere", 1, {0, 1, 2, 3}, Hs071Sphere{}), 40.0, 40.0);
  p.Finalize();
  return p;
}

PrimalDual Hs071Start() {
  PrimalDual s;
  s.x = Eigen::Vector4d(1.0, 5.0, 5.0, 1.0);
  return s;
}

const Eigen::Vector4d kHs071X(1.00000000, 4.74299963, 3.82114998, 1.37940829);
constexpr double kHs071F = 17.0140173;

SolverOptions Options(const std::string& algorithm) {
  SolverOptions o;
  o.nlopt_algorithm = algorithm;
  o.max_iterations = 20000;
  return o;
}

TEST(NloptSolver, NameAndFactory) {
  EXPECT_EQ(MakeNloptSolver()->name(), "nlopt");
  EXPECT_EQ(MakeSolver("nlopt")->name(), "nlopt");
}

TEST(NloptSolver, Hs071) {
  const Problem p = MakeHs071();
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    int calls = 0;
    auto solver = MakeNloptSolver();
    const SolveResult r = solver->Solve(p, Hs071Start(), Options(alg), [&](const IterationInfo& info) {
      ++calls;
      EXPECT_EQ(info.iteration, calls);
      EXPECT_NE(info.x, nullptr);
      EXPECT_EQ(info.dual_infeasibility, 0.0);
      return true;
    });
    ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
    ASSERT_EQ(r.solution.x.size(), 4);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.solution.x[i], kHs071X[i], 1e-4) << "x" << i;
    EXPECT_NEAR(r.objective, kHs071F, 1e-4);
    EXPECT_LE(r.constraint_violation, 1e-7);
    EXPECT_EQ(r.iterations, calls);  // one callback per objective evaluation
    EXPECT_GT(r.iterations, 0);
    EXPECT_GE(r.solve_time_s, 0.0);
    EXPECT_FALSE(r.solution.has_duals());
    EXPECT_EQ(r.solution.z_lower.size(), 0);
    EXPECT_EQ(r.solution.z_upper.size(), 0);
  }
}

TEST(NloptSolver, Hs071AgreesWithIpopt) {
  const Problem p = MakeHs071();
  SolverOptions io;
  io.tolerance = 1e-10;
  const SolveResult ri = MakeIpoptSolver()->Solve(p, Hs071Start(), io, nullptr);
  ASSERT_EQ(ri.status, SolveStatus::kSolved) << ri.message;
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    const SolveResult rn = MakeNloptSolver()->Solve(p, Hs071Start(), Options(alg), nullptr);
    ASSERT_EQ(rn.status, SolveStatus::kSolved) << rn.message;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(rn.solution.x[i], ri.solution.x[i], 1e-6) << "x" << i;
    EXPECT_NEAR(rn.objective, ri.objective, 1e-6);
  }
}

// ---- Equality-constrained quadratic ----
//   min (x0-1)^2 + (x1-2)^2 + (x2-3)^2   s.t.  x0 + x1 + x2 = 0,  x0 - x2 = 1
// Projection of a = (1,2,3) onto {A x = b}: x = a - A^T (A A^T)^{-1} (A a - b).
// A A^T = diag(3, 2), A a - b = (6, -3): lambda = (2, -1.5), x = (1-2+1.5, 2-2, 3-2-1.5)
//   = (0.5, 0, -0.5), f = 0.25 + 4 + 12.25 = 16.5.
struct DistanceCost {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = (x[0] - 1.0) * (x[0] - 1.0) + (x[1] - 2.0) * (x[1] - 2.0) + (x[2] - 3.0) * (x[2] - 3.0);
  }
};
struct LinearEqualities {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] + x[1] + x[2];
    y[1] = x[0] - x[2];
  }
};

TEST(NloptSolver, EqualityConstrainedQuadratic) {
  Problem p;
  p.AddVariableSet("x", 3);  // unbounded: exercises the +-HUGE_VAL mapping
  p.AddCost(MakeAutoDiff("dist", 1, {0, 1, 2}, DistanceCost{}));
  p.AddConstraint(MakeAutoDiff("lin", 2, {0, 1, 2}, LinearEqualities{}), Eigen::Vector2d(0.0, 1.0),
                  Eigen::Vector2d(0.0, 1.0));
  p.Finalize();
  const Eigen::Vector3d expected(0.5, 0.0, -0.5);
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    PrimalDual start;
    start.x = Eigen::Vector3d(3.0, -2.0, 7.0);
    const SolveResult r = MakeNloptSolver()->Solve(p, start, Options(alg), nullptr);
    ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.solution.x[i], expected[i], 1e-6) << "x" << i;
    EXPECT_NEAR(r.objective, 16.5, 1e-6);
    EXPECT_LE(r.constraint_violation, 1e-7);
  }
}

// Active bound + inequality: min (x0-2)^2 + (x1-2)^2  s.t. x0 + x1 <= 2, x1 <= 0.5 (bound).
// Solution (1.5, 0.5), f = 0.25 + 2.25 = 2.5. Start outside the bounds (clipped).
struct TwoDistance {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = (x[0] - 2.0) * (x[0] - 2.0) + (x[1] - 2.0) * (x[1] - 2.0);
  }
};
struct Sum2 {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] + x[1];
  }
};

TEST(NloptSolver, InequalityAndBoundsWithStartOutsideBounds) {
  Problem p;
  p.AddVariableSet("a", 1);
  p.AddVariableSet("b", 1, -kInf, 0.5);
  p.AddCost(MakeAutoDiff("dist", 1, {0, 1}, TwoDistance{}));
  p.AddConstraint(MakeAutoDiff("sum", 1, {0, 1}, Sum2{}), -kInf, 2.0);
  p.Finalize();
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    PrimalDual start;
    start.x = Eigen::Vector2d(0.0, 10.0);
    bool first = true;
    const SolveResult r =
        MakeNloptSolver()->Solve(p, start, Options(alg), [&](const IterationInfo& info) {
          if (first) {
            EXPECT_LE(info.x[1], 0.5);  // clipped start
          }
          first = false;
          return true;
        });
    ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
    EXPECT_NEAR(r.solution.x[0], 1.5, 1e-5);
    EXPECT_NEAR(r.solution.x[1], 0.5, 1e-5);
    EXPECT_NEAR(r.objective, 2.5, 1e-5);
  }
}

TEST(NloptSolver, CancelledThroughCallback) {
  const Problem p = MakeHs071();
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    int calls = 0;
    const SolveResult r =
        MakeNloptSolver()->Solve(p, Hs071Start(), Options(alg), [&](const IterationInfo& info) {
          ++calls;
          return info.iteration < 3;
        });
    EXPECT_EQ(r.status, SolveStatus::kError);
    EXPECT_EQ(r.message, "cancelled");
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(r.iterations, 3);
    EXPECT_EQ(r.solution.x.size(), 4);
  }
}

// x >= 1 and x <= 0, both as constraint rows (not bounds).
struct Identity {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0];
  }
};
struct Square {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = x[0] * x[0];
  }
};

TEST(NloptSolver, InfeasibleIsNotSolved) {
  Problem p;
  p.AddVariableSet("x", 1, -10.0, 10.0, 0.5);
  p.AddCost(MakeAutoDiff("sq", 1, {0}, Square{}));
  p.AddConstraint(MakeAutoDiff("ge1", 1, {0}, Identity{}), 1.0, kInf);
  p.AddConstraint(MakeAutoDiff("le0", 1, {0}, Identity{}), -kInf, 0.0);
  p.Finalize();
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    SolverOptions o = Options(alg);
    o.max_iterations = 2000;
    const SolveResult r = MakeNloptSolver()->Solve(p, PrimalDual{}, o, nullptr);
    EXPECT_NE(r.status, SolveStatus::kSolved) << ToString(r.status) << ": " << r.message;
    EXPECT_NE(r.status, SolveStatus::kAcceptable) << r.message;
    EXPECT_GE(r.constraint_violation, 0.4);
  }
}

TEST(NloptSolver, MaxEvaluations) {
  const Problem p = MakeHs071();
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    SolverOptions o = Options(alg);
    o.max_iterations = 2;
    const SolveResult r = MakeNloptSolver()->Solve(p, Hs071Start(), o, nullptr);
    EXPECT_EQ(r.status, SolveStatus::kMaxIter) << r.message;
    EXPECT_LE(r.iterations, 2);
  }
}

TEST(NloptSolver, UnknownAlgorithmIsError) {
  const Problem p = MakeHs071();
  SolverOptions o;
  o.nlopt_algorithm = "cobyla-ish";
  const SolveResult r = MakeNloptSolver()->Solve(p, Hs071Start(), o, nullptr);
  EXPECT_EQ(r.status, SolveStatus::kError);
  EXPECT_NE(r.message.find("cobyla-ish"), std::string::npos) << r.message;
}

TEST(NloptSolver, RejectsLargeProblems) {
  Problem p;
  p.AddVariableSet("x", 2001);
  p.AddCost(MakeAutoDiff("sq", 1, {0}, Square{}));
  p.Finalize();
  const SolveResult r = MakeNloptSolver()->Solve(p, PrimalDual{}, SolverOptions{}, nullptr);
  EXPECT_EQ(r.status, SolveStatus::kError);
  EXPECT_NE(r.message.find("2001"), std::string::npos) << r.message;
}

TEST(NloptSolver, RejectsUnfinalizedProblem) {
  Problem p;
  p.AddVariableSet("x", 1);
  p.AddCost(MakeAutoDiff("sq", 1, {0}, Square{}));
  const SolveResult r = MakeNloptSolver()->Solve(p, PrimalDual{}, SolverOptions{}, nullptr);
  EXPECT_EQ(r.status, SolveStatus::kError);
}

// Objective that is NaN below x = 0.5: a descent step from x = 1 towards the bound -10 diverges.
struct NanBelowHalf {
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = ValueOf(x[0]) < 0.5 ? x[0] * std::nan("") : x[0];
  }
};

TEST(NloptSolver, NonFiniteObjectiveIsDiverged) {
  Problem p;
  p.AddVariableSet("x", 1, -10.0, 10.0);
  p.AddCost(MakeAutoDiff("nan", 1, {0}, NanBelowHalf{}));
  p.Finalize();
  for (const auto& alg : kAlgorithms) {
    SCOPED_TRACE(alg);
    PrimalDual start;
    start.x = Eigen::VectorXd::Constant(1, 1.0);
    const SolveResult r = MakeNloptSolver()->Solve(p, start, Options(alg), nullptr);
    EXPECT_EQ(r.status, SolveStatus::kDiverged) << r.message;
  }
}

}  // namespace
}  // namespace footfall::cito
