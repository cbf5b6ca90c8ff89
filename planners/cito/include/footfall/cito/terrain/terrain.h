#pragma once
/// @file terrain.h
/// @brief Piecewise terrain: flat ground at height 0 plus step/platform boxes,
/// as a height field z = h(x) whose box edges are rounded over a width w.
///
/// The rounding keeps phi(q) twice differentiable, which the NLP needs
/// (59.3: the complementarity is non-smooth enough already). A box is
/// h_i(x) = H_i (S((x - x_min)/w) - S((x - x_max)/w)), S(s) = (1 + tanh(s/2))/2;
/// boxes should not overlap. The signed distance of a point (x, z) is
/// approximated to first order by phi = (z - h(x)) / sqrt(1 + h'(x)^2),
/// exact on flat parts, and the contact normal is n = (-h', 1)/sqrt(1 + h'^2).

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace footfall::cito {

/// @brief A raised region [x_min, x_max] of height `height` (a step or platform).
struct TerrainBox {
  double x_min = 0.0;
  double x_max = 0.0;
  double height = 0.0;
};

/// @brief Flat ground plus boxes, with rounded edges.
class Terrain {
 public:
  Terrain() = default;
  Terrain(std::vector<TerrainBox> boxes, double edge_width) : boxes_(std::move(boxes)), width_(edge_width) {}

  const std::vector<TerrainBox>& boxes() const { return boxes_; }
  double edge_width() const { return width_; }

  /// A terrain for sparsity probing only: flat ground stays itself (phi then does not
  /// depend on the contact's x at all); any terrain with boxes maps to one wide box whose
  /// height, slope and curvature are nonzero at every point a probe can reach, so the
  /// probed pattern holds every entry the real edges can make nonzero (far from an edge
  /// the real tanh saturates to exactly +-1 and its derivatives are exactly 0).
  const Terrain* PatternProbe() const {
    static const Terrain kEverywhereSloped({TerrainBox{-0.37, 0.71, 0.3}}, 2.9);
    return boxes_.empty() ? this : &kEverywhereSloped;
  }

  /// Height h(x) and slope h'(x).
  template <class T>
  void HeightAndSlope(const T& x, T& h, T& dh) const {
    using std::tanh;
    h = T(0.0) * x;
    dh = T(0.0) * x;
    for (const auto& b : boxes_) {
      const T s0 = tanh((x - b.x_min) / (2.0 * width_));
      const T s1 = tanh((x - b.x_max) / (2.0 * width_));
      h += 0.5 * b.height * (s0 - s1);
      dh += 0.25 * b.height / width_ * ((1.0 - s0 * s0) - (1.0 - s1 * s1));
    }
  }

  /// Signed distance (first order) of point (x, z); positive above the ground.
  template <class T>
  T SignedDistance(const T& x, const T& z) const {
    using std::sqrt;
    T h, dh;
    HeightAndSlope(x, h, dh);
    return (z - h) / sqrt(1.0 + dh * dh);
  }

  /// Unit normal (nx, nz) and tangent (tx, tz) = (nz, -nx) at abscissa x.
  template <class T>
  void Frame(const T& x, T& nx, T& nz, T& tx, T& tz) const {
    using std::sqrt;
    T h, dh;
    HeightAndSlope(x, h, dh);
    const T inv = 1.0 / sqrt(1.0 + dh * dh);
    nx = -dh * inv;
    nz = inv;
    tx = nz;
    tz = -nx;
  }

 private:
  std::vector<TerrainBox> boxes_;
  double width_ = 0.01;
};

}  // namespace footfall::cito
