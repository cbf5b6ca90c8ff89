#pragma once
/// @file terrain.h
/// @brief Terrain as an exact signed distance: flat ground (the half-plane z <= 0) plus
/// boxes, each the solid [x_min, x_max] x (-inf, height] whose two top edges are rounded
/// with radius r (the terrain's edge radius). Without the ground (`ground: false`) the boxes
/// are all there is: stepping stones, and gaps between them that have no floor.
///
/// phi is the distance (Posa 2014, 59.4: phi(q) is "the signed distance to the closest
/// surface"), not a vertical gap: a foot 5 cm in front of a wall has phi = 5 cm. The
/// distance to a union of solids is the least of the distances to each, and the contact
/// normal is the gradient of the closest one's distance, the direction from the closest
/// point of that solid to the query point. A rounded box is the Minkowski sum of a sharp
/// box shrunk by r with a disc of radius r, so its distance is dist(p, inner box) - r: C^1
/// everywhere outside it (the distance to a convex set is), with curvature 1/rho around
/// an edge and none along a face. Where two features are equally close (the concave
/// corner between the ground and a wall, and the ridge above it) the closest feature
/// changes and phi has a kink, as any exact distance has; a contact in that corner is
/// pushed by the feature it is closest to.
///
/// Equivalently, for a physics engine (the MuJoCo referee): a sphere of radius r at a
/// contact point against sharp boxes shrunk by r and a ground plane at z = -r has exactly
/// this distance.
///
/// Templates over the scalar T (double, AD1, AD2, jets): branches compare values only, and
/// within each branch the distance is smooth, so derivatives are exact one-sided ones.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace footfall::cito {

/// @brief A raised solid [x_min, x_max] x (-inf, height] (a step, a platform, a block).
struct TerrainBox {
  double x_min = 0.0;
  double x_max = 0.0;
  double height = 0.0;
};

/// @brief Flat ground (or none) plus rounded boxes; exact signed distance and normal.
class Terrain {
 public:
  /// Index of the closest feature: the ground, or box i >= 0.
  static constexpr int kGround = -1;

  Terrain() = default;
  /// Boxes must be at least 2 r wide (problem files check it; see ParseProblem).
  /// Without the ground there must be a box (problem files check it).
  Terrain(std::vector<TerrainBox> boxes, double edge_radius, bool ground = true)
      : boxes_(std::move(boxes)), radius_(edge_radius), ground_(ground || boxes_.empty()) {}

  const std::vector<TerrainBox>& boxes() const { return boxes_; }
  /// r: radius of the boxes' rounded top edges (m).
  double edge_radius() const { return radius_; }
  bool has_ground() const { return ground_; }

  /// A terrain for sparsity probing only: flat ground stays itself (phi then does not depend
  /// on the contact's x at all); any terrain with boxes maps to one far-away box whose
  /// rounded edge is the closest feature of every point a probe can reach, so phi and the
  /// normal have nonzero first and second derivatives in both x and z there (on a face of a
  /// real box they are exactly 0, and a probe would miss entries an edge makes nonzero).
  const Terrain* PatternProbe() const {
    static const Terrain kEverywhereCurved = [] {
      Terrain t({TerrainBox{-60.0, -52.0, -50.0}}, 1.0);
      t.ground_ = false;
      return t;
    }();
    return boxes_.empty() ? this : &kEverywhereCurved;
  }

  /// Signed distance of the point (x, z) (positive outside the terrain) and, if asked, the
  /// unit normal (nx, nz) of the closest feature and which feature it is.
  template <class T>
  T Distance(const T& x, const T& z, T* nx = nullptr, T* nz = nullptr, int* feature = nullptr) const {
    T best = z;
    T bx = T(0.0) * x, bz = T(1.0) + T(0.0) * z;
    int which = kGround;
    bool have = ground_;
    for (int i = 0; i < static_cast<int>(boxes_.size()); ++i) {
      T n0, n1;
      const T d = BoxDistance(boxes_[i], x, z, n0, n1);
      if (!have || d < best) {
        best = d;
        bx = n0;
        bz = n1;
        which = i;
        have = true;
      }
    }
    if (nx != nullptr) *nx = bx;
    if (nz != nullptr) *nz = bz;
    if (feature != nullptr) *feature = which;
    return best;
  }

