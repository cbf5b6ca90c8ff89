#pragma once
/// @file local_function.h
/// @brief A small vector function of a few NLP variables, with its derivatives.
///
/// The CITO NLP (59.2.1) is a sum of many such blocks: one time-stepping
/// dynamics block per knot, one complementarity block per contact pair, ... .
/// Each block knows only its own math; the Problem stitches the local
/// Jacobians and Hessians into the global sparse matrices (59.2.3), in the
/// spirit of ifopt's ConstraintSet::FillJacobianBlock.

#include <algorithm>
#include <concepts>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "footfall/cito/nlp/autodiff.h"

namespace footfall::cito {

/// @brief y = f(x_local), x_local = x[vars], with dense local derivatives.
///
/// Requirements (Problem finds the sparsity pattern by probing the AD
/// derivatives at random points): f is smooth and does not branch on the
/// values of its inputs, and `vars` holds no index twice.
class LocalFunction {
 public:
  LocalFunction(std::string name, int rows, std::vector<int> vars)
      : name_(std::move(name)), rows_(rows), vars_(std::move(vars)) {
    for (size_t i = 0; i < vars_.size(); ++i)
      for (size_t j = 0; j < i; ++j)
        if (vars_[i] == vars_[j]) throw std::invalid_argument(name_ + ": variable listed twice");
  }
  virtual ~LocalFunction() = default;

  const std::string& name() const { return name_; }
  /// Number of outputs.
  int rows() const { return rows_; }
  /// Number of local inputs.
  int cols() const { return static_cast<int>(vars_.size()); }
  /// Global indices of the inputs, in local order.
  const std::vector<int>& vars() const { return vars_; }

  /// y (dim rows) at x (dim cols).
  virtual void Evaluate(const double* x, double* y) const = 0;
  /// y and the Jacobian J (rows x cols, column-major) at x.
  virtual void Jacobian(const double* x, double* y, double* J) const = 0;
  /// H = sum_i w_i d^2 y_i / dx^2 (cols x cols, column-major, symmetric).
  virtual void Hessian(const double* x, const double* w, double* H) const = 0;
  /// Extra derivatives used only to find the sparsity pattern (Problem::Finalize probes
  /// them in addition to Jacobian/Hessian); returns false, writing nothing, if the block
  /// has none. A block whose derivatives vanish exactly on whole regions overrides this
  /// so that random probes still see every entry that can be nonzero somewhere: e.g. away
  /// from a terrain edge tanh saturates to exactly +-1 in double, so d phi / d x is exactly
  /// 0 at almost every probe point (59.2.3 pitfall: a missing pattern entry silently drops
  /// that derivative from Ipopt's Newton system).
  virtual bool PatternDerivatives(const double* /*x*/, const double* /*w*/, double* /*y*/, double* /*J*/,
                                  double* /*H*/) const {
    return false;
  }

 private:
  std::string name_;
  int rows_;
  std::vector<int> vars_;
};

/// @brief Optional members of an AutoDiffFunction functor F (detected at compile time).
///  - `static constexpr bool kAffine = true;`: y is affine in x, so the Hessian is zero and
///    is not computed (SemiImplicitEuler, LinearForm).
///  - `static constexpr int kMaxVars = n;`: the block never has more than n local variables,
///    so only the jet sizes that hold n are compiled, not all five (2 ... 32). Each jet size is
///    code for every functor type, compiled in the user's translation unit: examples/mpcc, two
///    functors on 1-2 variables, compiles in a third less time with kMaxVars 1 and 2
///    (BENCHMARKS.md, "Compile cost"). A block with more variables than kMaxVars is refused
///    when it is made.
///  - `bool Jacobian(const double* x, double* y, double* J) const` and
///    `bool Hessian(const double* x, const double* w, double* H) const`: derivatives the
///    functor computes itself, in the layout of LocalFunction (e.g. by exploiting its
///    structure, TimeSteppingDynamics); returning false falls back to AD.
/// A functor whose operator() accepts Jet scalars is differentiated with jets; one whose
/// operator() is constrained to double, AD1 and AD2 (e.g. because it calls the virtual
/// ContactModel interface) with Eigen's AutoDiffScalar.
template <class F>
concept AffineFunctor = requires { requires F::kAffine; };
template <class F>
concept HasJacobianHook = requires(const F& f, const double* x, double* y) {
  { f.Jacobian(x, y, y) } -> std::same_as<bool>;
};
template <class F>
concept HasHessianHook = requires(const F& f, const double* x, double* H) {
  { f.Hessian(x, x, H) } -> std::same_as<bool>;
};
///  - a member `terrain` (a `const Terrain*`): the sparsity pattern is also probed on
///    `terrain->PatternProbe()`, a terrain with the same structure but no exact-zero
///    derivative regions (LocalFunction::PatternDerivatives).
template <class F>
concept TerrainFunctor = requires(F f) { f.terrain = f.terrain->PatternProbe(); };
template <class F>
concept BoundedFunctor = requires { requires F::kMaxVars >= 1; };
template <class F>
concept JetFunctor = requires(const F& f, const Jet<1, 1>* x, Jet<1, 1>* y) { f(x, y); };

/// Most local variables a block of functor F can have: F::kMaxVars if F says, else kMaxLocalVars.
template <class F>
constexpr int MaxLocalVars() {
  if constexpr (BoundedFunctor<F>) {
    return F::kMaxVars < kMaxLocalVars ? F::kMaxVars : kMaxLocalVars;
  } else {
    return kMaxLocalVars;
  }
}

/// Calls g(std::integral_constant<int, N>()) with the smallest N in {S, 2 S, ..., 32} that holds
/// n variables, where sizes beyond the first that holds MaxN are never compiled: a few jet sizes
/// per functor keep compile times and padding small.
template <int MaxN = kMaxLocalVars, int S = 2, class G>
void WithJetSize(int n, G&& g) {
  static_assert(kMaxLocalVars == 32, "update the jet sizes");
  if constexpr (S >= MaxN || S >= kMaxLocalVars) {
    g(std::integral_constant<int, S>());
  } else if (n <= S) {
    g(std::integral_constant<int, S>());
  } else {
    WithJetSize<MaxN, 2 * S>(n, std::forward<G>(g));
  }
}

/// @brief A LocalFunction whose derivatives come from forward-mode AD.
/// @tparam F functor with `template <class T> void operator()(const T* x, T* y) const`
///           valid for T in {double, AD1, AD2}, and ideally for Jet<N, 1 or 2> (see the
///           optional members above).
template <class F>
class AutoDiffFunction final : public LocalFunction {
 public:
  AutoDiffFunction(std::string name, int rows, std::vector<int> vars, F f)
      : LocalFunction(std::move(name), rows, std::move(vars)), f_(std::move(f)) {
    if (cols() > MaxLocalVars<F>())
      throw std::invalid_argument(this->name() + ": " + std::to_string(cols()) + " local variables, at most " +
                                  std::to_string(MaxLocalVars<F>()) +
                                  (BoundedFunctor<F> ? " (its functor's kMaxVars)" : ""));
  }

