#pragma once
/// @file planar_hopper.h
/// @brief Planar one-legged hopper (exercises 59.2a and 59.X): floating body
/// (x, z, pitch), a hip (revolute, leg angle) and a prismatic leg, driven by a
/// hip torque and a leg force, with one foot contact point.
///
/// q = (x, z, pitch, hip, leg) (m, m, rad, rad, m); u = (hip torque N m, leg force N).
/// The foot is at base + R(pitch + hip) (0, -leg): standing upright, z = leg.

#include <map>
#include <string>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/models/planar_tree_model.h"

namespace footfall::cito {

/// @brief One-legged hopper on the planar rigid-body module.
class PlanarHopper final : public PlanarTreeModel<PlanarHopper> {
 public:
  struct Parameters {
    double body_mass = 10.0;      ///< kg
    double body_inertia = 0.4;    ///< kg m^2 about the body COM
    double thigh_mass = 1.0;      ///< kg, rotates with the hip
    double thigh_com = 0.15;      ///< m below the hip
    double thigh_inertia = 0.02;  ///< kg m^2
    double foot_mass = 0.5;       ///< kg, slides with the leg
    double foot_inertia = 0.002;  ///< kg m^2
    double leg_min = 0.35, leg_max = 0.75;   ///< m
    double hip_min = -1.2, hip_max = 1.2;    ///< rad
    double pitch_min = -1.0, pitch_max = 1.0;  ///< rad (no somersaults)
    double hip_torque_max = 60.0;  ///< N m
    double leg_force_max = 600.0;  ///< N
    double gravity = 9.81;
  };
  /// Compile-time sizes: the jets of the fast derivative paths (cito_blocks.h) need them.
  static constexpr int kNq = 5, kNu = 2, kNc = 1;

  explicit PlanarHopper(Parameters p);

  std::string name() const override { return "planar_hopper"; }
  int nq() const override { return kNq; }
  int nu() const override { return kNu; }
  int num_contacts() const override { return kNc; }
  std::vector<std::string> coordinate_names() const override { return {"x", "z", "pitch", "hip", "leg"}; }
  std::vector<std::string> input_names() const override { return {"hip_torque", "leg_force"}; }
  Eigen::MatrixXd InputMatrix() const override;
  Eigen::VectorXd q_lower() const override;
  Eigen::VectorXd q_upper() const override;
  Eigen::VectorXd u_lower() const override;
  Eigen::VectorXd u_upper() const override;
  std::vector<Segment> Draw(const double* q) const override;
  const Parameters& parameters() const { return p_; }

  /// Collision points: two on the leg above the foot (always below the hip, leg >= leg_min),
  /// the hip, and the body's two bottom corners.
  static constexpr int kNcol = 5;
  int num_collision_points() const override { return kNcol; }
  std::vector<Segment> CollisionSegments(const double* q) const override;
  /// Half extents of the body box (m), as drawn and collision-checked.
  static constexpr double kBodyHalfWidth = 0.18, kBodyHalfHeight = 0.07;

 private:
  friend class PlanarTreeModel<PlanarHopper>;
  static PlanarRigidBodyModel Tree(const Parameters& p);
  /// Point 0 is the foot (the contact); 1..kNcol are collision points (num_collision_points).
  Site site(int c) const {
    constexpr int kFoot = 1;  // thigh 0, foot 1: the order Tree adds them
    switch (c) {
      case 0: return {kFoot, {0.0, 0.0}};
      case 1: return {kFoot, {0.0, 0.4 * p_.leg_min}};
      case 2: return {kFoot, {0.0, 0.8 * p_.leg_min}};
      case 3: return {-1, {0.0, 0.0}};
      case 4: return {-1, {-kBodyHalfWidth, -kBodyHalfHeight}};
      default: return {-1, {kBodyHalfWidth, -kBodyHalfHeight}};
    }
  }

  Parameters p_;
};

}  // namespace footfall::cito
