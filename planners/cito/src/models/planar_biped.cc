#include "footfall/cito/models/planar_biped.h"

namespace footfall::cito {

PlanarBiped::PlanarBiped(Parameters p) : PlanarTreeModel(Tree(p)), p_(p) {}

PlanarRigidBodyModel PlanarBiped::Tree(const Parameters& p) {
  PlanarRigidBodyModel tree(p.torso_mass, {0.0, p.torso_com}, p.torso_inertia, p.gravity);
  for (const std::string side : {"left", "right"}) {
    const int thigh = tree.AddBody({.name = "thigh_" + side,
                                    .parent = -1,
                                    .joint = PlanarJoint::kRevolute,
                                    .mass = p.thigh_mass,
                                    .com = {0.0, -p.thigh_com},
                                    .inertia = p.thigh_inertia});
    tree.AddBody({.name = "shin_" + side,
                  .parent = thigh,
                  .joint = PlanarJoint::kRevolute,
                  .joint_origin = {0.0, -p.thigh_length},
                  .mass = p.shin_mass,
                  .com = {0.0, -p.shin_com},
                  .inertia = p.shin_inertia});
  }
  return tree;
}

Eigen::MatrixXd PlanarBiped::InputMatrix() const {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(kNq, kNu);
  for (int a = 0; a < kNu; ++a) B(3 + a, a) = 1.0;  // each motor drives its joint (and reacts on its parent)
  return B;
}

Eigen::VectorXd PlanarBiped::q_lower() const {
  Eigen::VectorXd v(kNq);
  v << -1e3, -1e3, p_.pitch_min, p_.hip_min, p_.knee_min, p_.hip_min, p_.knee_min;
  return v;
}
Eigen::VectorXd PlanarBiped::q_upper() const {
  Eigen::VectorXd v(kNq);
  v << 1e3, 1e3, p_.pitch_max, p_.hip_max, p_.knee_max, p_.hip_max, p_.knee_max;
  return v;
}
Eigen::VectorXd PlanarBiped::u_lower() const { return -u_upper(); }
Eigen::VectorXd PlanarBiped::u_upper() const {
  Eigen::VectorXd v(kNu);
  v << p_.hip_torque_max, p_.knee_torque_max, p_.hip_torque_max, p_.knee_torque_max;
  return v;
}

std::vector<Segment> PlanarBiped::CollisionSegments(const double* q) const {
  std::vector<Segment> out;
  const Eigen::Vector2d hip(q[0], q[1]);
  for (int leg = 0; leg < 2; ++leg) {
    Eigen::Vector2d knee, foot;
    ContactPoint(q, 2 + leg, knee.data());
    ContactPoint(q, leg, foot.data());
    out.push_back({hip, knee, 3.0});
    out.push_back({knee, foot, 3.0});
  }
  return out;
}

std::vector<Segment> PlanarBiped::Draw(const double* q) const {
  std::vector<Segment> out = CollisionSegments(q);
  const Eigen::Vector2d head = rbd_.PointPosition<double>(Eigen::Map<const Eigen::VectorXd>(q, kNq), -1,
                                                          Eigen::Vector2d(0.0, p_.torso_length));
  out.push_back({Eigen::Vector2d(q[0], q[1]), head, 4.0});
  return out;
}

}  // namespace footfall::cito