  const F& functor() const { return f_; }
  F& functor() { return f_; }

  void Evaluate(const double* x, double* y) const override { f_(x, y); }

  void Jacobian(const double* x, double* y, double* J) const override {
    if constexpr (HasJacobianHook<F>) {
      if (f_.Jacobian(x, y, J)) return;
    }
    if constexpr (JetFunctor<F>) {
      WithJetSize<MaxLocalVars<F>()>(cols(), [&](auto N) { JetJacobian<decltype(N)::value>(f_, cols(), rows(), x, y, J); });
    } else {
      EigenJacobian(x, y, J);
    }
  }

  bool PatternDerivatives(const double* x, const double* w, double* y, double* J, double* H) const override {
    if constexpr (TerrainFunctor<F>) {
      F on_probe = f_;
      on_probe.terrain = on_probe.terrain->PatternProbe();
      const AutoDiffFunction probe(name(), rows(), vars(), on_probe);
      probe.Jacobian(x, y, J);
      probe.Hessian(x, w, H);
      return true;
    } else {
      return false;
    }
  }

  void Hessian(const double* x, const double* w, double* H) const override {
    if constexpr (AffineFunctor<F>) {
      std::fill(H, H + cols() * cols(), 0.0);
    } else {
      if constexpr (HasHessianHook<F>) {
        if (f_.Hessian(x, w, H)) return;
      }
      if constexpr (JetFunctor<F>) {
        WithJetSize<MaxLocalVars<F>()>(cols(), [&](auto N) { JetHessian<decltype(N)::value>(f_, cols(), rows(), x, w, H); });
      } else {
        EigenHessian(x, w, H);
      }
    }
  }

 private:
  void EigenJacobian(const double* x, double* y, double* J) const {
    const int n = cols(), m = rows();
    AD1 xa[kMaxLocalVars];
    for (int i = 0; i < n; ++i) xa[i] = AD1(x[i], n, i);
    ad1_out_.resize(m);
    f_(xa, ad1_out_.data());
    for (int r = 0; r < m; ++r) {
      y[r] = ad1_out_[r].value();
      const auto& d = ad1_out_[r].derivatives();
      if (d.size() == 0) {
        for (int c = 0; c < n; ++c) J[r + c * m] = 0.0;
      } else {
        for (int c = 0; c < n; ++c) J[r + c * m] = d[c];
      }
    }
  }

  void EigenHessian(const double* x, const double* w, double* H) const {
    const int n = cols(), m = rows();
    ad2_in_.resize(n);
    for (int i = 0; i < n; ++i) {
      AD2& xi = ad2_in_[i];
      xi.value() = AD1(x[i], n, i);
      xi.derivatives() = DerivativeVector2::Constant(n, AD1(0.0, DerivativeVector::Zero(n)));
      xi.derivatives()[i] = AD1(1.0, DerivativeVector::Zero(n));
    }
    ad2_out_.resize(m);
    f_(ad2_in_.data(), ad2_out_.data());
    for (int k = 0; k < n * n; ++k) H[k] = 0.0;
    for (int r = 0; r < m; ++r) {
      if (w[r] == 0.0) continue;
      const auto& d = ad2_out_[r].derivatives();
      for (int i = 0; i < d.size(); ++i) {
        const auto& dd = d[i].derivatives();
        for (int j = 0; j < dd.size(); ++j) H[i + j * n] += w[r] * dd[j];
      }
    }
  }

  F f_;
  // Scratch buffers of the Eigen path: blocks are evaluated by one thread at a time per Problem.
  mutable std::vector<AD1> ad1_out_;
  mutable std::vector<AD2> ad2_in_, ad2_out_;
};

/// Builds a shared AutoDiffFunction.
template <class F>
std::shared_ptr<LocalFunction> MakeAutoDiff(std::string name, int rows, std::vector<int> vars, F f) {
  return std::make_shared<AutoDiffFunction<F>>(std::move(name), rows, std::move(vars), std::move(f));
}

}  // namespace footfall::cito
