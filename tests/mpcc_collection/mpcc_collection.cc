#include "mpcc_collection.h"

#include <array>
#include <cmath>

namespace footfall::cito::collection {

namespace {

constexpr int kMaxTerms = 6;

// c0 + sum_i lin_i x_i + sum_ij quad_ij x_i x_j over up to six variables: every function of the
// collection but Scholtes' exponential one, as one functor type (one AD instantiation).
struct Quadratic {
  int n = 0;
  double c0 = 0.0;
  std::array<double, kMaxTerms> lin{};
  std::array<double, kMaxTerms * kMaxTerms> quad{};
  template <class T>
  void operator()(const T* x, T* y) const {
    T s = T(c0);
    for (int i = 0; i < n; ++i) {
      if (lin[i] != 0.0) s += lin[i] * x[i];
      for (int j = 0; j < n; ++j)
        if (quad[i * kMaxTerms + j] != 0.0) s += quad[i * kMaxTerms + j] * x[i] * x[j];
    }
    y[0] = s;
  }
};

// -exp(x0) + x1 - exp(x2): Scholtes' nonlinear complementarity function (scholtes1, scholtes2).
struct ScholtesExponential {
  template <class T>
  void operator()(const T* x, T* y) const {
    using std::exp;
    y[0] = -exp(x[0]) + x[1] - exp(x[2]);
  }
};

// Builds an MPCC from variables, quadratic costs, rows and pairs. A variable that is a side of
// a pair stated on functions gets no bound of its own (MacMPEC often declares one too): the
// pair already says G >= 0, and a second copy of that bound makes the multipliers non-unique.
class Builder {
 public:
  explicit Builder(bool pairs_on_functions) : functions_(pairs_on_functions) {}
  int Var(const std::string& name, double lo = -kInf, double hi = kInf) {
    return m_.nlp().AddVariableSet(name, 1, lo, hi, 0.0);
  }
  // A quadratic over `vars`: lin per var, quad as (i, j, coefficient) in local indices.
  static Quadratic Q(int n, double c0, std::vector<double> lin, std::vector<std::array<double, 3>> quad = {}) {
    Quadratic q;
    q.n = n;
    q.c0 = c0;
    for (size_t i = 0; i < lin.size(); ++i) q.lin[i] = lin[i];
    for (const auto& t : quad) q.quad[static_cast<int>(t[0]) * kMaxTerms + static_cast<int>(t[1])] += t[2];
    return q;
  }
  // w (x_v - t)^2
  void Square(int v, double t, double w = 1.0) {
    m_.nlp().AddCost(MakeAutoDiff("cost", 1, {v}, Q(1, w * t * t, {-2.0 * w * t}, {{0, 0, w}})));
  }
  void Cost(std::vector<int> vars, Quadratic q) { m_.nlp().AddCost(MakeAutoDiff("cost", 1, std::move(vars), q)); }
  void Row(std::vector<int> vars, Quadratic q, double lo, double hi) {
    m_.nlp().AddConstraint(MakeAutoDiff("row", 1, std::move(vars), q), lo, hi);
  }
  std::shared_ptr<LocalFunction> F(std::vector<int> vars, Quadratic q) {
    return MakeAutoDiff("f", 1, std::move(vars), q);
  }
  // 0 <= x_a ⊥ x_b >= 0, stated on the variables or (pairs_on_functions) lifted.
  void Pair(const std::string& name, int a, int b) {
    if (functions_ && a != b)
      m_.AddComplementarity(name, F({a}, Q(1, 0.0, {1.0})), F({b}, Q(1, 0.0, {1.0})));
    else
      m_.AddComplementarity(name, a, b);
  }
  void Pair(const std::string& name, std::shared_ptr<LocalFunction> G, std::shared_ptr<LocalFunction> H) {
    m_.AddComplementarity(name, std::move(G), std::move(H));
  }
  Mpcc Done() { return std::move(m_); }

