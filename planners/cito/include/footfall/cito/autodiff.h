#pragma once
/// @file autodiff.h
/// @brief Scalar types for automatic differentiation of small local blocks.
///
/// Every constraint and cost of the CITO NLP is a small vector function of a
/// few dozen variables (59.2.3: the Jacobian is block-banded). Each block is
/// written once as a template over the scalar type and instantiated with
///  - `double`  for values,
///  - `AD1`     forward-mode first derivatives (local Jacobian),
///  - `AD2`     forward-over-forward second derivatives (local Hessian).
/// The derivative vectors have a fixed maximum size so that no operation
/// allocates on the heap.

// clang-format off
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>  // needs Eigen/Core first
// clang-format on

namespace footfall::cito {

/// Largest number of variables one local block may depend on.
inline constexpr int kMaxLocalVars = 32;

using DerivativeVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLocalVars, 1>;
/// First-order forward-mode scalar.
using AD1 = Eigen::AutoDiffScalar<DerivativeVector>;
using DerivativeVector2 = Eigen::Matrix<AD1, Eigen::Dynamic, 1, 0, kMaxLocalVars, 1>;
/// Second-order (forward over forward) scalar.
using AD2 = Eigen::AutoDiffScalar<DerivativeVector2>;

/// Plain value of any of the scalar types.
inline double ValueOf(double x) { return x; }
inline double ValueOf(const AD1& x) { return x.value(); }
inline double ValueOf(const AD2& x) { return x.value().value(); }

}  // namespace footfall::cito
