// The LDL^T KKT solver against dense Eigen: solutions and inertia of random
// KKT matrices shaped like Ipopt's (x, s, c, d blocks, zero constraint
// diagonals, duplicate diagonal entries, one triangle).
#include "footfall/cito/nlp/ldl_kkt_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace footfall::cito {
namespace {

struct Kkt {
  int n = 0;
  std::vector<int> irn, icn;  // 1-based, lower triangle
  std::vector<double> val;
  Eigen::MatrixXd dense;
  void Add(int i, int j, double v) {
    if (i < j) std::swap(i, j);
    irn.push_back(i + 1);
    icn.push_back(j + 1);
    val.push_back(v);
    dense(i, j) += v;
    if (i != j) dense(j, i) += v;
  }
};

// [H + delta I, 0, Jc', Jd'; 0, S, 0, -I; Jc, 0, 0, 0; Jd, -I, 0, 0].
Kkt RandomKkt(const KktBlockSizes& b, double delta, unsigned seed, bool convex) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> col(0, b.x - 1);
  Kkt k;
  k.n = b.x + 2 * b.d + b.c;
  k.dense = Eigen::MatrixXd::Zero(k.n, k.n);
  for (int i = 0; i < b.x; ++i) {
    // Some variables without curvature, as positions in the dynamics rows.
    const double h = (i % 3 == 0) ? 0.0 : (convex ? 1.0 + std::abs(u(rng)) : 2.0 * u(rng));
    k.Add(i, i, h);
    k.Add(i, i, delta);  // Ipopt passes the perturbation as its own entry
    if (i > 0 && i % 2 == 0) k.Add(i, i - 1, 0.3 * u(rng));
  }
  const int s0 = b.x, c0 = b.x + b.d, d0 = b.x + b.d + b.c;
  for (int i = 0; i < b.d; ++i) k.Add(s0 + i, s0 + i, 0.1 + std::abs(u(rng)) * 10.0);
  for (int r = 0; r < b.c; ++r) {
    k.Add(c0 + r, c0 + r, 0.0);
    k.Add(c0 + r, r % b.x, 1.0);  // a banded part, as the time stepping has
    for (int e = 0; e < 2; ++e) k.Add(c0 + r, col(rng), u(rng));
  }
  for (int r = 0; r < b.d; ++r) {
    k.Add(d0 + r, d0 + r, 0.0);
    k.Add(d0 + r, s0 + r, -1.0);
    for (int e = 0; e < 2; ++e) k.Add(d0 + r, col(rng), u(rng));
  }
  return k;
}

int DenseNegative(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  return static_cast<int>((es.eigenvalues().array() < 0).count());
}

TEST(LdlKktSolver, SolvesAndCountsInertiaOfIpoptShapedMatrices) {
  const KktBlockSizes blocks{40, 25, 15};
  for (unsigned seed = 0; seed < 20; ++seed) {
    for (bool convex : {true, false}) {
      const Kkt k = RandomKkt(blocks, convex ? 0.0 : 0.5, seed, convex);
      LdlKktFactorization f;
      ASSERT_TRUE(f.Analyze(k.n, static_cast<int>(k.val.size()), k.irn.data(), k.icn.data(), blocks));
      int negative = -1;
      ASSERT_TRUE(f.Factor(k.val.data(), &negative)) << "seed " << seed;
      EXPECT_EQ(negative, DenseNegative(k.dense)) << "seed " << seed << " convex " << convex;
      Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(k.n, [&](Eigen::Index i) { return std::sin(1.0 + i); });
      Eigen::VectorXd x = b;
      f.Solve(x.data());
      const double residual = (k.dense * x - b).lpNorm<Eigen::Infinity>();
      EXPECT_LT(residual, 1e-9 * (1.0 + k.dense.lpNorm<Eigen::Infinity>() * x.lpNorm<Eigen::Infinity>()))
          << "seed " << seed << " convex " << convex;
    }
  }
}

TEST(LdlKktSolver, ConvexKktHasOneNegativeEigenvaluePerConstraint) {
  const KktBlockSizes blocks{30, 10, 10};
  const Kkt k = RandomKkt(blocks, 0.0, 7, true);
  LdlKktFactorization f;
  ASSERT_TRUE(f.Analyze(k.n, static_cast<int>(k.val.size()), k.irn.data(), k.icn.data(), blocks));
  int negative = -1;
  ASSERT_TRUE(f.Factor(k.val.data(), &negative));
  EXPECT_EQ(negative, DenseNegative(k.dense));
}

TEST(LdlKktSolver, WithoutBlockSizesAZeroPivotIsSingular) {
  const KktBlockSizes blocks{30, 10, 10};
  const Kkt k = RandomKkt(blocks, 0.0, 3, true);
  LdlKktFactorization f;
  ASSERT_TRUE(f.Analyze(k.n, static_cast<int>(k.val.size()), k.irn.data(), k.icn.data(), KktBlockSizes{}));
  int negative = -1;
  EXPECT_FALSE(f.Factor(k.val.data(), &negative));
}

// Two equal equality rows (a rank-deficient Jacobian): the second row's pivot vanishes, which is
// reported as singular, as MA27 does. Ipopt then puts -delta_c on the constraint block, and that
// matrix factors with one negative eigenvalue per constraint and solves.
TEST(LdlKktSolver, DependentConstraintIsSingularUntilIpoptPerturbsIt) {
  const KktBlockSizes blocks{3, 2, 0};
  for (double delta_c : {0.0, 1e-8}) {
    Kkt k;
    k.n = 5;
    k.dense = Eigen::MatrixXd::Zero(5, 5);
    for (int i = 0; i < 3; ++i) k.Add(i, i, 1.0);
    for (int r = 3; r < 5; ++r) {
      k.Add(r, r, -delta_c);
      k.Add(r, 0, 1.0);
      k.Add(r, 1, 1.0);
    }
    LdlKktFactorization f;
    ASSERT_TRUE(f.Analyze(k.n, static_cast<int>(k.val.size()), k.irn.data(), k.icn.data(), blocks));
    int negative = -1;
    if (delta_c == 0.0) {
      EXPECT_FALSE(f.Factor(k.val.data(), &negative));
      continue;
    }
    ASSERT_TRUE(f.Factor(k.val.data(), &negative));
    EXPECT_EQ(negative, 2);
    EXPECT_EQ(negative, DenseNegative(k.dense));
    Eigen::VectorXd b(5);
    b << 1, 2, 3, 1, 1;  // consistent: both rows ask x0 + x1 = 1
    Eigen::VectorXd x = b;
    f.Solve(x.data());
    EXPECT_LT((k.dense * x - b).lpNorm<Eigen::Infinity>(), 1e-9);
  }
}

TEST(LdlKktSolver, RejectsIndicesOutOfRange) {
  const int irn[] = {1, 3}, icn[] = {1, 1};
  LdlKktFactorization f;
  EXPECT_FALSE(f.Analyze(2, 2, irn, icn, KktBlockSizes{}));
}

}  // namespace
}  // namespace footfall::cito