 private:
  bool functions_;
  Mpcc m_;
};

Eigen::VectorXd V(std::initializer_list<double> v) {
  Eigen::VectorXd x(v.size());
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

using ST = StationarityType;

// min w1 (a - t1)^2 + w2 (b - t2)^2, 0 <= a ⊥ b >= 0.
Mpcc TwoSquares(bool fn, double t1, double t2, double w1 = 1.0, double w2 = 1.0) {
  Builder b(fn);
  const int a = b.Var("a", 0.0), c = b.Var("b", 0.0);
  b.Square(a, t1, w1);
  b.Square(c, t2, w2);
  b.Pair("a_perp_b", a, c);
  return b.Done();
}

std::vector<CollectionProblem> Make() {
  std::vector<CollectionProblem> P;
  // kth1 (MacMPEC): min z1 + z2, 0 <= z1 ⊥ z2 >= 0. Optimum (0,0), f 0, biactive;
  // grad f = (1,1) = (nu_G, nu_H) >= 0: S, unique.
  P.push_back({"kth1", "MacMPEC kth1", "biactive",
               [](bool fn) {
                 Builder b(fn);
                 const int z1 = b.Var("z1", 0.0), z2 = b.Var("z2", 0.0);
                 b.Cost({z1, z2}, Builder::Q(2, 0.0, {1.0, 1.0}));
                 b.Pair("z1_perp_z2", z1, z2);
                 return b.Done();
               },
               V({0.0, 1.0}), 0.0, {}, {V({0.0, 0.0}), ST::kStrong, true}, {}});
  // kth2 (MacMPEC): min z1 + (z2-1)^2. Optimum (0,1), f 0 (z1 = 0 < z2: I_G): S. From (1,0):
  // the origin (f 1) is not a local minimizer (f falls along z1 = 0).
  P.push_back({"kth2", "MacMPEC kth2", "start on the wrong branch",
               [](bool fn) {
                 Builder b(fn);
                 const int z1 = b.Var("z1", 0.0), z2 = b.Var("z2", 0.0);
                 b.Cost({z1}, Builder::Q(1, 0.0, {1.0}));
                 b.Square(z2, 1.0);
                 b.Pair("z1_perp_z2", z1, z2);
                 return b.Done();
               },
               V({1.0, 0.0}), 0.0, {}, {V({0.0, 1.0}), ST::kStrong, true}, {}});
  // kth3 (MacMPEC): min 0.5 (z1-1)^2 + (z2-1)^2. (0,1): f 0.5 (global); (1,0): f 1 (local).
  // The origin: grad f = (-1,-2), both nu < 0: C, not M. Degenerate start at the origin.
  P.push_back({"kth3", "MacMPEC kth3", "degenerate start (biactive C-point)",
               [](bool fn) { return TwoSquares(fn, 1.0, 1.0, 0.5, 1.0); }, V({0.0, 0.0}), 0.5, {1.0},
               {V({0.0, 1.0}), ST::kStrong, true}, {{V({0.0, 0.0}), ST::kClarke, true}}});
  // scholtes3 (MacMPEC, S. Scholtes): min 0.5((x1-1)^2 + (x2-1)^2) from (1e-4, 1e-4): two
  // global optima (1,0), (0,1), f 0.5; the origin is C (nu = (-1,-1)).
  P.push_back({"scholtes3", "MacMPEC scholtes3 (S. Scholtes)", "start next to a C-point",
               [](bool fn) { return TwoSquares(fn, 1.0, 1.0, 0.5, 0.5); }, V({1e-4, 1e-4}), 0.5, {},
               {V({1.0, 0.0}), ST::kStrong, true}, {{V({0.0, 0.0}), ST::kClarke, true}}});
  // Exercise 59.3b: min (a-2)^2 + (b-3)^2: global (0,3) f 4, local (2,0) f 9.
  P.push_back({"exercise_59_3b", "chapter 59.3, exercise 59.3b", "two branches",
               [](bool fn) { return TwoSquares(fn, 2.0, 3.0); }, V({1.0, 1.0}), 4.0, {9.0},
               {V({0.0, 3.0}), ST::kStrong, true}, {}});
  // Exercise 59.3.5a: min (a-1)^2 + (b-1)^2: optima (1,0), (0,1), f 1; origin C (nu = (-2,-2)).
  P.push_back({"exercise_59_3_5a", "chapter 59.3.5, exercise 59.3.5a", "symmetric optima",
               [](bool fn) { return TwoSquares(fn, 1.0, 1.0); }, V({0.9, 0.3}), 1.0, {},
               {V({1.0, 0.0}), ST::kStrong, true}, {{V({0.0, 0.0}), ST::kClarke, true}}});
  // ... started exactly at the biactive C-point.
  P.push_back({"exercise_59_3_5a_origin", "chapter 59.3.5, exercise 59.3.5a", "degenerate start (at a C-point)",
               [](bool fn) { return TwoSquares(fn, 1.0, 1.0); }, V({0.0, 0.0}), 1.0, {},
               {V({0.0, 1.0}), ST::kStrong, true}, {}});
  // jr1 (MacMPEC, after Jiang and Ralph; also example (2.2) of Fletcher, Leyffer, Ralph and
  // Scholtes, "Local convergence of SQP methods for MPECs", SIAM J. Optim. 17 (2006)):
  // min (z1-1)^2 + z2^2, 0 <= z2 ⊥ z2 - z1 >= 0. Branch z2 = 0 (z1 <= 0): f >= 1. Branch
  // z2 = z1 >= 0: (z1-1)^2 + z1^2, minimal at z1 = 1/2: f 0.5 at (0.5, 0.5), S (I_H).
  auto jr = [](bool z1_target) {
    return [z1_target](bool) {
      Builder b(true);
      const int z1 = b.Var("z1"), z2 = b.Var("z2");
      b.Square(z1, z1_target ? 1.0 : 0.0);
      b.Square(z2, z1_target ? 0.0 : 1.0);
      b.Pair("z2_perp_z2-z1", b.F({z2}, Builder::Q(1, 0.0, {1.0})), b.F({z1, z2}, Builder::Q(2, 0.0, {-1.0, 1.0})));
      return b.Done();
    };
  };
  P.push_back({"jr1", "MacMPEC jr1; Fletcher-Leyffer-Ralph-Scholtes (2006) ex. 2.2", "general G, H; biactive start",
               jr(true), V({0.0, 0.0}), 0.5, {}, {V({0.5, 0.5}), ST::kStrong, true}, {}});
  // jr2 (MacMPEC): min (z2-1)^2 + z1^2, same pair: optimum (0.5, 0.5), f 0.5. At the origin
  // grad f = (0,-2) = nu_G (0,1) + nu_H (-1,1): nu_H = 0, nu_G = -2: M, not S (unique).
  P.push_back({"jr2", "MacMPEC jr2", "M-point at the origin", jr(false), V({1.0, 1.0}), 0.5, {},
               {V({0.5, 0.5}), ST::kStrong, true}, {{V({0.0, 0.0}), ST::kMordukhovich, true}}});
  // scholtes1/2 (MacMPEC; S. Scholtes, Judge Institute research paper 26/1997):
  // min (x+1)^2 + (y1-c)^2 [w (y2+1)^2], y2 >= 0, 0 <= -e^x + y1 - e^y2 ⊥ x >= 0, x >= 0.
  // x = 0 needs y1 >= 1 + e^y2 >= 2; x > 0 puts y1 = e^x + e^y2 > 2 and (x+1)^2 > 1.
  // scholtes1 (c = 2.5, w = 1): (0, 2.5, 0), f 2, G = 0.5 > 0: S.
  // scholtes2 (c = 0, w = 10): y1 = 2 at the bound: (0, 2, 0), f 15, biactive;
  //   nu_G = 2 y1 = 4, nu_H = 2 + nu_G = 6, the bound's 20 + 4 = 24: S, unique.
  auto scholtes12 = [](double c, double w) {
    return [c, w](bool) {
      Builder b(true);
      const int x = b.Var("x"), y1 = b.Var("y1"), y2 = b.Var("y2", 0.0);
      b.Square(x, -1.0);
      b.Square(y1, c);
      b.Square(y2, -1.0, w);
      b.Pair("exp_perp_x", MakeAutoDiff("G", 1, {x, y1, y2}, ScholtesExponential{}),
             b.F({x}, Builder::Q(1, 0.0, {1.0})));
      return b.Done();
    };
  };
  P.push_back({"scholtes1", "MacMPEC scholtes1 (Scholtes 1997)", "nonlinear G", scholtes12(2.5, 1.0),
               V({1.0, 1.0, 1.0}), 2.0, {}, {V({0.0, 2.5, 0.0}), ST::kStrong, true}, {}});
  P.push_back({"scholtes2", "MacMPEC scholtes2 (Scholtes 1997)", "nonlinear G; biactive", scholtes12(0.0, 10.0),
               V({1.0, 1.0, 1.0}), 15.0, {}, {V({0.0, 2.0, 0.0}), ST::kStrong, true}, {}});
  // scholtes4 (MacMPEC LPEC, S. Scholtes): min z1 + z2 - z3, z3 <= 4 z1, z3 <= 4 z2,
  // 0 <= z1 ⊥ z2 >= 0. min(z1, z2) = 0 forces z3 <= 0, so f >= 0: optimum 0 at the origin.
  // KKT: mu1 + mu2 = 1, nu1 = 1 - 4 mu1, nu2 = 1 - 4 mu2 (so nu1 + nu2 = -2: never S); mu1 = 1/4
  // gives nu1 = 0: M; the multipliers form a segment (not unique). A relaxation reports
  // f < 0 at non-complementary points.
  P.push_back({"scholtes4", "MacMPEC scholtes4 (S. Scholtes)", "biactive, M not S, non-unique multipliers",
               [](bool fn) {
                 Builder b(fn);
                 const int z1 = b.Var("z1", 0.0), z2 = b.Var("z2", 0.0), z3 = b.Var("z3");
                 b.Cost({z1, z2, z3}, Builder::Q(3, 0.0, {1.0, 1.0, -1.0}));
                 b.Row({z1, z3}, Builder::Q(2, 0.0, {-4.0, 1.0}), -kInf, 0.0);
                 b.Row({z2, z3}, Builder::Q(2, 0.0, {-4.0, 1.0}), -kInf, 0.0);
                 b.Pair("z1_perp_z2", z1, z2);
                 return b.Done();
               },
               V({0.0, 1.0, 0.0}), 0.0, {}, {V({0.0, 0.0, 0.0}), ST::kMordukhovich, false}, {}});
  // scholtes5 (MacMPEC; Scholtes, SIAM J. Optim. 11 (2001)): min (z1-1)^2 + (z2-2)^2 + (z3+1)^2,
  // 0 <= z1 ⊥ z3 >= 0, 0 <= z2 ⊥ z3 >= 0: z3 in two pairs. z3 = 0: (1,2,0), f 1; z3 > 0
  // forces z1 = z2 = 0, f > 5. Both pairs fix z3: nu1 + nu2 = 2, not unique; no biactive: S.
  P.push_back({"scholtes5", "MacMPEC scholtes5 (Scholtes 2001)", "a variable in two pairs",
               [](bool fn) {
                 Builder b(fn);
                 const int z1 = b.Var("z1", 0.0), z2 = b.Var("z2", 0.0), z3 = b.Var("z3", 0.0);
                 b.Square(z1, 1.0);
                 b.Square(z2, 2.0);
                 b.Square(z3, -1.0);
                 b.Pair("z1_perp_z3", z1, z3);
                 b.Pair("z2_perp_z3", z2, z3);
                 return b.Done();
               },
               V({1.0, 1.0, 1.0}), 1.0, {}, {V({1.0, 2.0, 0.0}), ST::kStrong, false}, {}});
  // ralph2 (MacMPEC, D. Ralph): min x^2 + y^2 - 4xy, 0 <= x ⊥ y >= 0: on both branches f >= 0:
  // optimum 0 at the biactive origin, grad f = 0: S. The relaxed NLP x y <= eps has f = -2 eps.
  P.push_back({"ralph2", "MacMPEC ralph2 (D. Ralph)", "biactive; relaxed f below the optimum",
               [](bool fn) {
                 Builder b(fn);
                 const int x = b.Var("x", 0.0), y = b.Var("y", 0.0);
                 b.Cost({x, y}, Builder::Q(2, 0.0, {0.0, 0.0}, {{0, 0, 1.0}, {1, 1, 1.0}, {0, 1, -4.0}}));
                 b.Pair("x_perp_y", x, y);
                 return b.Done();
               },
               V({1.0, 1.0}), 0.0, {}, {V({0.0, 0.0}), ST::kStrong, true}, {}});
  // gauvin (MacMPEC; Gauvin and Savard, GERAD G9037, 1992): min x^2 + (y-10)^2, 0 <= x <= 15,
  // 0 <= 4(x + 2y - 30) + u ⊥ y >= 0, 0 <= 20 - x - y ⊥ u >= 0. Interior lower-level solution
  // y = 15 - x/2 (x <= 10): f = x^2 + (5 - x/2)^2, minimal at x = 2: (2, 14, 0), f 20. S.
  P.push_back({"gauvin", "MacMPEC gauvin (Gauvin-Savard 1992)", "bilevel (lower-level KKT)",
               [](bool) {
                 Builder b(true);
                 const int x = b.Var("x", 0.0, 15.0), y = b.Var("y"), u = b.Var("u");
                 b.Square(x, 0.0);
                 b.Square(y, 10.0);
                 b.Pair("F_perp_y", b.F({x, y, u}, Builder::Q(3, -120.0, {4.0, 8.0, 1.0})), b.F({y}, Builder::Q(1, 0.0, {1.0})));
                 b.Pair("cap_perp_u", b.F({x, y}, Builder::Q(2, 20.0, {-1.0, -1.0})), b.F({u}, Builder::Q(1, 0.0, {1.0})));
                 return b.Done();
               },
               V({7.5, 0.0, 1.0}), 20.0, {}, {V({2.0, 14.0, 0.0}), ST::kStrong, true}, {}});
  // bard1 (MacMPEC; J. F. Bard, Math. Prog. 40 (1988)): min (x-5)^2 + (2y+1)^2, x, y >= 0,
  // 2(y-1) - 1.5x + l1 - 0.5 l2 + l3 = 0, 0 <= 3x - y - 3 ⊥ l1, 0 <= -x + 0.5y + 4 ⊥ l2,
  // 0 <= -x - y + 7 ⊥ l3. Optimum (x, y) = (1, 0), l = (3.5, 0, 0), f 17 (Bard; MacMPEC).
  P.push_back({"bard1", "MacMPEC bard1 (Bard 1988)", "bilevel; three pairs",
               [](bool) {
                 Builder b(true);
                 const int x = b.Var("x", 0.0), y = b.Var("y", 0.0);
                 const int l1 = b.Var("l1"), l2 = b.Var("l2"), l3 = b.Var("l3");
                 b.Square(x, 5.0);
                 b.Square(y, -0.5, 4.0);
                 b.Row({x, y, l1, l2, l3}, Builder::Q(5, -2.0, {-1.5, 2.0, 1.0, -0.5, 1.0}), 0.0, 0.0);
                 b.Pair("1", b.F({x, y}, Builder::Q(2, -3.0, {3.0, -1.0})), b.F({l1}, Builder::Q(1, 0.0, {1.0})));
                 b.Pair("2", b.F({x, y}, Builder::Q(2, 4.0, {-1.0, 0.5})), b.F({l2}, Builder::Q(1, 0.0, {1.0})));
                 b.Pair("3", b.F({x, y}, Builder::Q(2, 7.0, {-1.0, -1.0})), b.F({l3}, Builder::Q(1, 0.0, {1.0})));
                 return b.Done();
               },
               V({0.0, 0.0, 0.0, 0.0, 0.0}), 17.0, {}, {V({1.0, 0.0, 3.5, 0.0, 0.0}), ST::kStrong, true}, {}});
  // desilva (MacMPEC; Facchinei, Jiang and Qi 1996, problem 5): per i = 1, 2:
  // x_i^2 - 2x_i + y_i^2, x_i in [0, 2], 2y_i - 2x_i + 2(y_i - 1) l_i = 0,
  // 0 <= 0.25 - (y_i - 1)^2 ⊥ l_i >= 0. The lower level projects x onto [0.5, 1.5]; the best
  // is x = y = 0.5, l = 0: f -1, both pairs biactive. KKT: lambda = -1/2, nu_G = 0, nu_H = 1/2: S, unique.
  P.push_back({"desilva", "MacMPEC desilva (Facchinei-Jiang-Qi 1996)", "two biactive pairs, a zero multiplier",
               [](bool) {
                 Builder b(true);
                 const int x1 = b.Var("x1", 0.0, 2.0), x2 = b.Var("x2", 0.0, 2.0);
                 const int y1 = b.Var("y1"), y2 = b.Var("y2");
                 const int l1 = b.Var("l1"), l2 = b.Var("l2");
                 for (auto [x, y, l] : {std::array<int, 3>{x1, y1, l1}, std::array<int, 3>{x2, y2, l2}}) {
                   b.Cost({x, y}, Builder::Q(2, 0.0, {-2.0, 0.0}, {{0, 0, 1.0}, {1, 1, 1.0}}));
                   b.Row({x, y, l}, Builder::Q(3, 0.0, {-2.0, 2.0, -2.0}, {{1, 2, 2.0}}), 0.0, 0.0);
                   b.Pair("ring" + std::to_string(l), b.F({y}, Builder::Q(1, -0.75, {2.0}, {{0, 0, -1.0}})), b.F({l}, Builder::Q(1, 0.0, {1.0})));
                 }
                 return b.Done();
               },
               V({0.0, 0.0, 0.0, 0.0, 0.0, 0.0}), -1.0, {},
               {V({0.5, 0.5, 0.5, 0.5, 0.0, 0.0}), ST::kStrong, true}, {}});
  // df1 (MacMPEC; Dirkse and Ferris 1997): min (x - 1 - y)^2, x in [-1, 2], y >= 0, x^2 <= 2,
  // (x-1)^2 + (y-1)^2 <= 3, 0 <= y - x^2 + 1 ⊥ y >= 0. f = 0 needs x = 1 + y: only (1, 0),
  // biactive, grad f = 0: S, unique.
  P.push_back({"df1", "MacMPEC df1 (Dirkse-Ferris 1997)", "biactive; zero gradient",
               [](bool) {
                 Builder b(true);
                 const int x = b.Var("x", -1.0, 2.0), y = b.Var("y");
                 b.Cost({x, y}, Builder::Q(2, 1.0, {-2.0, 2.0}, {{0, 0, 1.0}, {1, 1, 1.0}, {0, 1, -2.0}}));
                 b.Row({x}, Builder::Q(1, 0.0, {0.0}, {{0, 0, 1.0}}), -kInf, 2.0);
                 b.Row({x, y}, Builder::Q(2, 2.0, {-2.0, -2.0}, {{0, 0, 1.0}, {1, 1, 1.0}}), -kInf, 3.0);
                 b.Pair("mcp", b.F({x, y}, Builder::Q(2, 1.0, {0.0, 1.0}, {{0, 0, -1.0}})), b.F({y}, Builder::Q(1, 0.0, {1.0})));
                 return b.Done();
               },
               V({0.0, 0.0}), 0.0, {}, {V({1.0, 0.0}), ST::kStrong, true}, {}});
  // Fletcher, Leyffer, Ralph and Scholtes (2006), second example: min z1 + z2, z2^2 >= 1,
  // 0 <= z1 ⊥ z2 >= 0: (0, 1), f 1; grad f = (1,1) = mu (0, 2) + nu e1: mu 1/2, nu 1: S.
  P.push_back({"flrs_nonlinear_row", "Fletcher-Leyffer-Ralph-Scholtes (2006)", "nonlinear row",
               [](bool fn) {
                 Builder b(fn);
                 const int z1 = b.Var("z1", 0.0), z2 = b.Var("z2", 0.0);
                 b.Cost({z1, z2}, Builder::Q(2, 0.0, {1.0, 1.0}));
                 b.Row({z2}, Builder::Q(1, 0.0, {0.0}, {{0, 0, 1.0}}), 1.0, kInf);
                 b.Pair("z1_perp_z2", z1, z2);
                 return b.Done();
               },
               V({1.0, 2.0}), 1.0, {}, {V({0.0, 1.0}), ST::kStrong, true}, {}});
  // Built here: self-pairs 0 <= x ⊥ x >= 0 (x = 0), min (x - t)^2 + (y - 1)^2. The one
  // variable carries two multipliers, nu_G + nu_H = -2t: not unique. t = 2: both >= 0 is
  // impossible, nu_G = 0 is possible: M. t = -2: (2, 2): S.
  auto self_pair = [](double t) {
    return [t](bool) {
      Builder b(false);
      const int x = b.Var("x", 0.0), y = b.Var("y");
      b.Square(x, t);
      b.Square(y, 1.0);
      b.Pair("x_perp_x", x, x);
      return b.Done();
    };
  };
  P.push_back({"self_pair_m", "built here (self-pair)", "self-pair; M; non-unique", self_pair(2.0),
               V({1.0, 0.0}), 4.0, {}, {V({0.0, 1.0}), ST::kMordukhovich, false}, {}});
  P.push_back({"self_pair_s", "built here (self-pair)", "self-pair; S; non-unique", self_pair(-2.0),
               V({1.0, 0.0}), 4.0, {}, {V({0.0, 1.0}), ST::kStrong, false}, {}});
  // Built here after the report: a large partner, min (a-1)^2 + (b - 1e5)^2: (0, 1e5),
  // f 1; a b = 1e-6 already at a = 1e-11. (1, 0) is a local minimizer too (b stays 0 unless
  // a jumps to 0), f 1e10.
  P.push_back({"large_partner", "built here (scale)", "large partner (1e5)",
               [](bool fn) { return TwoSquares(fn, 1.0, 1e5); }, V({1.0, 1.0}), 1.0, {1e10},
               {V({0.0, 1e5}), ST::kStrong, true}, {}});
  // kth3 scaled by 1e4: large objective gradients. (0,1): f 5000; (1,0): f 10000.
  P.push_back({"kth3_scaled", "MacMPEC kth3 times 1e4", "large objective gradients",
               [](bool fn) { return TwoSquares(fn, 1.0, 1.0, 0.5e4, 1e4); }, V({1.0, 1.0}), 5000.0, {1e4},
               {V({0.0, 1.0}), ST::kStrong, true}, {}});
  // Built here: a redundant row a + b >= 0 next to the pair makes the multiplier set
  // unbounded (MPEC-MFCQ fails): min (a+1)^2 + (b+1)^2 at the origin, f 2,
  // (2,2) = nu_G e1 + nu_H e2 + mu (1,1), mu >= 0: nu = 2 - mu for every mu >= 0: S (mu <= 2).
  P.push_back({"unbounded_multipliers", "built here (MFCQ fails)", "biactive; unbounded multiplier set",
               [](bool fn) {
                 Builder b(fn);
                 const int a = b.Var("a", 0.0), c = b.Var("b", 0.0);
                 b.Square(a, -1.0);
                 b.Square(c, -1.0);
                 b.Row({a, c}, Builder::Q(2, 0.0, {1.0, 1.0}), 0.0, kInf);
                 b.Pair("a_perp_b", a, c);
                 return b.Done();
               },
               V({1.0, 1.0}), 2.0, {}, {V({0.0, 0.0}), ST::kStrong, false}, {}});
  // Built here: a parametric LCP lower level, min (x-1)^2 + (y-3)^2, 0 <= y ⊥ y - x + 1 >= 0.
  // Branch y = 0 (x <= 1): f >= 9 at (1, 0), where f falls along the other branch (not a
  // local minimizer). Branch y = x - 1: (x-1)^2 + (x-4)^2, minimal at x = 2.5: (2.5, 1.5), f 4.5.
  P.push_back({"lcp_lower_level", "built here (parametric LCP)", "general H; biactive non-minimizer on the path",
               [](bool) {
                 Builder b(true);
                 const int x = b.Var("x"), y = b.Var("y");
                 b.Square(x, 1.0);
                 b.Square(y, 3.0);
                 b.Pair("y_perp", b.F({y}, Builder::Q(1, 0.0, {1.0})), b.F({x, y}, Builder::Q(2, 1.0, {-1.0, 1.0})));
                 return b.Done();
               },
               V({0.0, 0.0}), 4.5, {}, {V({2.5, 1.5}), ST::kStrong, true}, {}});
  return P;
}

}  // namespace

const std::vector<CollectionProblem>& Problems() {
  static const std::vector<CollectionProblem> problems = Make();
  return problems;
}

std::string ToString(Outcome o) {
  switch (o) {
    case Outcome::kOptimal: return "optimal";
    case Outcome::kLocal: return "local";
    case Outcome::kWrong: return "wrong";
    case Outcome::kFailed: return "failed";
  }
  return "failed";
}

Outcome Classify(const CollectionProblem& p, bool succeeded, double f, double residual, double cviol, double tol) {
  if (!succeeded) return Outcome::kFailed;
  if (!(residual <= tol) || !(cviol <= 1e-6)) return Outcome::kWrong;
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-4 * (1.0 + std::abs(b)); };
  if (same(f, p.f_global)) return Outcome::kOptimal;
  for (double l : p.f_local)
    if (same(f, l)) return Outcome::kLocal;
  return Outcome::kWrong;
}

}  // namespace footfall::cito::collection
