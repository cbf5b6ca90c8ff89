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

/// @brief 0 <= x[a] ⊥ x[b] >= 0. A pair stated on functions keeps them: the
/// complementarity measure is evaluated on G(x), H(x) themselves, not on their slacks.
struct ComplementarityPair {
  std::string name;
  int a = -1;
  int b = -1;  ///< == a for a self-pair 0 <= x ⊥ x >= 0 (that is, x = 0)
  std::shared_ptr<LocalFunction> G;  ///< the function lifted into x[a]; null if a is the user's variable
  std::shared_ptr<LocalFunction> H;  ///< the function lifted into x[b]; null if b is the user's variable
};

/// @brief How far a point is from complementarity, scale-free (59.3.5).
///
/// The natural residual max_i |min(G_i, H_i)| is zero exactly on the complementarity set and
/// does not depend on how large the partner is: a = 1.8e-11 next to b = 1e5 is complementary to
/// 1.8e-11, although a b = 1.8e-6. Success tests use it; the product is information only.
struct ComplementarityMeasure {
  double natural_residual = 0.0;  ///< max_i |min(G_i, H_i)| (also >= every sign violation)
  double sign_violation = 0.0;    ///< max_i max(0, -G_i, -H_i)
  double product = 0.0;           ///< max_i |G_i H_i| (the homotopies' own measure; information only)
  int worst_pair = -1;            ///< the pair with the largest natural residual (-1: no pairs)
};

/// @brief An MPCC: an NLP plus complementarity pairs on its variables.
class Mpcc {
 public:
  /// The NLP without the complementarity condition (variables, constraints, costs).
  Problem& nlp() { return nlp_; }
  const Problem& nlp() const { return nlp_; }

  /// Declares 0 <= x[a] ⊥ x[b] >= 0 and tightens both lower bounds to 0. Use this form when
  /// both sides are variables of the problem; a == b (a self-pair) states x[a] = 0.
  void AddComplementarity(const std::string& name, int a, int b);
  /// Declares 0 <= G(x) ⊥ H(x) >= 0 for scalar functions G, H (each lifted to a slack
  /// s = f(x) >= 0). Use this form when a side is an expression. Stating a pair of variables
  /// this way (G(x) = x_i) gives the same answer, with two more variables and rows: the
  /// slacks start at G(x0), H(x0) when the start holds only the user's variables.
  void AddComplementarity(const std::string& name, std::shared_ptr<LocalFunction> G,
                          std::shared_ptr<LocalFunction> H);
  /// Adds a variable s >= 0 and the row f(x) - s = 0; returns the index of s.
  int AddLiftedSlack(const std::string& name, std::shared_ptr<LocalFunction> f, double initial = 0.0);

  const std::vector<ComplementarityPair>& pairs() const { return pairs_; }

  /// Sets every lifted slack of x to max(f(x), 0), in order of creation.
  void InitializeSlacks(Eigen::VectorXd& x) const;

  /// max_i max(|a_i b_i|, -a_i, -b_i) at x, on the pair variables: the homotopies' own
  /// measure (a stage with parameter eps tolerates a b <= eps). Not a success test.
  double MaxComplementarityViolation(const double* x) const;

  /// The natural residual, sign violations and products at x (dim nlp().num_variables()).
  /// `on_functions`: evaluate lifted sides as G(x), H(x) (true) or read their slacks (false).
  ComplementarityMeasure Measure(const double* x, bool on_functions = true) const;
  /// (G_i(x), H_i(x)) of pair i; lifted sides evaluated on their functions.
  std::pair<double, double> PairValues(int i, const double* x, bool on_functions = true) const;

  /// Number of variables the user declared (all but the lifted slacks).
  int num_user_variables() const { return nlp_.num_variables() - static_cast<int>(slacks_.size()); }
  /// A full start vector from one over the user's own variables (dim num_user_variables(), in
  /// index order, slacks skipped): the slacks are filled in as max(f(x), 0).
  Eigen::VectorXd ExpandUserStart(const Eigen::VectorXd& user_x) const;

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
