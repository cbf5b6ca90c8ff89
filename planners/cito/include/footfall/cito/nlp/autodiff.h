#pragma once
/// @file autodiff.h
/// @brief Scalar types for automatic differentiation of small local blocks.
///
/// Every constraint and cost of the CITO NLP is a small vector function of a
/// few dozen variables (59.2.3: the Jacobian is block-banded). Each block is
/// written once as a template over the scalar type and instantiated with
///  - `double`  for values,
///  - `AD1`     forward-mode first derivatives (local Jacobian),
///  - `AD2`     forward-over-forward second derivatives (local Hessian),
///  - `Jet<N, 1>`, `Jet<N, 2>`: the same first / second derivatives over a
///    compile-time number N of directions (the fast path of AutoDiffFunction).
/// AD1 and AD2 are the scalars of the ContactModel interface; their derivative
/// vectors have a fixed maximum size so that no operation allocates on the heap.

// clang-format off
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>  // needs Eigen/Core first
// clang-format on

#include <array>
#include <cmath>
#include <compare>
#include <vector>

namespace footfall::cito {

/// Largest number of variables one local block may depend on.
inline constexpr int kMaxLocalVars = 32;

using DerivativeVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLocalVars, 1>;
/// First-order forward-mode scalar.
using AD1 = Eigen::AutoDiffScalar<DerivativeVector>;
using DerivativeVector2 = Eigen::Matrix<AD1, Eigen::Dynamic, 1, 0, kMaxLocalVars, 1>;
/// Second-order (forward over forward) scalar.
using AD2 = Eigen::AutoDiffScalar<DerivativeVector2>;

/// @brief Forward-mode Taylor scalar ("jet") over N directions: value, gradient and, for
/// Order 2, the Hessian as a packed upper triangle.
///
/// Why not AD2: a nested AutoDiffScalar stores all N^2 second derivatives plus N copies of
/// the gradient in vectors of run-time size (kMaxLocalVars capacity, ~9 KB per scalar),
/// and every operation builds and copies such temporaries. A jet has compile-time size,
/// stores each second derivative once (N (N + 1) / 2) and each operation is one fused loop
/// (Taylor propagation truncated at degree 2, Griewank & Walther, "Evaluating Derivatives",
/// 2nd ed., ch. 13; ceres::Jet is the first-order analogue).
///
/// The operations are those of Eigen's AutoDiffScalar (arithmetic, comparisons on the
/// value, abs, abs2, sqrt, exp, log, pow, trigonometric and hyperbolic functions, atan2, min,
/// max), so a functor written for AD1/AD2 compiles with jets too.
template <int N, int Order>
struct Jet {
  static_assert(N >= 1 && (Order == 1 || Order == 2), "Jet: N >= 1, Order 1 or 2");
  /// Number of stored second derivatives (0 for Order 1).
  static constexpr int kPacked = Order == 2 ? N * (N + 1) / 2 : 0;

  double value;
  std::array<double, N> grad;  ///< d value / d x_i
  /// d^2 value / dx_i dx_j, i <= j, at PackedIndex(i, j) (no storage at Order 1).
  [[no_unique_address]] std::array<double, kPacked> hess;

  /// Uninitialized, like double: scratch arrays of jets cost nothing to create.
  Jet() = default;
  /// A constant (implicit, as for AutoDiffScalar: `T r = 0.0;` works in functors).
  Jet(double c) : value(c) {
    grad.fill(0.0);
    hess.fill(0.0);
  }
  /// Independent variable number i (0 <= i < N) at x.
  static Jet Variable(double x, int i) {
    Jet r;
    r.value = x;
    // Written as one loop (not fill, then grad[i] = 1): no partial overlapping store that
    // stalls the vector loads of the copy that follows.
    for (int k = 0; k < N; ++k) r.grad[k] = k == i ? 1.0 : 0.0;
    r.hess.fill(0.0);
    return r;
  }
  /// Position of (i, j), i <= j, in `hess` (row-wise packed upper triangle).
  static constexpr int PackedIndex(int i, int j) { return i * N - i * (i - 1) / 2 + (j - i); }

