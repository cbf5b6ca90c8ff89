#pragma once
/// @file mpcc_collection.h
/// @brief Small MPCCs with known solutions, for tests and bench/mpcc_collection_bench:
/// problems of the MacMPEC collection (S. Leyffer, MacMPEC: AMPL collection of MPECs, 2000),
/// of the papers they come from, of the chapter (59.3), and a few built here to isolate one
/// difficulty (self-pairs, unbounded multiplier sets, large partners). Every optimum and every
/// stationarity type below is derived by hand in the problem's comment (collection.cc).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "footfall/cito/mpcc/mpcc.h"
#include "footfall/cito/mpcc/stationarity.h"

namespace footfall::cito::collection {

/// A point with a hand-derived stationarity type.
struct KnownPoint {
  Eigen::VectorXd x;  ///< user variables
  StationarityType type = StationarityType::kUndecided;
  bool multipliers_unique = true;
};

struct CollectionProblem {
  std::string name;
  std::string source;    ///< where the problem is from
  std::string features;  ///< biactive, self-pair, non-unique multipliers, ...
  /// Builds the MPCC. `pairs_on_functions`: state even a pair of variables as G(x) = x_i,
  /// H(x) = x_j (the lifted form), to compare both ways of stating a pair.
  std::function<Mpcc(bool pairs_on_functions)> build;
  Eigen::VectorXd start;          ///< user variables
  double f_global = 0.0;          ///< the known optimal value
  std::vector<double> f_local;    ///< values of the other known local minimizers
  KnownPoint solution;            ///< a global minimizer and its type
  std::vector<KnownPoint> other_points;  ///< further points with known type (not minimizers)
};

/// The whole set (>= 20 problems).
const std::vector<CollectionProblem>& Problems();

/// How a result compares with the known solution.
enum class Outcome { kOptimal, kLocal, kWrong, kFailed };
std::string ToString(Outcome o);
/// kOptimal: status solved/acceptable, residual <= tol and f = f_global (1e-4 relative);
/// kLocal: same, f a listed local value; kWrong: a success status at a point that is not
/// complementary, not feasible, or whose f is no known minimum value; kFailed: any other status.
Outcome Classify(const CollectionProblem& p, bool succeeded, double f, double natural_residual,
                 double constraint_violation, double tol = 1e-6);

}  // namespace footfall::cito::collection
