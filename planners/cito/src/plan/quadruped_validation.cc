// The quadruped's independent check: everything is recomputed from the knots alone, with its
// own rotations (Eigen::AngleAxisd, not so3::Exp) and the torque summed from the impulses (the
// transcription's torque variable is not read), so a transcription error cannot hide in it.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "footfall/cito/transcription/quadruped_problem.h"

namespace footfall::cito {

namespace {

constexpr double kGravity = 9.81;

Eigen::Matrix3d Rotation(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle == 0.0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
}

}  // namespace

QuadrupedCheck CheckQuadrupedPlan(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& traj,
                                  const QuadrupedTolerances& tol) {
  QuadrupedCheck c;
  const SingleRigidBodyQuadruped& robot = spec.robot;
  const double h = spec.dt, m = robot.mass;
  const double pushing = tol.contact_impulse * m * kGravity * h;
  auto residual = [&](double value) { c.dynamics_residual = std::max(c.dynamics_residual, std::abs(value)); };
  auto gap = [&](const Eigen::Vector3d& p) { return spec.terrain.Distance(p.data()); };
  for (size_t k = 0; k < traj.size(); ++k) {
    const QuadrupedKnot& a = traj[k];
    const Eigen::Matrix3d Ra = Rotation(a.theta);
    for (int i = 0; i < SingleRigidBodyQuadruped::kFeet; ++i) {
      const Eigen::Vector3d b = Ra.transpose() * (a.feet[i] - a.r) - robot.nominal_feet[i];
      c.kinematic_violation = std::max(c.kinematic_violation, (b.cwiseAbs() - robot.max_deviation).maxCoeff());
      c.penetration = std::max(c.penetration, -gap(a.feet[i]));
    }
    if (k + 1 == traj.size()) break;
    const QuadrupedKnot& b = traj[k + 1];
    const Eigen::Matrix3d Rb = Rotation(b.theta);
    // Newton–Euler over the step, impulses at the end of it (quadruped_blocks.h).
    Eigen::Vector3d linear = m * (b.v - a.v) - m * h * Eigen::Vector3d(0.0, 0.0, -kGravity);
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();
    for (int i = 0; i < SingleRigidBodyQuadruped::kFeet; ++i) {
      linear -= a.impulse[i];
      torque += (b.feet[i] - b.r).cross(a.impulse[i]);
    }
    const Eigen::Vector3d angular =
        robot.inertia * (b.w - a.w) + h * b.w.cross(robot.inertia * b.w) - Rb.transpose() * torque;
    const Eigen::Vector3d position = b.r - a.r - 0.5 * h * (a.v + b.v);
    // The rotation left over by R_{k+1} = R_k Exp(h (w_k + w_{k+1}) / 2), as an angle.
    const Eigen::AngleAxisd left_over(Ra.transpose() * Rb * Rotation(-0.5 * h * (a.w + b.w)));
    for (int j = 0; j < 3; ++j) {
      residual(linear[j]);
      residual(angular[j]);
      residual(position[j]);
    }
    residual(left_over.angle());
    for (int i = 0; i < SingleRigidBodyQuadruped::kFeet; ++i) {
      const Eigen::Vector3d& F = a.impulse[i];
      Eigen::Vector3d n;
      const double phi = spec.terrain.Distance(b.feet[i].data(), n.data());
      const double lambda_n = n.dot(F);
      const Eigen::Vector3d d = b.feet[i] - a.feet[i];
      const double slip = (d - n * n.dot(d)).norm();
      c.complementarity_residual = std::max({c.complementarity_residual, std::abs(std::min(phi, lambda_n)),
                                             std::abs(std::min(lambda_n, slip / h))});
      c.friction_violation = std::max({c.friction_violation, (F - n * lambda_n).norm() - spec.mu * lambda_n, -lambda_n});
      if (lambda_n > pushing) c.max_stance_slip = std::max(c.max_stance_slip, slip);
      // Between the knots the foot moves on the chord: 10 samples against the exact terrain.
      for (int s = 1; s < 10; ++s)
        c.swept_penetration = std::max(c.swept_penetration, -gap(a.feet[i] + d * (s / 10.0)));
    }
  }
  c.valid = c.dynamics_residual <= tol.dynamics && c.complementarity_residual <= tol.complementarity &&
            c.penetration <= tol.penetration && c.swept_penetration <= tol.swept && c.friction_violation <= tol.friction &&
            c.kinematic_violation <= tol.kinematics && c.max_stance_slip <= tol.slip;
  return c;
}

}  // namespace footfall::cito
