#include "footfall/cito/mpcc/stationarity.h"

#include <Eigen/Dense>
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

Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, double* residual) {
  // Lawson and Hanson, Solving Least Squares Problems (1974), ch. 23, algorithm NNLS.
  const int k = static_cast<int>(A.cols());
  Eigen::VectorXd y = Eigen::VectorXd::Zero(k);
  std::vector<bool> passive(k, false);
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff()) * std::max(1.0, A.cwiseAbs().maxCoeff());
  const double eps = 1e-13 * scale;
  auto solve_passive = [&](Eigen::VectorXd& s) {
    std::vector<int> cols;
    for (int j = 0; j < k; ++j)
      if (passive[j]) cols.push_back(j);
    Eigen::MatrixXd Ap(A.rows(), cols.size());
    for (size_t c = 0; c < cols.size(); ++c) Ap.col(c) = A.col(cols[c]);
    const Eigen::VectorXd sp = Ap.colPivHouseholderQr().solve(b);
    s.setZero(k);
    for (size_t c = 0; c < cols.size(); ++c) s[cols[c]] = sp[c];
  };
  for (int outer = 0; outer < 3 * k + 10; ++outer) {
    const Eigen::VectorXd w = A.transpose() * (b - A * y);
    int best = -1;
    for (int j = 0; j < k; ++j)
      if (!passive[j] && w[j] > eps && (best < 0 || w[j] > w[best])) best = j;
    if (best < 0) break;
    passive[best] = true;
    Eigen::VectorXd s;
    for (int inner = 0; inner < 3 * k + 10; ++inner) {
      solve_passive(s);
      double alpha = 1.0;
      bool feasible = true;
      for (int j = 0; j < k; ++j)
        if (passive[j] && s[j] <= 0.0) {
          feasible = false;
          const double d = y[j] - s[j];
          if (d > 0) alpha = std::min(alpha, y[j] / d);
        }
      if (feasible) {
        y = s;
        break;
      }
      y += alpha * (s - y);
      for (int j = 0; j < k; ++j)
        if (passive[j] && y[j] <= eps) {
          passive[j] = false;
          y[j] = 0.0;
        }
    }
  }
  if (residual) *residual = A.rows() > 0 ? (A * y - b).cwiseAbs().maxCoeff() : 0.0;
  return y;
}

namespace {

// Index sets at x: 'G' (a = 0 fixed), 'H' (b = 0 fixed), 'B' (both), 'X' (neither small).
std::vector<char> IndexSets(const Mpcc& mpcc, const Eigen::VectorXd& x, double tol) {
  std::vector<char> sets;
  for (const auto& p : mpcc.pairs()) {
    const bool a0 = std::abs(x[p.a]) <= tol, b0 = std::abs(x[p.b]) <= tol;
    sets.push_back(p.a == p.b ? (a0 ? 'B' : 'X') : a0 && b0 ? 'B' : a0 ? 'G' : b0 ? 'H' : 'X');
  }
  return sets;
}

// The sign condition a multiplier column must meet.
enum class Sign { kFree, kNonNegative, kNonPositive, kZero };

// One column of the KKT system grad f = A y: a row gradient or a unit vector.
struct Column {
  Eigen::VectorXd gradient;
  Sign sign = Sign::kFree;
  int pair = -1;   // >= 0: the multiplier nu of a biactive pair's side
  bool side_b = false;
};

struct Fit {
  double residual = kInf;
  Eigen::VectorXd y;  // one entry per column
};

// min ||A y - grad f|| with each column's sign; `pair_signs[i]` (a, b) overrides the biactive sides.
Fit FitMultipliers(const std::vector<Column>& columns, const Eigen::VectorXd& grad,
                   const std::vector<std::pair<Sign, Sign>>& pair_signs) {
  std::vector<std::pair<int, double>> expanded;  // (column, +1 or -1)
  for (int c = 0; c < static_cast<int>(columns.size()); ++c) {
    Sign s = columns[c].sign;
    if (columns[c].pair >= 0) s = columns[c].side_b ? pair_signs[columns[c].pair].second
                                                    : pair_signs[columns[c].pair].first;
    if (s == Sign::kFree || s == Sign::kNonNegative) expanded.push_back({c, 1.0});
    if (s == Sign::kFree || s == Sign::kNonPositive) expanded.push_back({c, -1.0});
  }
  Eigen::MatrixXd A(grad.size(), expanded.size());
  for (size_t e = 0; e < expanded.size(); ++e) A.col(e) = expanded[e].second * columns[expanded[e].first].gradient;
  Fit fit;
  const Eigen::VectorXd z = NonNegativeLeastSquares(A, grad, &fit.residual);
  if (expanded.empty()) fit.residual = grad.size() ? grad.cwiseAbs().maxCoeff() : 0.0;
  fit.y = Eigen::VectorXd::Zero(columns.size());
  for (size_t e = 0; e < expanded.size(); ++e) fit.y[expanded[e].first] += expanded[e].second * z[e];
  return fit;
}

StationarityReport Decide(const Mpcc& mpcc, const Eigen::VectorXd& x, const std::vector<char>& sets,
                          const StationarityOptions& opt, const PrimalDual* solver_multipliers) {
  StationarityReport rep;
  Problem finalized_copy;  // the Jacobian needs the fixed pattern
  if (!mpcc.nlp().finalized()) {
    finalized_copy = mpcc.nlp();
    finalized_copy.Finalize();
  }
  const Problem& nlp = mpcc.nlp().finalized() ? mpcc.nlp() : finalized_copy;
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    PairStationarity ps{static_cast<int>(i), x[p.a], x[p.b], sets[i]};
    if (ps.index_set == 'B') rep.biactive.push_back(static_cast<int>(i));
    rep.pairs.push_back(ps);
  }
  for (const auto& ps : rep.pairs)
    if (ps.index_set == 'X') {
      rep.detail = "pair " + mpcc.pairs()[ps.pair].name + " is not complementary at x";
      return rep;
    }
  Eigen::VectorXd grad(n);
  nlp.CostGradient(x.data(), grad.data());
  std::vector<double> jac(nlp.jacobian_rows().size());
  nlp.JacobianValues(x.data(), jac.data());

