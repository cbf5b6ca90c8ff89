// Ipopt's KKT solves by a sparse LDL^T with static 2x2 pivots, plugged in
// through the MA27 entry points of Ipopt's linear-solver loader (HSLLoader.h,
// LSL_setMA27).
//
// Why: MUMPS, the only linear solver of Debian's Ipopt 3.11, spends about 1 ms
// per factorization on these KKT systems (a few hundred to a few thousand rows,
// many one- or two-variable fronts), which was most of every interior-point
// iteration (BENCHMARKS.md). An up-looking LDL^T (Davis, "Direct Methods for
// Sparse Linear Systems", 2006, ch. 4) in SuiteSparse AMD's fill-reducing order
// factors the same matrices in tens of microseconds.
//
// Without pivoting, a constraint row (zero diagonal) ordered before the
// variables it couples gives a zero pivot although the KKT matrix is regular.
// So each constraint row is eliminated together with a partner variable as one
// 2x2 pivot (the "static 2x2 pivots" of Duff and Pralet 2005, here with a
// structural matching): an inequality with its slack, an equality with a
// variable of its row. A variable's pivot that is still negligible (a variable
// without curvature) is replaced by +rho, and the solve refines against the
// true matrix: the dynamic regularization of quasi-definite solvers (Altman and
// Gondzio 1999). A constraint's negligible pivot (its row dependent on those
// before it, or a pair whose partner coefficient vanished) is reported as
// singular, as MA27 does, so that Ipopt perturbs the constraint block (delta_c)
// and factors again. Regularizing it with -rho too left Ipopt a step with
// 1/rho-sized components along the dependent direction, which it cut in the
// line search while raising the Hessian perturbation (to 1e18 on
// hopper_hop_towr, 8.6 factorizations per iteration; docs/linear_solver.md).
// Without the block sizes (a matrix that does not match the hint) there are no
// pairs and every negligible pivot is reported as singular.
#include "footfall/cito/nlp/ldl_kkt_solver.h"

#include <HSLLoader.h>
#include <amd.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <utility>

