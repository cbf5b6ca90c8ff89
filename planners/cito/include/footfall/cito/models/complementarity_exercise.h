#pragma once
/// @file complementarity_exercise.h
/// @brief The one-dimensional MPCCs of exercises 59.3b and 59.3.5a:
///
///   min (a - a_target)^2 + (b - b_target)^2   s.t.  0 <= a ⊥ b >= 0.
///
/// 59.3b:   targets (2, 3): global optimum (a, b) = (0, 3), cost 4; local optimum (2, 0), cost 9.
/// 59.3.5a: targets (1, 1): optima (1, 0) and (0, 1), cost 1; the origin is C- but not S-stationary.

#include "footfall/cito/mpcc/mpcc.h"

namespace footfall::cito {

struct ComplementarityExercise {
  double a_target = 2.0;
  double b_target = 3.0;
  double a_start = 1.0;  ///< initial guess
  double b_start = 1.0;

  /// Variables: x = (a, b).
  Mpcc Build() const;
};

}  // namespace footfall::cito