  if (n > opt.max_dense_variables) {
    if (!solver_multipliers || solver_multipliers->lambda.size() != m) {
      rep.detail = "too many variables for the multiplier-set test and no solver multipliers";
      return rep;
    }
    // One multiplier vector, the solver's (Ipopt convention L = f + lambda^T g).
    rep.method = "solver multipliers";
    Eigen::VectorXd r = grad;
    for (size_t k = 0; k < jac.size(); ++k)
      r[nlp.jacobian_cols()[k]] += jac[k] * solver_multipliers->lambda[nlp.jacobian_rows()[k]];
    const double tol = opt.multiplier_tolerance * std::max(1.0, r.cwiseAbs().maxCoeff());
    rep.type = StationarityType::kStrong;
    for (auto& ps : rep.pairs) {
      const auto& p = mpcc.pairs()[ps.pair];
      ps.nu_a = r[p.a];
      ps.nu_b = r[p.b];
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
        rep.detail = "limited by biactive pair " + p.name + " (one multiplier vector: a lower bound on the type)";
      }
    }
    if (rep.biactive.empty()) rep.detail = "no biactive pairs: the TNLP KKT point is S-stationary";
    return rep;
  }

  rep.method = "multiplier set";
  // Columns: active rows, active bounds, the fixed pair sides.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, n);
  for (size_t k = 0; k < jac.size(); ++k) J(nlp.jacobian_rows()[k], nlp.jacobian_cols()[k]) += jac[k];
  Eigen::VectorXd g(m);
  nlp.Constraints(x.data(), g.data());
  auto active = [&](double v, double bound) {
    return std::isfinite(bound) && std::abs(v - bound) <= opt.constraint_active_tolerance * std::max(1.0, std::abs(bound));
  };
  // An interior-point solution leaves an active row a slack of mu / lambda (1e-5 for a small
  // multiplier): the solver's multipliers, when given, also mark a row or bound active.
  const bool have_duals = solver_multipliers && solver_multipliers->lambda.size() == m;
  const bool have_bound_duals = solver_multipliers && solver_multipliers->z_lower.size() == n &&
                                solver_multipliers->z_upper.size() == n;
  auto dual_active = [&](double dual, double slack) { return std::abs(dual) > 1e-6 && std::abs(dual) * 1e4 > slack; };
  std::vector<Column> columns;
  std::vector<bool> row_used(m, false);
  for (int r = 0; r < m; ++r) {
    const double l = nlp.g_lower()[r], u = nlp.g_upper()[r];
    const double lam = have_duals ? solver_multipliers->lambda[r] : 0.0;  // Ipopt: lower active -> lambda < 0
    Sign s;
    if (l == u) s = Sign::kFree;
    else if (active(g[r], l) || (std::isfinite(l) && lam < 0 && dual_active(lam, g[r] - l))) s = Sign::kNonNegative;
    else if (active(g[r], u) || (std::isfinite(u) && lam > 0 && dual_active(lam, u - g[r]))) s = Sign::kNonPositive;
    else continue;
    row_used[r] = true;
    columns.push_back({J.row(r).transpose(), s});
  }
  std::vector<int> side_of(n, -1);  // pair index of a pair variable
  std::vector<bool> side_is_b(n, false);
  std::vector<bool> is_pair_variable(n, false);
  for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    is_pair_variable[p.a] = is_pair_variable[p.b] = true;
    const char set = sets[i];
    auto add_side = [&](int var, bool b_side) {
      Column c{Eigen::VectorXd::Unit(n, var), Sign::kFree};
      if (set == 'B') {
        c.pair = static_cast<int>(i);
        c.side_b = b_side;
      }
      columns.push_back(c);
    };
    if (set == 'G' || set == 'B') add_side(p.a, false);
    if (set == 'H' || set == 'B') add_side(p.b, true);
  }
  for (int j = 0; j < n; ++j) {
    if (is_pair_variable[j]) continue;
    const double l = nlp.x_lower()[j], u = nlp.x_upper()[j];
    const double zl = have_bound_duals ? solver_multipliers->z_lower[j] : 0.0;
    const double zu = have_bound_duals ? solver_multipliers->z_upper[j] : 0.0;
    Sign s;
    if (l == u) s = Sign::kFree;
    else if (active(x[j], l) || (std::isfinite(l) && dual_active(zl, x[j] - l))) s = Sign::kNonNegative;
    else if (active(x[j], u) || (std::isfinite(u) && dual_active(zu, u - x[j]))) s = Sign::kNonPositive;
    else continue;
    columns.push_back({Eigen::VectorXd::Unit(n, j), s});
  }
  {
    Eigen::MatrixXd A(n, columns.size());
    for (size_t c = 0; c < columns.size(); ++c) A.col(c) = columns[c].gradient;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    qr.setThreshold(1e-10);
    rep.multipliers_unique = qr.rank() == static_cast<Eigen::Index>(columns.size());
    rep.uniqueness_known = true;
  }
  // Relative to the largest term of grad f = A y (as Ipopt scales its dual infeasibility by
  // the multipliers' size): with multipliers of 1e4 a residual of 1e-4 is a relative 1e-8.
  double scale = std::max(1.0, grad.cwiseAbs().maxCoeff());
  const int nb = static_cast<int>(rep.biactive.size());
  std::vector<std::pair<Sign, Sign>> signs(mpcc.pairs().size(), {Sign::kFree, Sign::kFree});
  auto record = [&](const Fit& fit, StationarityType t) {
    rep.type = t;
    // nu of every pair side: the unit column's multiplier (0 where the side is not fixed)
    for (auto& ps : rep.pairs) ps.nu_a = ps.nu_b = 0.0;
    int c = 0;
    for (int r = 0; r < m; ++r) c += row_used[r];
    for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
      const char set = sets[i];
      if (set == 'G' || set == 'B') rep.pairs[i].nu_a = fit.y[c++];
      if (set == 'H' || set == 'B') rep.pairs[i].nu_b = fit.y[c++];
    }
  };
  // W: any multiplier vector at all (the TNLP's KKT conditions).
  const Fit weak = FitMultipliers(columns, grad, signs);
  for (size_t c = 0; c < columns.size(); ++c)
    scale = std::max(scale, std::abs(weak.y[c]) * columns[c].gradient.cwiseAbs().maxCoeff());
  const double tol = opt.kkt_tolerance * scale;
  rep.kkt_residual = weak.residual;
  if (weak.residual > tol) {
    rep.detail = "no multiplier vector satisfies the TNLP's KKT conditions (residual " +
                 std::to_string(weak.residual) + "): not a stationary point, or a constraint qualification fails";
    return rep;
  }
  record(weak, StationarityType::kWeak);
  // S: every biactive nu >= 0.
  for (int i : rep.biactive) signs[i] = {Sign::kNonNegative, Sign::kNonNegative};
  const Fit strong = FitMultipliers(columns, grad, signs);
  if (strong.residual <= tol) {
    record(strong, StationarityType::kStrong);
    rep.detail = nb == 0 ? "no biactive pairs: the TNLP KKT point is S-stationary"
                         : "some multiplier vector has nu_G, nu_H >= 0 on every biactive pair";
    return rep;
  }
  double patterns_m = std::pow(3.0, nb);
  if (nb > opt.max_enumerated_biactive || patterns_m * n > opt.max_enumeration_work) {
    rep.detail = "not S; M and C not tried (" + std::to_string(nb) + " biactive pairs, " + std::to_string(n) +
                 " variables)";
    return rep;
  }
  // M: per biactive pair, nu_G = 0, or nu_H = 0, or both >= 0 (3^nb patterns).
  const std::pair<Sign, Sign> m_cases[3] = {{Sign::kZero, Sign::kFree},
                                            {Sign::kFree, Sign::kZero},
                                            {Sign::kNonNegative, Sign::kNonNegative}};
  long patterns = 1;
  for (int k = 0; k < nb; ++k) patterns *= 3;
  for (long code = 0; code < patterns; ++code) {
    long c = code;
    for (int k = 0; k < nb; ++k, c /= 3) signs[rep.biactive[k]] = m_cases[c % 3];
    const Fit fit = FitMultipliers(columns, grad, signs);
    if (fit.residual <= tol) {
      record(fit, StationarityType::kMordukhovich);
      rep.detail = "not S (no multiplier vector has both signs on every biactive pair); M proven";
      return rep;
    }
  }
  // C: per biactive pair, both >= 0 or both <= 0 (2^nb patterns).
  const std::pair<Sign, Sign> c_cases[2] = {{Sign::kNonNegative, Sign::kNonNegative},
                                            {Sign::kNonPositive, Sign::kNonPositive}};
  for (long code = 0; code < (1L << nb); ++code) {
    for (int k = 0; k < nb; ++k) signs[rep.biactive[k]] = c_cases[(code >> k) & 1];
    const Fit fit = FitMultipliers(columns, grad, signs);
    if (fit.residual <= tol) {
      record(fit, StationarityType::kClarke);
      rep.detail = "not M; C proven (nu_G nu_H >= 0 on every biactive pair)";
      return rep;
    }
  }
  rep.detail = "not C: every multiplier vector has nu_G nu_H < 0 on some biactive pair";
  return rep;
}

}  // namespace

