// Ipopt linear solver "ldl": a sparse LDL^T with static 2x2 pivots in an AMD
// order, behind Ipopt's MA27 loader entry points (ldl_kkt_solver.cc says why).
#pragma once

#include <memory>
#include <vector>

namespace footfall::cito {

/// Sizes of the blocks of Ipopt's KKT matrix, in the order of Ipopt's
/// StdAugSystemSolver: variables x, slacks s (one per inequality), equality
/// rows c, inequality rows d. x counts the variables Ipopt keeps (it removes
/// fixed ones); the factorization takes the x block as what c and d leave, so
/// the restoration phase's larger systems are covered too.
struct KktBlockSizes {
  int x = -1;  ///< < 0: unknown (no pairs; a zero pivot is reported singular); a matrix whose x block is smaller does not fit
  int c = 0;
  int d = 0;
};

/// The factorization of one KKT pattern: analysed once, factored and solved
/// at every interior-point iteration.
///
/// Each constraint row is paired with a variable it couples (an inequality
/// with its slack, an equality with a variable found by bipartite matching),
/// and the pair is eliminated as one 2x2 pivot [h a; a 0], whose determinant
/// -a^2 keeps it regular although the constraint's diagonal is zero. The pairs
/// and the remaining rows are ordered by AMD on the compressed graph; the
/// order is fixed, so no pivoting happens at factorization time and the
/// inertia is the sign count of the block diagonal (Sylvester's law).
class LdlKktFactorization {
 public:
  /// Pattern: nz triplets (1-based, one triangle, duplicates summed).
  /// Returns false for an index out of range.
  bool Analyze(int n, int nz, const int* irn, const int* icn, const KktBlockSizes& blocks);
  /// Factorizes with the triplet values. Returns false if the matrix is
  /// numerically singular; otherwise sets the number of negative eigenvalues.
  bool Factor(const double* values, int* negative_eigenvalues);
  /// Solves in place, refining against the true matrix after a regularized
  /// factorization.
  void Solve(double* rhs);

  int dimension() const { return n_; }
  long factor_entries() const { return static_cast<long>(li_.size()); }
  int regularized_pivots() const { return regularized_; }

 private:
  void Backsolve(double* w) const;
  void SolveFactored(const double* b, double* x);

  int n_ = 0, nz_ = 0, nb_ = 0;
  std::vector<int> block_of_, slot_of_;   // row -> block, row -> 0/1 within it
  std::vector<int> block_rows_;           // block -> its rows (2 per block, -1: none)
  std::vector<int> sign_;                 // row -> +1 / -1 / 0 (unknown)
  // Block pattern of P A P' (both triangles), and where each triplet goes.
  std::vector<int> bp_, bi_;
  std::vector<int> entry_slot_;    // triplet -> 4 * block entry + 2 * row slot + column slot
  std::vector<int> entry_mirror_;  // the transposed slot within a diagonal block, or -1
  std::vector<int> diag_entry_;    // block -> its diagonal block entry
  std::vector<double> bx_;         // block values, 4 per entry
  std::vector<double> row_scale_;  // row -> largest |entry|
  // L by block columns (4 doubles per block), block diagonal inverse.
  std::vector<int> lp_, parent_, lnz_, li_;
  std::vector<double> lx_, dinv_;
  std::vector<double> y_, w_, r_, x_;
  std::vector<int> flag_, pattern_;
  // Row and column per triplet (0-based).
  std::vector<int> irn_, icn_;
  // The true matrix for refinement, both triangles by rows: row i's entries [rp_[i], rp_[i + 1])
  // are the triplets t touching it in increasing t, with the other index and the value, so a
  // gathered row sums in the order of a scatter over the triplets (the same numbers).
  std::vector<int> rp_, rt_, rcol_;
  std::vector<double> rval_;
  int regularized_ = 0;
};

/// Registers the solver as Ipopt's MA27 (once per process) and keeps the
/// factorizations Ipopt analyses on this thread while it lives. Ipopt's option
/// linear_solver=ma27 then factors with it; outside a scope the analysis
/// fails with an error status.
class LdlKktScope {
 public:
  explicit LdlKktScope(const KktBlockSizes& blocks);
  ~LdlKktScope();
  LdlKktScope(const LdlKktScope&) = delete;
  LdlKktScope& operator=(const LdlKktScope&) = delete;

  const KktBlockSizes& blocks() const { return blocks_; }
  /// A new factorization owned by this scope, and its index.
  int Add();
  LdlKktFactorization* at(int index);

 private:
  KktBlockSizes blocks_;
  std::vector<std::unique_ptr<LdlKktFactorization>> factorizations_;
  LdlKktScope* previous_;
};

}  // namespace footfall::cito
