#pragma once
/// @file planar_biped.h
/// @brief Planar five-link biped (Posa 2014's walker, 59.4): a torso on a floating base
/// (x, z, pitch), two thighs on revolute hips, two shins on revolute knees, point feet, and a
/// motor at every hip and knee.
///
/// q = (x, z, pitch, hip_left, knee_left, hip_right, knee_right) (m, m, rad ...); the base
/// origin is the hip joint. u = the four joint torques (N m), in the same order.
/// A thigh's angle is pitch + hip; a shin's is pitch + hip + knee. With planar_rigid_body.h's
/// sign (a positive angle swings a leg pointing down towards -x) a positive knee bends the
/// shin backwards, as a human knee does. "Left" and "right" only name the two legs: in the
/// plane they overlap.
///
/// The default parameters are RABBIT's (C. Chevallereau et al., "RABBIT: a testbed for
/// advanced control theory", IEEE Control Systems 23(5), 2003), the five-link biped of the
/// hybrid-zero-dynamics literature: 32 kg, legs of 0.8 m.

#include <string>
#include <vector>

#include "footfall/cito/models/planar_tree_model.h"

namespace footfall::cito {

class PlanarBiped final : public PlanarTreeModel<PlanarBiped> {
 public:
  struct Parameters {
    double torso_mass = 12.0;      ///< kg
    double torso_inertia = 1.33;   ///< kg m^2 about its COM
    double torso_com = 0.24;       ///< m above the hip
    double torso_length = 0.625;   ///< m, hip to head (drawn; the torso does not touch)
    double thigh_mass = 6.8;       ///< kg (each)
    double thigh_inertia = 0.47;   ///< kg m^2 about its COM
    double thigh_com = 0.11;       ///< m below the hip
    double thigh_length = 0.4;     ///< m, hip to knee
    double shin_mass = 3.2;        ///< kg (each)
    double shin_inertia = 0.2;     ///< kg m^2 about its COM
    double shin_com = 0.24;        ///< m below the knee
    double shin_length = 0.4;      ///< m, knee to foot
    double hip_min = -1.5, hip_max = 1.5;      ///< rad, thigh relative to the torso
    double knee_min = 0.0, knee_max = 2.4;     ///< rad, shin relative to the thigh (bends backwards)
    double pitch_min = -0.8, pitch_max = 0.8;  ///< rad
    double hip_torque_max = 150.0;   ///< N m
    double knee_torque_max = 150.0;  ///< N m
    double gravity = 9.81;
  };
  /// Compile-time sizes: the jets of the fast derivative paths (cito_blocks.h) need them.
  static constexpr int kNq = 7, kNu = 4, kNc = 2;
  /// Collision points: each knee and the middle of each shin (the links that can scuff).
  static constexpr int kNcol = 4;

  explicit PlanarBiped(Parameters p);

  std::string name() const override { return "planar_biped"; }
  int nq() const override { return kNq; }
  int nu() const override { return kNu; }
  int num_contacts() const override { return kNc; }
  std::vector<std::string> coordinate_names() const override {
    return {"x", "z", "pitch", "hip_left", "knee_left", "hip_right", "knee_right"};
  }
  std::vector<std::string> input_names() const override {
    return {"hip_left_torque", "knee_left_torque", "hip_right_torque", "knee_right_torque"};
  }
  Eigen::MatrixXd InputMatrix() const override;
  Eigen::VectorXd q_lower() const override;
  Eigen::VectorXd q_upper() const override;
  Eigen::VectorXd u_lower() const override;
  Eigen::VectorXd u_upper() const override;
  int num_collision_points() const override { return kNcol; }
  /// The legs, hip to knee to foot (the torso stays above the hips).
  std::vector<Segment> CollisionSegments(const double* q) const override;
  std::vector<Segment> Draw(const double* q) const override;
  const Parameters& parameters() const { return p_; }

  /// Body indices in the tree (Tree adds them in this order).
  static constexpr int kThighLeft = 0, kShinLeft = 1, kThighRight = 2, kShinRight = 3;

 private:
  friend class PlanarTreeModel<PlanarBiped>;
  static PlanarRigidBodyModel Tree(const Parameters& p);
  /// Contacts 0, 1: the left and right foot; collision points 2, 3: the knees; 4, 5: mid-shins.
  Site site(int c) const {
    const int shin = c % 2 == 0 ? kShinLeft : kShinRight;
    if (c < 2) return {shin, {0.0, -p_.shin_length}};
    if (c < 4) return {shin, {0.0, 0.0}};
    return {shin, {0.0, -0.5 * p_.shin_length}};
  }

  Parameters p_;
};

}  // namespace footfall::cito