  /// r = f(a) from f(a), f'(a), f''(a) (the chain rule; f'' unused at Order 1).
  static Jet Chain(const Jet& a, double f0, double f1, double f2) {
    Jet r;
    r.value = f0;
    for (int i = 0; i < N; ++i) r.grad[i] = f1 * a.grad[i];
    if constexpr (Order == 2) {
      int k = 0;
      for (int i = 0; i < N; ++i) {
        const double gi = f2 * a.grad[i];
        for (int j = i; j < N; ++j, ++k) r.hess[k] = f1 * a.hess[k] + gi * a.grad[j];
      }
    }
    return r;
  }

  // --- arithmetic ---
  friend Jet operator+(const Jet& a) { return a; }
  friend Jet operator-(const Jet& a) { return Scaled(a, -1.0); }
  friend Jet operator+(const Jet& a, const Jet& b) { return Combined(a, 1.0, b); }
  friend Jet operator-(const Jet& a, const Jet& b) { return Combined(a, -1.0, b); }
  friend Jet operator+(const Jet& a, double b) { return Shifted(a, b); }
  friend Jet operator+(double a, const Jet& b) { return Shifted(b, a); }
  friend Jet operator-(const Jet& a, double b) { return Shifted(a, -b); }
  friend Jet operator-(double a, const Jet& b) {
    Jet r = Scaled(b, -1.0);
    r.value += a;
    return r;
  }
  friend Jet operator*(const Jet& a, double b) { return Scaled(a, b); }
  friend Jet operator*(double a, const Jet& b) { return Scaled(b, a); }
  friend Jet operator/(const Jet& a, double b) { return Scaled(a, 1.0 / b); }
  friend Jet operator*(const Jet& a, const Jet& b) {
    Jet r;
    r.value = a.value * b.value;
    for (int i = 0; i < N; ++i) r.grad[i] = a.value * b.grad[i] + b.value * a.grad[i];
    if constexpr (Order == 2) {
      int k = 0;
      for (int i = 0; i < N; ++i) {
        const double ai = a.grad[i], bi = b.grad[i];
        for (int j = i; j < N; ++j, ++k)
          r.hess[k] = a.value * b.hess[k] + b.value * a.hess[k] + ai * b.grad[j] + bi * a.grad[j];
      }
    }
    return r;
  }
  // r = a / b from a = r b: r' = (a' - r b') / b, r'' = (a'' - r b'' - r' b'^T - b' r'^T) / b.
  friend Jet operator/(const Jet& a, const Jet& b) {
    const double inv = 1.0 / b.value;
    Jet r;
    r.value = a.value * inv;
    for (int i = 0; i < N; ++i) r.grad[i] = (a.grad[i] - r.value * b.grad[i]) * inv;
    if constexpr (Order == 2) {
      int k = 0;
      for (int i = 0; i < N; ++i) {
        const double ri = r.grad[i], bi = b.grad[i];
        for (int j = i; j < N; ++j, ++k)
          r.hess[k] = (a.hess[k] - r.value * b.hess[k] - ri * b.grad[j] - bi * r.grad[j]) * inv;
      }
    }
    return r;
  }
  friend Jet operator/(double a, const Jet& b) {
    const double inv = 1.0 / b.value;
    return Chain(b, a * inv, -a * inv * inv, 2.0 * a * inv * inv * inv);
  }
  Jet& operator+=(const Jet& b) { return Accumulate(1.0, b); }
  Jet& operator-=(const Jet& b) { return Accumulate(-1.0, b); }
  Jet& operator*=(const Jet& b) { return *this = *this * b; }
  Jet& operator/=(const Jet& b) { return *this = *this / b; }
  Jet& operator+=(double b) {
    value += b;
    return *this;
  }
  Jet& operator-=(double b) {
    value -= b;
    return *this;
  }
  Jet& operator*=(double b) { return *this = Scaled(*this, b); }
  Jet& operator/=(double b) { return *this = Scaled(*this, 1.0 / b); }

