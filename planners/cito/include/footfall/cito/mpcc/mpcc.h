#pragma once
/// @file mpcc.h
/// @brief Mathematical Program with Complementarity Constraints (59.3.5):
///
///   min f(x)  s.t.  g_l <= g(x) <= g_u,  x_l <= x <= x_u,  0 <= G_i(x) ⊥ H_i(x) >= 0.
///
/// Complementarity is always stated on a pair of variables (a_i, b_i) with
/// a_i, b_i >= 0. A pair of general functions G(x), H(x) is lifted into slack
/// variables s_G = G(x), s_H = H(x) (equality rows), the usual lifting that
/// lets the NLP solver treat the signs as simple bounds.

#include <memory>
#include <string>
#include <vector>

#include "footfall/cito/nlp/problem.h"

namespace footfall::cito {

/// @brief 0 <= x[a] ⊥ x[b] >= 0.
struct ComplementarityPair {
  std::string name;
  int a = -1;
  int b = -1;
};

/// @brief An MPCC: an NLP plus complementarity pairs on its variables.
class Mpcc {
 public:
  /// The NLP without the complementarity condition (variables, constraints, costs).
  Problem& nlp() { return nlp_; }
  const Problem& nlp() const { return nlp_; }

  /// Declares 0 <= x[a] ⊥ x[b] >= 0 and tightens both lower bounds to 0.
  void AddComplementarity(const std::string& name, int a, int b);
  /// Declares 0 <= G(x) ⊥ H(x) >= 0 for scalar functions G, H (lifted to slacks).
  void AddComplementarity(const std::string& name, std::shared_ptr<LocalFunction> G,
                          std::shared_ptr<LocalFunction> H);
  /// Adds a variable s >= 0 and the row f(x) - s = 0; returns the index of s.
  int AddLiftedSlack(const std::string& name, std::shared_ptr<LocalFunction> f, double initial = 0.0);

  const std::vector<ComplementarityPair>& pairs() const { return pairs_; }

  /// Sets every lifted slack of x to max(f(x), 0), in order of creation.
  void InitializeSlacks(Eigen::VectorXd& x) const;

  /// max_i max(|a_i b_i|, -a_i, -b_i) at x.
  double MaxComplementarityViolation(const double* x) const;

 private:
  Problem nlp_;
  std::vector<ComplementarityPair> pairs_;
  std::vector<std::pair<int, std::shared_ptr<LocalFunction>>> slacks_;
};

/// @brief f(x) - s as a LocalFunction over (vars(f), s): the lifting row.
class SlackDifference final : public LocalFunction {
 public:
  SlackDifference(std::shared_ptr<LocalFunction> f, int slack);
  void Evaluate(const double* x, double* y) const override;
  void Jacobian(const double* x, double* y, double* J) const override;
  void Hessian(const double* x, const double* w, double* H) const override;
  /// Forwards to f's pattern derivatives (a lifted phi keeps its terrain-edge entries).
  bool PatternDerivatives(const double* x, const double* w, double* y, double* J, double* H) const override;

 private:
  std::shared_ptr<LocalFunction> f_;
  mutable std::vector<double> buffer_;
};

}  // namespace footfall::cito