namespace footfall::cito {
namespace {

// A pivot below kNegligible times the largest entry of its rows is numerically
// zero; it becomes kRegularization times that entry, with the row's sign.
constexpr double kNegligible = 1e-13;
constexpr double kRegularization = 1e-9;
constexpr double kCancellation = 1e-10;  // a 2x2 determinant with 10 digits lost
constexpr int kMaxRefinements = 10;

thread_local LdlKktScope* current_scope = nullptr;

// 2x2 blocks, row-major: [0 1; 2 3].
inline void MulSub(const double* a, const double* b, double* c) {  // c -= a b
  c[0] -= a[0] * b[0] + a[1] * b[2];
  c[1] -= a[0] * b[1] + a[1] * b[3];
  c[2] -= a[2] * b[0] + a[3] * b[2];
  c[3] -= a[2] * b[1] + a[3] * b[3];
}
inline void TransMul(const double* a, const double* b, double* c) {  // c = a' b
  c[0] = a[0] * b[0] + a[2] * b[2];
  c[1] = a[0] * b[1] + a[2] * b[3];
  c[2] = a[1] * b[0] + a[3] * b[2];
  c[3] = a[1] * b[1] + a[3] * b[3];
}

// Maximum bipartite matching of equality rows to variables (Kuhn's augmenting
// paths): row r may take variable v if K(r, v) is structurally nonzero.
bool Augment(int r, const std::vector<std::vector<int>>& adj, std::vector<int>& owner, std::vector<int>& seen,
             int stamp) {
  for (int v : adj[r]) {
    if (seen[v] == stamp) continue;
    seen[v] = stamp;
    if (owner[v] < 0 || Augment(owner[v], adj, owner, seen, stamp)) {
      owner[v] = r;
      return true;
    }
  }
  return false;
}

}  // namespace

bool LdlKktFactorization::Analyze(int n, int nz, const int* irn, const int* icn, const KktBlockSizes& blocks) {
  n_ = n;
  nz_ = nz;
  irn_.resize(nz);
  icn_.resize(nz);
  for (int t = 0; t < nz; ++t) {
    irn_[t] = irn[t] - 1;
    icn_[t] = icn[t] - 1;
    if (irn_[t] < 0 || icn_[t] < 0 || irn_[t] >= n || icn_[t] >= n) return false;
  }
  // Row kinds: x and s rows positive, c and d rows negative.
  sign_.assign(n, 0);
  // The constraint blocks keep their sizes in every KKT system Ipopt builds
  // for this problem; the variable block grows in the restoration phase (its
  // n and p variables), so it is whatever remains.
  const int nd = blocks.d, nc = blocks.c, nx = n - 2 * blocks.d - blocks.c;
  const bool known = blocks.x >= 0 && nx >= blocks.x;  // else the matrix does not fit the hint
  if (known)
    for (int r = 0; r < n; ++r) sign_[r] = r < nx + nd ? 1 : -1;

  // Pairs: inequality row nx+nd+nc+i with slack nx+i (the -I block); equality
  // rows by matching to variables.
  std::vector<int> partner(n, -1);
  if (known) {
    std::vector<std::vector<int>> adj(nc);
    for (int t = 0; t < nz; ++t) {
      int i = irn_[t], j = icn_[t];
      if (i < j) std::swap(i, j);
      if (i >= nx + nd && i < nx + nd + nc && j < nx) adj[i - nx - nd].push_back(j);
      if (i >= nx + nd + nc && j == i - nd - nc) partner[i] = j, partner[j] = i;
    }
    std::vector<int> owner(nx, -1), seen(nx, -1);
    for (int r = 0; r < nc; ++r) {
      auto& a = adj[r];
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
      Augment(r, adj, owner, seen, r);
    }
    for (int v = 0; v < nx; ++v)
      if (owner[v] >= 0) partner[v] = nx + nd + owner[v], partner[nx + nd + owner[v]] = v;
  }

  // Blocks of one or two rows (slot 0 the variable, slot 1 the constraint).
  block_of_.assign(n, -1);
  slot_of_.assign(n, 0);
  std::vector<int> rows;  // 2 per block, -1: the padding of a single row
  for (int r = 0; r < n; ++r) {
    if (block_of_[r] >= 0) continue;
    const int b = static_cast<int>(rows.size() / 2);
    const int p = partner[r];
    const int first = (p >= 0 && sign_[p] > 0) ? p : r;
    const int second = p >= 0 ? (first == r ? p : r) : -1;
    rows.push_back(first);
    rows.push_back(second);
    block_of_[first] = b;
    slot_of_[first] = 0;
    if (second >= 0) block_of_[second] = b, slot_of_[second] = 1;
  }
  const int nb = static_cast<int>(rows.size() / 2);
  nb_ = nb;

  // Block graph (both triangles, diagonal included) and its AMD order.
  std::vector<std::pair<int, int>> links;  // (column, row)
  links.reserve(2 * nz + nb);
  for (int b = 0; b < nb; ++b) links.emplace_back(b, b);
  for (int t = 0; t < nz; ++t) {
    const int bi = block_of_[irn_[t]], bj = block_of_[icn_[t]];
    links.emplace_back(bj, bi);
    links.emplace_back(bi, bj);
  }
  std::sort(links.begin(), links.end());
  links.erase(std::unique(links.begin(), links.end()), links.end());
  std::vector<int> ap(nb + 1, 0), ai;
  ai.reserve(links.size());
  for (const auto& [c, r] : links) ++ap[c + 1], ai.push_back(r);
  for (int c = 0; c < nb; ++c) ap[c + 1] += ap[c];
  std::vector<int> perm(nb), pinv(nb);
  double control[AMD_CONTROL], info[AMD_INFO];
  amd_defaults(control);
  const int st = amd_order(nb, ap.data(), ai.data(), perm.data(), control, info);
  if (st != AMD_OK && st != AMD_OK_BUT_JUMBLED) return false;
  for (int k = 0; k < nb; ++k) pinv[perm[k]] = k;

  // Renumber blocks in elimination order.
  block_rows_.assign(2 * nb, -1);
  for (int b = 0; b < nb; ++b) {
    block_rows_[2 * pinv[b]] = rows[2 * b];
    block_rows_[2 * pinv[b] + 1] = rows[2 * b + 1];
  }
  for (int r = 0; r < n; ++r) block_of_[r] = pinv[block_of_[r]];

  // Upper block pattern in the new numbering: column max(I, J), row min.
  std::vector<std::pair<int, int>> upper;
  upper.reserve(links.size() / 2 + nb);
  for (const auto& [c, r] : links) {
    const int I = pinv[r], J = pinv[c];
    if (I <= J) upper.emplace_back(J, I);
  }
  std::sort(upper.begin(), upper.end());
  bp_.assign(nb + 1, 0);
  bi_.clear();
  for (const auto& [c, r] : upper) ++bp_[c + 1], bi_.push_back(r);
  for (int c = 0; c < nb; ++c) bp_[c + 1] += bp_[c];
  auto entry = [&](int row_block, int col_block) {
    const auto it = std::lower_bound(upper.begin() + bp_[col_block], upper.begin() + bp_[col_block + 1],
                                     std::make_pair(col_block, row_block));
    return static_cast<int>(it - upper.begin());
  };
  entry_slot_.resize(nz);
  entry_mirror_.resize(nz);
  for (int t = 0; t < nz; ++t) {
    int I = block_of_[irn_[t]], J = block_of_[icn_[t]];
    int si = slot_of_[irn_[t]], sj = slot_of_[icn_[t]];
    if (I > J) std::swap(I, J), std::swap(si, sj);
    const int e = entry(I, J);
    entry_slot_[t] = 4 * e + 2 * si + sj;
    entry_mirror_[t] = (I == J && si != sj) ? 4 * e + 2 * sj + si : -1;
  }
  diag_entry_.resize(nb);
  for (int k = 0; k < nb; ++k) diag_entry_[k] = entry(k, k);

  // Elimination tree and column counts of the block L (Davis 2006, 4.1).
  parent_.assign(nb, -1);
  flag_.assign(nb, -1);
  lnz_.assign(nb, 0);
  for (int k = 0; k < nb; ++k) {
    flag_[k] = k;
    for (int p = bp_[k]; p < bp_[k + 1]; ++p)
      for (int i = bi_[p]; i < k && flag_[i] != k; i = parent_[i]) {
        if (parent_[i] < 0) parent_[i] = k;
        ++lnz_[i];
        flag_[i] = k;
      }
  }
  lp_.assign(nb + 1, 0);
  for (int k = 0; k < nb; ++k) lp_[k + 1] = lp_[k] + lnz_[k];
  li_.assign(lp_[nb], 0);
  lx_.assign(4 * static_cast<size_t>(lp_[nb]), 0.0);
  bx_.assign(4 * bi_.size(), 0.0);
  dinv_.assign(4 * static_cast<size_t>(nb), 0.0);
  y_.assign(4 * static_cast<size_t>(nb), 0.0);
  w_.assign(2 * static_cast<size_t>(nb), 0.0);
  pattern_.assign(nb, 0);
  r_.assign(n, 0.0);
  x_.assign(n, 0.0);
  row_scale_.assign(n, 0.0);
  rp_.assign(n + 1, 0);
  for (int t = 0; t < nz; ++t) {
    ++rp_[irn_[t] + 1];
    if (irn_[t] != icn_[t]) ++rp_[icn_[t] + 1];
  }
  for (int r = 0; r < n; ++r) rp_[r + 1] += rp_[r];
  rt_.resize(rp_[n]);
  rcol_.resize(rp_[n]);
  rval_.assign(rp_[n], 0.0);
  std::vector<int> next(rp_.begin(), rp_.end() - 1);
  for (int t = 0; t < nz; ++t) {
    const int i = irn_[t], j = icn_[t];
    rt_[next[i]] = t, rcol_[next[i]++] = j;
    if (i != j) rt_[next[j]] = t, rcol_[next[j]++] = i;
  }
  return true;
}

bool LdlKktFactorization::Factor(const double* values, int* negative_eigenvalues) {
  const int nb = nb_;
  std::fill(bx_.begin(), bx_.end(), 0.0);
  std::fill(row_scale_.begin(), row_scale_.end(), 0.0);
  for (int t = 0; t < nz_; ++t) {
    bx_[entry_slot_[t]] += values[t];
    if (entry_mirror_[t] >= 0) bx_[entry_mirror_[t]] += values[t];
    const double a = std::abs(values[t]);
    row_scale_[irn_[t]] = std::max(row_scale_[irn_[t]], a);
    row_scale_[icn_[t]] = std::max(row_scale_[icn_[t]], a);
  }
  for (int k = 0; k < nb; ++k)
    if (block_rows_[2 * k + 1] < 0) bx_[4 * diag_entry_[k] + 3] = 1.0;  // the padding row

  regularized_ = 0;
  int negative = 0;
  double* y = y_.data();
  for (int k = 0; k < nb; ++k) {
    // Row k of L: scatter column k of the upper pattern, and find which
    // earlier columns reach it through the elimination tree.
    int top = nb;
    flag_[k] = k;
    lnz_[k] = 0;
    for (int p = bp_[k]; p < bp_[k + 1]; ++p) {
      int i = bi_[p];
      for (int q = 0; q < 4; ++q) y[4 * i + q] += bx_[4 * p + q];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    double d[4] = {y[4 * k], y[4 * k + 1], y[4 * k + 2], y[4 * k + 3]};
    std::fill(y + 4 * k, y + 4 * k + 4, 0.0);
    for (; top < nb; ++top) {
      const int i = pattern_[top];
      double yi[4] = {y[4 * i], y[4 * i + 1], y[4 * i + 2], y[4 * i + 3]};
      std::fill(y + 4 * i, y + 4 * i + 4, 0.0);
      const int end = lp_[i] + lnz_[i];
      for (int p = lp_[i]; p < end; ++p) MulSub(&lx_[4 * p], yi, y + 4 * li_[p]);
      double* l = &lx_[4 * end];  // L(k, i) = yi' D_i^{-1}
      TransMul(yi, &dinv_[4 * i], l);
      MulSub(l, yi, d);
      li_[end] = k;
      ++lnz_[i];
    }
    // Pivot: regularize a negligible variable pivot (a constraint's is singular), count
    // negative eigenvalues.
    const int r0 = block_rows_[2 * k], r1 = block_rows_[2 * k + 1];
    double* di = &dinv_[4 * k];
    if (r1 < 0) {
      const double scale = row_scale_[r0] > 0 ? row_scale_[r0] : 1.0;
      if (!(std::abs(d[0]) > kNegligible * scale)) {
        if (sign_[r0] <= 0 || !std::isfinite(d[0])) return false;  // unknown, or a constraint's
        d[0] = sign_[r0] * kRegularization * scale;
        ++regularized_;
      }
      negative += d[0] < 0.0;
      di[0] = 1.0 / d[0];
      di[1] = di[2] = 0.0;
      di[3] = 1.0;
    } else {
      // A pair [h b; b c] (h the variable's, c the constraint's diagonal) is
      // regular when the partner coefficient b anchors the constraint row (not
      // negligible against that row) and the determinant has not cancelled.
      // (Not against h: a slack's h can be 1e13 near its bound, and then the
      // Schur pivot c - b^2/h = -1e-13 is real, not to be regularized.)
      // Otherwise a negligible variable diagonal is regularized on its own, and a negligible
      // constraint diagonal of an unanchored pair is singular.
      const double b = 0.5 * (d[1] + d[2]);
      const double s0 = row_scale_[r0] > 0 ? row_scale_[r0] : 1.0, s1 = row_scale_[r1] > 0 ? row_scale_[r1] : 1.0;
      double det = d[0] * d[3] - b * b;
      const bool anchored = std::abs(b) > kNegligible * s1;
      if (!std::isfinite(det)) return false;
      if (!(anchored && std::abs(det) > kCancellation * (std::abs(d[0] * d[3]) + b * b))) {
        if (!(std::abs(d[0]) > kNegligible * s0)) d[0] = sign_[r0] * kRegularization * s0;
        if (!anchored && !(std::abs(d[3]) > kNegligible * s1)) return false;  // the constraint's: singular
        det = d[0] * d[3] - b * b;
        if (!(std::abs(det) > kCancellation * (std::abs(d[0] * d[3]) + b * b))) {
          d[0] += sign_[r0] * kRegularization * s0;
          d[3] += sign_[r1] * kRegularization * s1;
          det = d[0] * d[3] - b * b;
        }
        ++regularized_;
        if (!(std::abs(det) > 0.0)) return false;
      }
      negative += det < 0.0 ? 1 : (d[0] + d[3] < 0.0 ? 2 : 0);
      di[0] = d[3] / det;
      di[1] = di[2] = -b / det;
      di[3] = d[0] / det;
    }
  }
  // The true matrix, for the solves' refinement; only a regularized factorization needs it.
  if (regularized_ > 0)
    for (size_t e = 0; e < rt_.size(); ++e) rval_[e] = values[rt_[e]];
  *negative_eigenvalues = negative;
  return true;
}

void LdlKktFactorization::Backsolve(double* w) const {
  const int nb = nb_;
  for (int j = 0; j < nb; ++j) {
    const double w0 = w[2 * j], w1 = w[2 * j + 1];
    for (int p = lp_[j]; p < lp_[j] + lnz_[j]; ++p) {
      const double* l = &lx_[4 * p];
      w[2 * li_[p]] -= l[0] * w0 + l[1] * w1;
      w[2 * li_[p] + 1] -= l[2] * w0 + l[3] * w1;
    }
  }
  for (int j = 0; j < nb; ++j) {
    const double* di = &dinv_[4 * j];
    const double w0 = w[2 * j], w1 = w[2 * j + 1];
    w[2 * j] = di[0] * w0 + di[1] * w1;
    w[2 * j + 1] = di[2] * w0 + di[3] * w1;
  }
  for (int j = nb - 1; j >= 0; --j) {
    double w0 = w[2 * j], w1 = w[2 * j + 1];
    for (int p = lp_[j]; p < lp_[j] + lnz_[j]; ++p) {
      const double* l = &lx_[4 * p];
      const double u0 = w[2 * li_[p]], u1 = w[2 * li_[p] + 1];
      w0 -= l[0] * u0 + l[2] * u1;
      w1 -= l[1] * u0 + l[3] * u1;
    }
    w[2 * j] = w0;
    w[2 * j + 1] = w1;
  }
}

void LdlKktFactorization::SolveFactored(const double* b, double* x) {
  double* w = w_.data();
  for (int s = 0; s < 2 * nb_; ++s) w[s] = block_rows_[s] >= 0 ? b[block_rows_[s]] : 0.0;
  Backsolve(w);
  for (int s = 0; s < 2 * nb_; ++s)
    if (block_rows_[s] >= 0) x[block_rows_[s]] = w[s];
}

void LdlKktFactorization::Solve(double* rhs) {
  double *x = x_.data(), *r = r_.data();
  SolveFactored(rhs, x);
  if (regularized_ > 0) {
    double bn = 0.0;
    for (int k = 0; k < n_; ++k) bn = std::max(bn, std::abs(rhs[k]));
    double last = INFINITY;
    for (int it = 0; it < kMaxRefinements; ++it) {
      // r = rhs - K x, gathered by rows: no read-modify-write of r per triplet.
      double rn = 0.0;
      for (int i = 0; i < n_; ++i) {
        double ri = rhs[i];
        for (int e = rp_[i]; e < rp_[i + 1]; ++e) ri -= rval_[e] * x[rcol_[e]];
        r[i] = ri;
        rn = std::max(rn, std::abs(ri));
      }
      if (rn <= 1e-15 * bn || rn >= 0.5 * last) break;
      last = rn;
      SolveFactored(r, r);
      for (int k = 0; k < n_; ++k) x[k] += r[k];
    }
  }
  std::copy(x, x + n_, rhs);
}

// --- The MA27 entry points Ipopt's Ma27TSolverInterface calls -------------
// IKEEP[0] (analysis) and IW[0] (factorization, solve) carry the index of the
// factorization in the current scope; A[0, NZ) holds the values.
namespace {

using Int = ipfint;

LdlKktFactorization* Lookup(Int index) { return current_scope ? current_scope->at(index) : nullptr; }

extern "C" void LdlMa27Id(Int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
}

extern "C" void LdlMa27Ad(Int* N, Int* NZ, const Int* IRN, const Int* ICN, Int*, Int*, Int* IKEEP, Int*,
                          Int* NSTEPS, Int*, Int*, double*, Int* INFO, double* OPS) {
  std::fill(INFO, INFO + 20, 0);
  if (current_scope == nullptr) {
    INFO[0] = -1;  // used outside an LdlKktScope: nowhere to keep the factors
    return;
  }
  const int index = current_scope->Add();
  if (!current_scope->at(index)->Analyze(*N, *NZ, IRN, ICN, current_scope->blocks())) {
    INFO[0] = 1;  // an index out of range: Ipopt reports it as a fatal error
    return;
  }
  IKEEP[0] = index;
  INFO[4] = 1;  // NRLNEC: Ipopt's A needs only the NZ values
  INFO[5] = 2;  // NIRNEC: IW carries the index
  *NSTEPS = 1;
  *OPS = 0.0;
}

extern "C" void LdlMa27Bd(Int*, Int*, const Int*, const Int*, double* A, Int*, Int* IW, Int*, Int* IKEEP, Int*,
                          Int* MAXFRT, Int*, Int*, double*, Int* INFO) {
  std::fill(INFO, INFO + 20, 0);
  *MAXFRT = 1;
  LdlKktFactorization* f = Lookup(IKEEP[0]);
  if (f == nullptr) {
    INFO[0] = -1;
    return;
  }
  IW[0] = IKEEP[0];
  int negative = 0;
  if (!f->Factor(A, &negative)) {
    INFO[0] = -5;  // numerically singular: Ipopt perturbs and factors again
    return;
  }
  INFO[14] = negative;
  INFO[8] = static_cast<Int>(f->factor_entries());
}

extern "C" void LdlMa27Cd(Int*, double*, Int*, Int* IW, Int*, double*, Int*, double* RHS, Int*, Int*, Int*,
                          double*) {
  if (LdlKktFactorization* f = Lookup(IW[0])) f->Solve(RHS);
}

}  // namespace

LdlKktScope::LdlKktScope(const KktBlockSizes& blocks) : blocks_(blocks), previous_(current_scope) {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(&LdlMa27Ad, &LdlMa27Bd, &LdlMa27Cd, &LdlMa27Id); });
  current_scope = this;
}

LdlKktScope::~LdlKktScope() { current_scope = previous_; }

int LdlKktScope::Add() {
  factorizations_.push_back(std::make_unique<LdlKktFactorization>());
  return static_cast<int>(factorizations_.size()) - 1;
}

LdlKktFactorization* LdlKktScope::at(int index) {
  return index >= 0 && index < static_cast<int>(factorizations_.size()) ? factorizations_[index].get() : nullptr;
}

}  // namespace footfall::cito
