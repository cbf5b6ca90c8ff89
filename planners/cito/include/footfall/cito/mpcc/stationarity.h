#pragma once
/// @file stationarity.h
/// @brief MPCC stationarity at a solution (59.3.5): index sets, biactive
/// pairs, and the S/M/C type decided from the multipliers of the tightened
/// NLP (TNLP).
///
/// At x* the pairs split into I_G (a = 0 < b), I_H (b = 0 < a) and the
/// biactive set I_GH (a = b = 0). The TNLP fixes a_i = 0 on I_G ∪ I_GH and
/// b_i = 0 on I_H ∪ I_GH and drops the complementarity; it is a regular NLP
/// when MPEC-LICQ holds. From its multipliers lambda,
///   nu_G,i = [grad f + J^T lambda]_{a_i},  nu_H,i = [grad f + J^T lambda]_{b_i}
/// and on I_GH:  S: nu_G, nu_H >= 0;  M: nu_G nu_H = 0 or both > 0;  C: nu_G nu_H >= 0.

#include <string>
#include <vector>

#include "footfall/cito/mpcc/mpcc.h"
#include "footfall/cito/nlp/solver.h"

namespace footfall::cito {

enum class StationarityType { kStrong, kMordukhovich, kClarke, kWeak, kUndecided };
/// "S", "M", "C", "W", "undecided".
std::string ToString(StationarityType t);

struct PairStationarity {
  int pair = 0;
  double a = 0.0, b = 0.0;
  char index_set = '?';  ///< 'G' (a = 0 < b), 'H' (b = 0 < a), 'B' (biactive), 'X' (not complementary)
  double nu_a = 0.0, nu_b = 0.0;
};

struct StationarityReport {
  StationarityType type = StationarityType::kUndecided;
  std::vector<int> biactive;  ///< indices into Mpcc::pairs()
  std::vector<PairStationarity> pairs;
  std::string detail;   ///< why undecided, or which pair limits the type
  bool tnlp_solved = false;
  Eigen::VectorXd tnlp_x;  ///< the TNLP solution (exactly complementary)
};

struct StationarityOptions {
  double active_tolerance = 1e-4;      ///< |a| <= tol counts as a = 0
  double multiplier_tolerance = 1e-6;  ///< |nu| <= tol counts as nu = 0
};

/// Classifies x as an MPCC stationary point. `solver` solves the TNLP (Ipopt gives multipliers).
StationarityReport AnalyzeStationarity(const Mpcc& mpcc, const Eigen::VectorXd& x, NlpSolver& solver,
                                       const StationarityOptions& options = {});

}  // namespace footfall::cito
