// A small MPCC solved with Footfall, to copy: a bilevel problem (MacMPEC jr1, after Jiang and
// Ralph), whose lower level y = argmin {(y - x)^2 / 2 : y >= 0} is written as its KKT
// conditions 0 <= y ⊥ y - x >= 0:
//
//   min (x - 1)^2 + y^2   s.t.  0 <= y ⊥ y - x >= 0.
//
// Solution (x, y) = (0.5, 0.5), f = 0.5, S-stationary. Exit code 0 if solved.
#include <cstdio>

#include "footfall/cito/mpcc/complementarity.h"

using namespace footfall::cito;

namespace {

// c0 + c x0 + d x1 over up to two variables, and (x0 - t)^2: functors templated on the scalar
// type, differentiated automatically (local_function.h). kMaxVars, the most variables a block of
// the functor has, is optional: without it every derivative size up to 32 variables is compiled,
// and this file takes half as long again to compile.
struct Affine {
  static constexpr int kMaxVars = 2;
  double c0, c, d;
  template <class T>
  void operator()(const T* v, T* out) const {
    out[0] = c0 + c * v[0] + d * v[1];
  }
};
struct Square {
  static constexpr int kMaxVars = 1;
  double t;
  template <class T>
  void operator()(const T* v, T* out) const {
    out[0] = (v[0] - t) * (v[0] - t);
  }
};

}  // namespace

int main() {
  Mpcc mpcc;
  Problem& nlp = mpcc.nlp();
  const int x = nlp.AddVariableSet("x", 1);  // free; no bound of its own
  const int y = nlp.AddVariableSet("y", 1);  // y >= 0 comes from the pair
  nlp.AddCost(MakeAutoDiff("(x-1)^2", 1, {x}, Square{1.0}));
  nlp.AddCost(MakeAutoDiff("y^2", 1, {y}, Square{0.0}));
  // A side is an expression, so the pair is stated on functions (docs/mpcc.md, "Stating a pair").
  mpcc.AddComplementarity("lower_level", MakeAutoDiff("y", 1, {y, x}, Affine{0.0, 1.0, 0.0}),
                          MakeAutoDiff("y-x", 1, {y, x}, Affine{0.0, 1.0, -1.0}));

  PrimalDual start;
  start.x = Eigen::Vector2d(0.0, 0.0);  // the user's own variables (x, y); slacks are filled in
  ContinuationOptions options;
  options.time_limit_s = 10.0;  // the whole solve
  auto solver = MakeSolver("ipopt");  // or "nlopt"
  const MpccResult r = MakeStrategy(ComplementarityMethod::kRelaxation, options)
                           ->Solve(mpcc, *solver, start, SolverOptions{});

  std::printf("status %s: %s\n", ToString(r.status).c_str(), r.message.c_str());
  std::printf("x = %.6f, y = %.6f, f = %.6f\n", r.solution.x[x], r.solution.x[y], r.objective);
  std::printf("natural residual %.2e (|a b| %.2e), endgame %s\n", r.complementarity.natural_residual,
              r.complementarity.product, r.endgame.accepted ? "accepted" : "not accepted");
  std::printf("stationarity %s (%s; multipliers %s)\n", ToString(r.stationarity.type).c_str(),
              r.stationarity.detail.c_str(), r.stationarity.multipliers_unique ? "unique" : "not unique");
  return r.status == SolveStatus::kSolved ? 0 : 1;
}
