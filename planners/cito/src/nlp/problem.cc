#include "footfall/cito/nlp/problem.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <unordered_map>

namespace footfall::cito {

namespace {
// Every element's bounds are ordered and not NaN; `what` is "variable set x" or "constraint c".
void CheckBounds(const std::string& what, const std::string& name, const Eigen::VectorXd& lower,
                 const Eigen::VectorXd& upper) {
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    const std::string element = what + " " + name + "[" + std::to_string(i) + "]";
    if (std::isnan(lower[i]) || std::isnan(upper[i])) throw std::invalid_argument(element + ": bound is NaN");
    if (lower[i] > upper[i]) {
      char text[96];
      std::snprintf(text, sizeof text, ": lower bound %.17g > upper bound %.17g", lower[i], upper[i]);
      throw std::invalid_argument(element + text);
    }
  }
}
}  // namespace

int Problem::AddVariableSet(const std::string& name, int size, double lower, double upper,
                            double initial) {
  if (size < 0) throw std::invalid_argument("variable set " + name + ": negative size");
  return AddVariableSet(name, Eigen::VectorXd::Constant(size, lower), Eigen::VectorXd::Constant(size, upper),
                        Eigen::VectorXd::Constant(size, initial));
}

int Problem::AddVariableSet(const std::string& name, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                            const Eigen::VectorXd& initial) {
  const Eigen::Index size = lower.size();
  if (upper.size() != size || (initial.size() != 0 && initial.size() != size))
    throw std::invalid_argument("variable set " + name + ": " + std::to_string(size) + " lower bounds, " +
                                std::to_string(upper.size()) + " upper bounds, " + std::to_string(initial.size()) +
                                " start values");
  CheckBounds("variable set", name, lower, upper);
  const int offset = num_variables();
  variable_sets_.push_back({name, offset, static_cast<int>(size)});
  auto grow = [&](Eigen::VectorXd& v, const Eigen::VectorXd& values) {
    v.conservativeResize(offset + size);
    v.tail(size) = values;
  };
  grow(x_lower_, lower);
  grow(x_upper_, upper);
  grow(x_initial_, initial.size() ? initial : Eigen::VectorXd(Eigen::VectorXd::Zero(size)));
  finalized_ = false;
  return offset;
}

int Problem::AddConstraint(std::shared_ptr<LocalFunction> f, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper) {
  if (lower.size() != f->rows() || upper.size() != f->rows())
    throw std::invalid_argument("constraint " + f->name() + ": bound size mismatch");
  CheckBounds("constraint", f->name(), lower, upper);
  for (int v : f->vars())
    if (v < 0 || v >= num_variables())
      throw std::invalid_argument("constraint " + f->name() + ": variable index out of range");
  const int row = num_constraints();
  g_lower_.conservativeResize(row + f->rows());
  g_upper_.conservativeResize(row + f->rows());
  g_lower_.tail(f->rows()) = lower;
  g_upper_.tail(f->rows()) = upper;
  Reserve(*f);
  constraints_.push_back({std::move(f), row});
  finalized_ = false;
  return row;
}

int Problem::AddConstraint(std::shared_ptr<LocalFunction> f, double lower, double upper) {
  const int m = f->rows();
  return AddConstraint(std::move(f), Eigen::VectorXd::Constant(m, lower),
                       Eigen::VectorXd::Constant(m, upper));
}

void Problem::AddCost(std::shared_ptr<LocalFunction> f) {
  if (f->rows() != 1) throw std::invalid_argument("cost " + f->name() + ": must be scalar");
  for (int v : f->vars())
    if (v < 0 || v >= num_variables())
      throw std::invalid_argument("cost " + f->name() + ": variable index out of range");
  Reserve(*f);
  costs_.push_back(std::move(f));
  finalized_ = false;
}

const VariableSet& Problem::variable_set(const std::string& name) const {
  for (const auto& s : variable_sets_)
    if (s.name == name) return s;
  throw std::out_of_range("no variable set named " + name);
}