  template <class T>
  T SignedDistance(const T& x, const T& z) const {
    return Distance(x, z);
  }

  /// Contact frame at the point (x, z): unit normal n of the closest feature and tangent
  /// t = (nz, -nx) (t = +x on flat ground).
  template <class T>
  void Frame(const T& x, const T& z, T& nx, T& nz, T& tx, T& tz) const {
    Distance(x, z, &nx, &nz);
    tx = nz;
    tz = -nx;
  }

  /// Depth at which pictures and problem features draw a gap without a floor, below the lowest
  /// box top (for the distance a gap is bottomless).
  static constexpr double kGapDepth = 1.0;

  /// Height of the top surface at abscissa x (ground 0, a box's face or its rounded edge; the
  /// walls are vertical at x_min and x_max; in a gap, kGapDepth below the lowest top). For
  /// pictures and problem features.
  double Height(double x) const {
    double h = ground_ ? 0.0 : LowestTop() - kGapDepth;
    for (const auto& b : boxes_) {
      if (x < b.x_min || x > b.x_max) continue;
      const double inner = std::clamp(x, b.x_min + radius_, b.x_max - radius_);
      const double dx = x - inner;
      h = std::max(h, b.height - radius_ + std::sqrt(std::max(0.0, radius_ * radius_ - dx * dx)));
    }
    return h;
  }

  /// The terrain's boundary between x0 and x1 as a polyline (walls vertical, rounded edges
  /// by `arc_points` points each), for pictures.
  std::vector<Eigen::Vector2d> Outline(double x0, double x1, int arc_points = 12) const {
    std::vector<double> xs{x0, x1};
    for (const auto& b : boxes_) {
      for (double e : {b.x_min, b.x_max}) {
        xs.push_back(e);
        xs.push_back(std::nextafter(e, e < 0.5 * (b.x_min + b.x_max) ? -INFINITY : INFINITY));
      }
      for (int j = 0; j <= arc_points; ++j) {
        const double a = 0.5 * M_PI * j / arc_points;
        xs.push_back(b.x_min + radius_ * (1.0 - std::cos(a)));
        xs.push_back(b.x_max - radius_ * (1.0 - std::cos(a)));
      }
    }
    std::sort(xs.begin(), xs.end());
    std::vector<Eigen::Vector2d> out;
    for (double x : xs)
      if (x >= x0 && x <= x1) out.emplace_back(x, Height(x));
    return out;
  }

 private:
  double LowestTop() const {
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& b : boxes_) lowest = std::min(lowest, b.height);
    return std::isfinite(lowest) ? lowest : 0.0;
  }

  // Distance to one rounded box: dist(p, inner box) - r, inner box = [x_min + r, x_max - r]
  // x (-inf, height - r]; (n0, n1) is the unit direction from the inner box's closest point.
  template <class T>
  T BoxDistance(const TerrainBox& b, const T& x, const T& z, T& n0, T& n1) const {
    using std::sqrt;
    const T left = (b.x_min + radius_) - x, right = x - (b.x_max - radius_);
    const bool on_right = right > left;
    const T qx = on_right ? right : left;  // > 0: beside the inner box
    const double side = on_right ? 1.0 : -1.0;
    const T qz = z - (b.height - radius_);  // > 0: above the inner box
    const T zero = T(0.0) * x;
    if (qx > 0.0 && qz > 0.0) {  // around the rounded edge
      const T rho = sqrt(qx * qx + qz * qz);
      n0 = side * qx / rho;
      n1 = qz / rho;
      return rho - radius_;
    }
    if (qx > qz) {  // beside the wall (or inside, closer to it)
      n0 = zero + side;
      n1 = zero;
      return qx - radius_;
    }
    n0 = zero;  // above the top face (or inside, closer to it)
    n1 = zero + 1.0;
    return qz - radius_;
  }

  std::vector<TerrainBox> boxes_;
  double radius_ = 0.01;
  bool ground_ = true;
};

}  // namespace footfall::cito
