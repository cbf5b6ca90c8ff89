#include "footfall/cito/mpcc/stationarity.h"

#include <algorithm>
#include <cmath>

namespace footfall::cito {

std::string ToString(StationarityType t) {
  switch (t) {
    case StationarityType::kStrong: return "S";
    case StationarityType::kMordukhovich: return "M";
    case StationarityType::kClarke: return "C";
    case StationarityType::kWeak: return "W";
    case StationarityType::kUndecided: return "undecided";
  }
  return "undecided";
}

StationarityReport AnalyzeStationarity(const Mpcc& mpcc, const Eigen::VectorXd& x, NlpSolver& solver,
                                       const StationarityOptions& opt) {
  StationarityReport rep;
  Problem tnlp = mpcc.nlp();
  for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    PairStationarity ps{static_cast<int>(i), x[p.a], x[p.b]};
    const bool a0 = std::abs(ps.a) <= opt.active_tolerance, b0 = std::abs(ps.b) <= opt.active_tolerance;
    ps.index_set = a0 && b0 ? 'B' : a0 ? 'G' : b0 ? 'H' : 'X';
    if (a0) tnlp.x_lower()[p.a] = tnlp.x_upper()[p.a] = 0.0;
    if (b0) tnlp.x_lower()[p.b] = tnlp.x_upper()[p.b] = 0.0;
    if (ps.index_set == 'B') rep.biactive.push_back(static_cast<int>(i));
    rep.pairs.push_back(ps);
  }
  for (const auto& ps : rep.pairs)
    if (ps.index_set == 'X') {
      rep.detail = "pair " + mpcc.pairs()[ps.pair].name + " is not complementary at x";
      return rep;
    }
  tnlp.Finalize();
  PrimalDual start;
  start.x = x.cwiseMax(tnlp.x_lower()).cwiseMin(tnlp.x_upper());
  SolverOptions so;
  so.tolerance = 1e-10;
  so.constraint_tolerance = 1e-10;
  SolveResult r = solver.Solve(tnlp, start, so, {});
  if (!Succeeded(r.status) || r.solution.lambda.size() != tnlp.num_constraints()) {
    rep.detail = "tightened NLP not solved (" + ToString(r.status) + "): MPEC-LICQ may fail";
    return rep;
  }
  rep.tnlp_solved = true;
  rep.tnlp_x = r.solution.x;
  // r = grad f + J^T lambda at the TNLP solution
  const int n = tnlp.num_variables();
  Eigen::VectorXd grad(n);
  tnlp.CostGradient(r.solution.x.data(), grad.data());
  std::vector<double> jac(tnlp.jacobian_rows().size());
  tnlp.JacobianValues(r.solution.x.data(), jac.data());
  for (size_t k = 0; k < jac.size(); ++k)
    grad[tnlp.jacobian_cols()[k]] += jac[k] * r.solution.lambda[tnlp.jacobian_rows()[k]];

  const double tol = opt.multiplier_tolerance * std::max(1.0, grad.cwiseAbs().maxCoeff());
  rep.type = StationarityType::kStrong;
  for (auto& ps : rep.pairs) {
    const auto& p = mpcc.pairs()[ps.pair];
    ps.nu_a = grad[p.a];
    ps.nu_b = grad[p.b];
    if (ps.index_set != 'B') continue;
    StationarityType t;
    const bool za = std::abs(ps.nu_a) <= tol, zb = std::abs(ps.nu_b) <= tol;
    if (ps.nu_a >= -tol && ps.nu_b >= -tol)
      t = StationarityType::kStrong;
    else if (za || zb || (ps.nu_a > 0 && ps.nu_b > 0))
      t = StationarityType::kMordukhovich;
    else if (ps.nu_a * ps.nu_b >= 0)
      t = StationarityType::kClarke;
    else
      t = StationarityType::kWeak;
    if (static_cast<int>(t) > static_cast<int>(rep.type)) {
      rep.type = t;
      rep.detail = "limited by biactive pair " + p.name;
    }
  }
  if (rep.biactive.empty()) rep.detail = "no biactive pairs: the TNLP KKT point is S-stationary";
  return rep;
}

}  // namespace footfall::cito