std::string Problem::VariableName(int i) const {
  for (const auto& s : variable_sets_)
    if (i >= s.offset && i < s.offset + s.size) return s.name + "[" + std::to_string(i - s.offset) + "]";
  return "x[" + std::to_string(i) + "]";
}

std::string Problem::ConstraintName(int r) const {
  for (const auto& c : constraints_)
    if (r >= c.row_offset && r < c.row_offset + c.function->rows())
      return c.function->name() + "[" + std::to_string(r - c.row_offset) + "]";
  return "g[" + std::to_string(r) + "]";
}

// Scratch buffers sized for the largest block, so evaluation never allocates.
void Problem::Reserve(const LocalFunction& f) {
  const size_t n = std::max(local_x_.size(), static_cast<size_t>(f.cols()));
  const size_t m = std::max(local_y_.size(), static_cast<size_t>(f.rows()));
  local_x_.resize(n);
  local_y_.resize(m);
  local_J_.resize(std::max(local_J_.size(), n * m));
  local_H_.resize(std::max(local_H_.size(), n * n));
}

void Problem::Gather(const LocalFunction& f, const double* x, double* local) const {
  const auto& vars = f.vars();
  for (size_t i = 0; i < vars.size(); ++i) local[i] = x[vars[i]];
}

// Structural nonzeros are found by evaluating the AD derivatives at a few
// random points: an entry that is zero at all of them is taken as
// structurally zero. This keeps the pattern tight (MUMPS works on fewer
// entries) while every block is written as plain math.
void Problem::BuildPattern(const LocalFunction& f, bool is_cost, int row_offset, BlockPattern& p,
                           std::vector<long long>& hess_keys) {
  const int m = f.rows(), n = f.cols();
  std::vector<char> jac_nz(static_cast<size_t>(m) * n, 0), hess_nz(static_cast<size_t>(n) * n, 0);
  std::vector<double> x(n), y(m), J(static_cast<size_t>(m) * n), H(static_cast<size_t>(n) * n),
      w(m);
  std::mt19937 rng(12345u + static_cast<unsigned>(row_offset));
  std::uniform_real_distribution<double> u(0.2, 1.3);
  auto mark = [&] {
    for (size_t k = 0; k < J.size(); ++k)
      if (J[k] != 0.0) jac_nz[k] = 1;
    for (size_t k = 0; k < H.size(); ++k)
      if (H[k] != 0.0) hess_nz[k] = 1;
  };
  for (int probe = 0; probe < 3; ++probe) {
    for (int i = 0; i < n; ++i) x[i] = u(rng) * (rng() % 2 ? 1.0 : -1.0);
    for (int r = 0; r < m; ++r) w[r] = u(rng);
    f.Jacobian(x.data(), y.data(), J.data());
    f.Hessian(x.data(), w.data(), H.data());
    mark();
    if (f.PatternDerivatives(x.data(), w.data(), y.data(), J.data(), H.data())) mark();
  }
  if (!is_cost) {
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < m; ++r)
        if (jac_nz[r + c * m]) {
          p.jac_local.push_back(r + c * m);
          jac_rows_.push_back(row_offset + r);
          jac_cols_.push_back(f.vars()[c]);
        }
  }
  const auto& vars = f.vars();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (!hess_nz[i + j * n] && !hess_nz[j + i * n]) continue;
      const int gi = vars[i], gj = vars[j];
      // keep one of (i,j)/(j,i): the one that maps to the global lower triangle
      if (gi < gj || (gi == gj && i < j)) continue;
      p.hess_local.push_back(i + j * n);
      hess_keys.push_back(static_cast<long long>(gi) * num_variables() + gj);
    }
}

