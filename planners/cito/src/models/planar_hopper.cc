#include "footfall/cito/models/planar_hopper.h"

#include <cmath>

namespace footfall::cito {

PlanarHopper::PlanarHopper(Parameters p) : PlanarTreeModel(Tree(p)), p_(p) {}

PlanarRigidBodyModel PlanarHopper::Tree(const Parameters& p) {
  PlanarRigidBodyModel tree(p.body_mass, {0.0, 0.0}, p.body_inertia, p.gravity);
  const int thigh = tree.AddBody({.name = "thigh",
                                  .parent = -1,
                                  .joint = PlanarJoint::kRevolute,
                                  .mass = p.thigh_mass,
                                  .com = {0.0, -p.thigh_com},
                                  .inertia = p.thigh_inertia});
  tree.AddBody({.name = "foot",
                .parent = thigh,
                .joint = PlanarJoint::kPrismatic,
                .prismatic_axis = {0.0, -1.0},
                .mass = p.foot_mass,
                .inertia = p.foot_inertia});
  return tree;
}

Eigen::MatrixXd PlanarHopper::InputMatrix() const {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(5, 2);
  B(3, 0) = 1.0;  // hip torque drives the leg angle (and reacts on the body)
  B(4, 1) = 1.0;  // leg force extends the leg
  return B;
}

Eigen::VectorXd PlanarHopper::q_lower() const {
  Eigen::VectorXd v(5);
  v << -1e3, -1e3, p_.pitch_min, p_.hip_min, p_.leg_min;
  return v;
}
Eigen::VectorXd PlanarHopper::q_upper() const {
  Eigen::VectorXd v(5);
  v << 1e3, 1e3, p_.pitch_max, p_.hip_max, p_.leg_max;
  return v;
}
Eigen::VectorXd PlanarHopper::u_lower() const { return -u_upper(); }
Eigen::VectorXd PlanarHopper::u_upper() const { return Eigen::Vector2d(p_.hip_torque_max, p_.leg_force_max); }

std::vector<Segment> PlanarHopper::Draw(const double* q) const {
  const double c = std::cos(q[2]), s = std::sin(q[2]);
  auto body = [&](double px, double pz) { return Eigen::Vector2d(q[0] + c * px + s * pz, q[1] - s * px + c * pz); };
  const double hw = kBodyHalfWidth, hh = kBodyHalfHeight;
  const Eigen::Vector2d a = body(-hw, -hh), b = body(hw, -hh), d = body(hw, hh), e = body(-hw, hh);
  double foot[2];
  ContactPoint(q, 0, foot);
  return {{a, b, 2.0}, {b, d, 2.0}, {d, e, 2.0}, {e, a, 2.0}, {Eigen::Vector2d(q[0], q[1]), {foot[0], foot[1]}, 3.0}};
}

std::vector<Segment> PlanarHopper::CollisionSegments(const double* q) const {
  // The stick figure is the collision geometry: the body's outline and the leg, hip to foot.
  return Draw(q);
}

}  // namespace footfall::cito
