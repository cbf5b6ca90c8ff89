#include "footfall/cito/models/complementarity_exercise.h"

namespace footfall::cito {

namespace {
struct SquaredDistance {
  double target;
  template <class T>
  void operator()(const T* x, T* y) const {
    y[0] = (x[0] - target) * (x[0] - target);
  }
};
}  // namespace

Mpcc ComplementarityExercise::Build() const {
  Mpcc m;
  const int a = m.nlp().AddVariableSet("a", 1, 0.0, kInf, a_start);
  const int b = m.nlp().AddVariableSet("b", 1, 0.0, kInf, b_start);
  m.nlp().AddCost(MakeAutoDiff("(a-a*)^2", 1, {a}, SquaredDistance{a_target}));
  m.nlp().AddCost(MakeAutoDiff("(b-b*)^2", 1, {b}, SquaredDistance{b_target}));
  m.AddComplementarity("a_perp_b", a, b);
  return m;
}

}  // namespace footfall::cito
