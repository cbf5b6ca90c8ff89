#pragma once
/// @file terrain3d.h
/// @brief 3-D terrain as an exact signed distance, the counterpart of terrain.h for models that
/// move in space (the quadruped): flat ground (the half-space z <= 0) plus boxes
/// [x_min, x_max] x [y_min, y_max] x (-inf, height] with every edge rounded by radius r; without
/// the ground the boxes are stepping stones with bottomless gaps between them.
///
/// As in terrain.h (59.4: phi is the distance to the closest surface, not a vertical gap): a
/// rounded box is the Minkowski sum of the sharp box shrunk by r with a ball of radius r, so its
/// distance is dist(p, inner box) - r, C^1 outside it; the distance to the union is the least
/// one, and the normal is the unit direction from the closest feature's closest point. For the
/// MuJoCo referee this is a sphere of radius r at the foot against sharp boxes shrunk by r.
/// Templates over the scalar T: branches compare values only.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace footfall::cito {

/// @brief A raised solid [x_min, x_max] x [y_min, y_max] x (-inf, height].
struct TerrainBox3d {
  double x_min = 0.0, x_max = 0.0;
  double y_min = 0.0, y_max = 0.0;
  double height = 0.0;
};

/// @brief Flat ground (or none) plus rounded boxes in 3-D; exact signed distance and normal.
class Terrain3d {
 public:
  static constexpr int kGround = -1;

  Terrain3d() = default;
  /// Boxes at least 2 r wide in x and y; without the ground there must be a box.
  Terrain3d(std::vector<TerrainBox3d> boxes, double edge_radius, bool ground = true)
      : boxes_(std::move(boxes)), radius_(edge_radius), ground_(ground || boxes_.empty()) {}

  const std::vector<TerrainBox3d>& boxes() const { return boxes_; }
  double edge_radius() const { return radius_; }
  bool has_ground() const { return ground_; }

  /// For sparsity probing (LocalFunction::PatternDerivatives): flat ground stays itself; a
  /// terrain with boxes maps to one far-away box whose rounded corner is the closest feature of
  /// every point a probe reaches, so phi and n depend on x, y and z to second order.
  const Terrain3d* PatternProbe() const {
    static const Terrain3d kEverywhereCurved = [] {
      Terrain3d t({TerrainBox3d{-60.0, -52.0, -60.0, -52.0, -50.0}}, 1.0);
      t.ground_ = false;
      return t;
    }();
    return boxes_.empty() ? this : &kEverywhereCurved;
  }

  /// Signed distance of p (positive outside) and, if asked, the unit normal of the closest
  /// feature and which one it is (kGround or a box index).
  template <class T>
  T Distance(const T* p, T* n = nullptr, int* feature = nullptr) const {
    const T zero = T(0.0) * p[0];
    T best = p[2], n_best[3] = {zero, zero, zero + 1.0};
    int which = kGround;
    bool have = ground_;
    for (int i = 0; i < static_cast<int>(boxes_.size()); ++i) {
      T ni[3];
      const T d = BoxDistance(boxes_[i], p, ni);
      if (!have || d < best) {
        best = d;
        for (int j = 0; j < 3; ++j) n_best[j] = ni[j];
        which = i;
        have = true;
      }
    }
    if (n != nullptr)
      for (int j = 0; j < 3; ++j) n[j] = n_best[j];
    if (feature != nullptr) *feature = which;
    return best;
  }

  /// Signed horizontal distance of p from where a pushing foot may stand (positive outside, a
  /// distance, so its gradient does not vanish at the border): a box's top shrunk by `margin`,
  /// or with ground the ground farther than the edge radius (a foot's) from every box (59.9: a
  /// foot in contact must be on a patch; the margin keeps it off the rounded top edges, where
  /// the normal tilts; at a wall's foot the ground is level and the corner concave, so the
  /// ground needs only to keep the foot off the wall, whose points are at phi = 0 too).
  template <class T>
  T FootholdDistance(const T* p, double margin) const {
    const T zero = T(0.0) * p[0];
    bool have = false;
    T best = zero;
    auto take = [&](const T& d) {
      if (!have || d < best) best = d;
      have = true;
    };
    T ground = zero - 1.0;  // no boxes: the ground everywhere
    bool ground_set = false;
    for (const TerrainBox3d& b : boxes_) {
      take(RectangleDistance(b, -margin, p));
      if (ground_) {
        const T d = zero - RectangleDistance(b, radius_, p);
        if (!ground_set || d > ground) ground = d;
        ground_set = true;
      }
    }
    if (ground_) take(ground);
    return best;
  }