StationarityReport DecideStationarity(const Mpcc& mpcc, const Eigen::VectorXd& x, const StationarityOptions& opt,
                                      const PrimalDual* solver_multipliers) {
  return Decide(mpcc, x, IndexSets(mpcc, x, opt.active_tolerance), opt, solver_multipliers);
}

StationarityReport AnalyzeStationarity(const Mpcc& mpcc, const Eigen::VectorXd& x, NlpSolver& solver,
                                       const StationarityOptions& opt) {
  const std::vector<char> sets = IndexSets(mpcc, x, opt.active_tolerance);
  Problem tnlp = mpcc.nlp();
  for (size_t i = 0; i < mpcc.pairs().size(); ++i) {
    const auto& p = mpcc.pairs()[i];
    if (sets[i] == 'X') {
      StationarityReport rep = Decide(mpcc, x, sets, opt, nullptr);
      return rep;
    }
    if (sets[i] == 'G' || sets[i] == 'B') tnlp.x_lower()[p.a] = tnlp.x_upper()[p.a] = 0.0;
    if (sets[i] == 'H' || sets[i] == 'B') tnlp.x_lower()[p.b] = tnlp.x_upper()[p.b] = 0.0;
  }
  tnlp.Finalize();
  PrimalDual start;
  start.x = x.cwiseMax(tnlp.x_lower()).cwiseMin(tnlp.x_upper());
  SolverOptions so;
  so.tolerance = 1e-10;
  so.constraint_tolerance = 1e-10;
  SolveResult r = solver.Solve(tnlp, start, so, {});
  if (!Succeeded(r.status)) {
    StationarityReport rep;
    rep.detail = "tightened NLP not solved (" + ToString(r.status) + "): MPEC-LICQ may fail";
    return rep;
  }
  StationarityReport rep = Decide(mpcc, r.solution.x, sets, opt, &r.solution);
  rep.tnlp_solved = true;
  rep.tnlp_x = r.solution.x;
  return rep;
}

}  // namespace footfall::cito