  // --- comparisons (on the value, as AutoDiffScalar) ---
  friend bool operator==(const Jet& a, const Jet& b) { return a.value == b.value; }
  friend bool operator==(const Jet& a, double b) { return a.value == b; }
  friend std::partial_ordering operator<=>(const Jet& a, const Jet& b) { return a.value <=> b.value; }
  friend std::partial_ordering operator<=>(const Jet& a, double b) { return a.value <=> b; }

  // --- elementary functions ---
  friend Jet abs(const Jet& a) { return a.value < 0.0 ? -a : a; }
  friend Jet abs2(const Jet& a) { return a * a; }
  friend Jet sqrt(const Jet& a) {
    const double s = std::sqrt(a.value);
    return Chain(a, s, 0.5 / s, -0.25 / (s * a.value));
  }
  friend Jet exp(const Jet& a) {
    const double e = std::exp(a.value);
    return Chain(a, e, e, e);
  }
  friend Jet log(const Jet& a) { return Chain(a, std::log(a.value), 1.0 / a.value, -1.0 / (a.value * a.value)); }
  friend Jet pow(const Jet& a, double p) {
    const double f1 = p * std::pow(a.value, p - 1.0);
    return Chain(a, std::pow(a.value, p), f1, (p - 1.0) * p * std::pow(a.value, p - 2.0));
  }
  friend Jet sin(const Jet& a) {
    const double s = std::sin(a.value), c = std::cos(a.value);
    return Chain(a, s, c, -s);
  }
  friend Jet cos(const Jet& a) {
    const double s = std::sin(a.value), c = std::cos(a.value);
    return Chain(a, c, -s, -c);
  }
  friend Jet tan(const Jet& a) {
    const double t = std::tan(a.value), d = 1.0 + t * t;
    return Chain(a, t, d, 2.0 * t * d);
  }
  friend Jet asin(const Jet& a) {
    const double s = 1.0 / std::sqrt(1.0 - a.value * a.value);
    return Chain(a, std::asin(a.value), s, a.value * s * s * s);
  }
  friend Jet acos(const Jet& a) {
    const double s = 1.0 / std::sqrt(1.0 - a.value * a.value);
    return Chain(a, std::acos(a.value), -s, -a.value * s * s * s);
  }
  friend Jet atan(const Jet& a) {
    const double d = 1.0 / (1.0 + a.value * a.value);
    return Chain(a, std::atan(a.value), d, -2.0 * a.value * d * d);
  }
  // atan2(y, x) differs from atan(y / x) and from -atan(x / y) by piecewise constants only;
  // use the quotient with the larger denominator.
  friend Jet atan2(const Jet& y, const Jet& x) {
    Jet r = std::abs(x.value) >= std::abs(y.value) ? atan(y / x) : -atan(x / y);
    r.value = std::atan2(y.value, x.value);
    return r;
  }
  friend Jet sinh(const Jet& a) {
    const double s = std::sinh(a.value);
    return Chain(a, s, std::cosh(a.value), s);
  }
  friend Jet cosh(const Jet& a) {
    const double c = std::cosh(a.value);
    return Chain(a, c, std::sinh(a.value), c);
  }
  friend Jet tanh(const Jet& a) {
    const double t = std::tanh(a.value), d = 1.0 - t * t;
    return Chain(a, t, d, -2.0 * t * d);
  }
  friend Jet min(const Jet& a, const Jet& b) { return b.value < a.value ? b : a; }
  friend Jet max(const Jet& a, const Jet& b) { return a.value < b.value ? b : a; }