  /// Height of the top surface under (x, y) (ground 0, a box's top or rounded edge; in a gap
  /// 1 m below the lowest top): for pictures and initial guesses.
  double Height(double x, double y) const {
    double lowest = 0.0;
    for (const auto& b : boxes_) lowest = std::min(lowest, b.height);
    double h = ground_ ? 0.0 : lowest - 1.0;
    for (const auto& b : boxes_) {
      if (x < b.x_min || x > b.x_max || y < b.y_min || y > b.y_max) continue;
      const double dx = x - std::clamp(x, b.x_min + radius_, b.x_max - radius_);
      const double dy = y - std::clamp(y, b.y_min + radius_, b.y_max - radius_);
      h = std::max(h, b.height - radius_ + std::sqrt(std::max(0.0, radius_ * radius_ - dx * dx - dy * dy)));
    }
    return h;
  }

 private:
  // Signed distance of (p_x, p_y) from b's footprint grown by `grow` (shrunk if negative).
  template <class T>
  static T RectangleDistance(const TerrainBox3d& b, double grow, const T* p) {
    using std::sqrt;
    const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
    const double hx = 0.5 * (b.x_max - b.x_min) + grow, hy = 0.5 * (b.y_max - b.y_min) + grow;
    const T qx = (p[0] > cx ? 1.0 : -1.0) * (p[0] - cx) - hx;
    const T qy = (p[1] > cy ? 1.0 : -1.0) * (p[1] - cy) - hy;
    if (qx > 0.0 && qy > 0.0) return sqrt(qx * qx + qy * qy);
    return qx > qy ? qx : qy;
  }

  // dist(p, inner box) - r, inner box = [x_min + r, x_max - r] x [y_min + r, y_max - r] x
  // (-inf, height - r]; n is the unit direction from the inner box's closest point (outside),
  // or the axis of the nearest face (inside).
  template <class T>
  T BoxDistance(const TerrainBox3d& b, const T* p, T* n) const {
    using std::sqrt;
    const T zero = T(0.0) * p[0];
    const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
    const double hx = 0.5 * (b.x_max - b.x_min) - radius_, hy = 0.5 * (b.y_max - b.y_min) - radius_;
    const double sx = p[0] > cx ? 1.0 : -1.0, sy = p[1] > cy ? 1.0 : -1.0;
    const T q[3] = {sx * (p[0] - cx) - hx, sy * (p[1] - cy) - hy, p[2] - (b.height - radius_)};
    const double sign[3] = {sx, sy, 1.0};
    bool out[3];
    int outside = 0;
    for (int j = 0; j < 3; ++j) outside += (out[j] = q[j] > 0.0);
    if (outside == 0) {  // inside the inner box: the nearest face
      int j = 0;
      for (int i = 1; i < 3; ++i)
        if (q[i] > q[j]) j = i;
      for (int i = 0; i < 3; ++i) n[i] = zero + (i == j ? sign[i] : 0.0);
      return q[j] - radius_;
    }
    if (outside == 1) {  // beside a face: the distance is that coordinate (no sqrt of a square)
      const int j = out[0] ? 0 : out[1] ? 1 : 2;
      for (int i = 0; i < 3; ++i) n[i] = zero + (i == j ? sign[i] : 0.0);
      return q[j] - radius_;
    }
    T s = zero;  // around an edge or a corner
    for (int j = 0; j < 3; ++j)
      if (out[j]) s = s + q[j] * q[j];
    const T rho = sqrt(s);
    for (int j = 0; j < 3; ++j) n[j] = out[j] ? sign[j] * q[j] / rho : zero;
    return rho - radius_;
  }

  std::vector<TerrainBox3d> boxes_;
  double radius_ = 0.01;
  bool ground_ = true;
};

}  // namespace footfall::cito