void Problem::Finalize() {
  jac_rows_.clear();
  jac_cols_.clear();
  hess_rows_.clear();
  hess_cols_.clear();
  constraint_patterns_.assign(constraints_.size(), {});
  cost_patterns_.assign(costs_.size(), {});
  std::vector<std::vector<long long>> ckeys(constraints_.size()), okeys(costs_.size());
  for (size_t b = 0; b < constraints_.size(); ++b) {
    const auto& f = *constraints_[b].function;
    BuildPattern(f, false, constraints_[b].row_offset, constraint_patterns_[b], ckeys[b]);
  }
  for (size_t b = 0; b < costs_.size(); ++b) {
    BuildPattern(*costs_[b], true, 0, cost_patterns_[b], okeys[b]);
  }
  // Merge Hessian entries of all blocks into one lower-triangular pattern.
  std::unordered_map<long long, int> position;
  auto place = [&](std::vector<long long>& keys, BlockPattern& p) {
    p.hess_global.resize(keys.size());
    for (size_t k = 0; k < keys.size(); ++k) {
      auto [it, inserted] = position.try_emplace(keys[k], static_cast<int>(hess_rows_.size()));
      if (inserted) {
        hess_rows_.push_back(static_cast<int>(keys[k] / num_variables()));
        hess_cols_.push_back(static_cast<int>(keys[k] % num_variables()));
      }
      p.hess_global[k] = it->second;
    }
  };
  for (size_t b = 0; b < constraints_.size(); ++b) place(ckeys[b], constraint_patterns_[b]);
  for (size_t b = 0; b < costs_.size(); ++b) place(okeys[b], cost_patterns_[b]);
  finalized_ = true;
}

double Problem::Cost(const double* x) const {
  double total = 0.0;
  for (const auto& c : costs_) {
    Gather(*c, x, local_x_.data());
    double y = 0.0;
    c->Evaluate(local_x_.data(), &y);
    total += y;
  }
  return total;
}

void Problem::CostGradient(const double* x, double* grad) const {
  std::fill(grad, grad + num_variables(), 0.0);
  for (const auto& c : costs_) {
    Gather(*c, x, local_x_.data());
    double y;
    c->Jacobian(local_x_.data(), &y, local_J_.data());
    for (int i = 0; i < c->cols(); ++i) grad[c->vars()[i]] += local_J_[i];
  }
}

void Problem::Constraints(const double* x, double* g) const {
  for (const auto& c : constraints_) {
    Gather(*c.function, x, local_x_.data());
    c.function->Evaluate(local_x_.data(), g + c.row_offset);
  }
}

void Problem::JacobianValues(const double* x, double* values) const {
  int k = 0;
  for (size_t b = 0; b < constraints_.size(); ++b) {
    const auto& f = *constraints_[b].function;
    Gather(f, x, local_x_.data());
    f.Jacobian(local_x_.data(), local_y_.data(), local_J_.data());
    for (int idx : constraint_patterns_[b].jac_local) values[k++] = local_J_[idx];
  }
}

void Problem::HessianValues(const double* x, double sigma, const double* lambda,
                            double* values) const {
  std::fill(values, values + hess_rows_.size(), 0.0);
  auto add = [&](const LocalFunction& f, const BlockPattern& p, const double* w) {
    if (p.hess_local.empty()) return;
    bool any = false;
    for (int r = 0; r < f.rows(); ++r) any = any || w[r] != 0.0;
    if (!any) return;
    Gather(f, x, local_x_.data());
    f.Hessian(local_x_.data(), w, local_H_.data());
    for (size_t k = 0; k < p.hess_local.size(); ++k) values[p.hess_global[k]] += local_H_[p.hess_local[k]];
  };
  for (size_t b = 0; b < constraints_.size(); ++b)
    add(*constraints_[b].function, constraint_patterns_[b], lambda + constraints_[b].row_offset);
  for (size_t b = 0; b < costs_.size(); ++b) add(*costs_[b], cost_patterns_[b], &sigma);
}

double Problem::ConstraintViolation(const double* x) const {
  double v = 0.0;
  for (int i = 0; i < num_variables(); ++i) {
    if (!std::isfinite(x[i])) return kInf;
    v = std::max({v, x_lower_[i] - x[i], x[i] - x_upper_[i]});
  }
  std::vector<double> g(num_constraints());
  Constraints(x, g.data());
  for (int r = 0; r < num_constraints(); ++r) {
    if (!std::isfinite(g[r])) return kInf;
    v = std::max({v, g_lower_[r] - g[r], g[r] - g_upper_[r]});
  }
  return v;
}

}  // namespace footfall::cito