 private:
  static Jet Scaled(const Jet& a, double s) {
    Jet r;
    r.value = s * a.value;
    for (int i = 0; i < N; ++i) r.grad[i] = s * a.grad[i];
    for (int k = 0; k < kPacked; ++k) r.hess[k] = s * a.hess[k];
    return r;
  }
  static Jet Shifted(const Jet& a, double c) {
    Jet r = a;
    r.value += c;
    return r;
  }
  // *this += s b, in place (the accumulations of the rigid-body recursions).
  Jet& Accumulate(double s, const Jet& b) {
    value += s * b.value;
    for (int i = 0; i < N; ++i) grad[i] += s * b.grad[i];
    for (int k = 0; k < kPacked; ++k) hess[k] += s * b.hess[k];
    return *this;
  }
  // a + s b
  static Jet Combined(const Jet& a, double s, const Jet& b) {
    Jet r;
    r.value = a.value + s * b.value;
    for (int i = 0; i < N; ++i) r.grad[i] = a.grad[i] + s * b.grad[i];
    for (int k = 0; k < kPacked; ++k) r.hess[k] = a.hess[k] + s * b.hess[k];
    return r;
  }
};

/// a, a jet over M directions, as a jet over N >= M directions whose first M are a's (the
/// others have zero derivatives). A term that depends on the first M directions only can be
/// computed on the smaller jet and embedded: every jet operation computes each entry from the
/// same entries of its operands, so the result is the one the large jet would give.
template <int N, int M, int Order>
Jet<N, Order> Embedded(const Jet<M, Order>& a) {
  static_assert(M <= N, "Embedded: into a jet over fewer directions");
  Jet<N, Order> r(a.value);
  for (int i = 0; i < M; ++i) r.grad[i] = a.grad[i];
  if constexpr (Order == 2)
    for (int i = 0; i < M; ++i)
      for (int j = i; j < M; ++j) r.hess[Jet<N, 2>::PackedIndex(i, j)] = a.hess[Jet<M, 2>::PackedIndex(i, j)];
  return r;
}

/// Plain value of any of the scalar types.
inline double ValueOf(double x) { return x; }
inline double ValueOf(const AD1& x) { return x.value(); }
inline double ValueOf(const AD2& x) { return x.value().value(); }
template <int N, int Order>
double ValueOf(const Jet<N, Order>& x) {
  return x.value;
}

/// @brief Dense Jacobian of g: R^n -> R^m (n <= N) by Jet<N, 1>: y = g(x), J (m x n,
/// column-major). `g(const Jet* x, Jet* y)` is called once.
template <int N, class G>
void JetJacobian(const G& g, int n, int m, const double* x, double* y, double* J) {
  using J1 = Jet<N, 1>;
  thread_local std::vector<J1> xj, yj;  // per-thread scratch: no allocation after the first call
  xj.resize(n);
  yj.resize(m);
  for (int i = 0; i < n; ++i) xj[i] = J1::Variable(x[i], i);
  g(xj.data(), yj.data());
  for (int r = 0; r < m; ++r) {
    y[r] = yj[r].value;
    for (int c = 0; c < n; ++c) J[r + c * m] = yj[r].grad[c];
  }
}

/// @brief H = sum_r w_r d^2 g_r / dx^2 (n x n, column-major, symmetric) of g: R^n -> R^m
/// (n <= N) by Jet<N, 2>. `g(const Jet* x, Jet* y)` is called once.
template <int N, class G>
void JetHessian(const G& g, int n, int m, const double* x, const double* w, double* H) {
  using J2 = Jet<N, 2>;
  thread_local std::vector<J2> xj, yj;
  xj.resize(n);
  yj.resize(m);
  for (int i = 0; i < n; ++i) xj[i] = J2::Variable(x[i], i);
  g(xj.data(), yj.data());
  for (int j = 0; j < n; ++j)
    for (int i = 0; i <= j; ++i) {
      double s = 0.0;
      for (int r = 0; r < m; ++r) s += w[r] * yj[r].hess[J2::PackedIndex(i, j)];
      H[i + j * n] = s;
      H[j + i * n] = s;
    }
}

}  // namespace footfall::cito

/// Jets are scalars of Eigen matrices (rigid-body terms take Eigen vectors and matrices).
template <int N, int Order>
struct Eigen::NumTraits<footfall::cito::Jet<N, Order>> : Eigen::NumTraits<double> {
  using Real = footfall::cito::Jet<N, Order>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1 + N + footfall::cito::Jet<N, Order>::kPacked,
    AddCost = ReadCost,
    MulCost = 3 * ReadCost
  };
};
