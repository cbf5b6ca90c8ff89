/// @file quadruped_test.cc
/// @brief The single-rigid-body quadruped (issue 14 item 2): SO(3) by the exponential map against
/// closed-form rotations, the 3-D terrain's exact distance, and contact-implicit solves checked by
/// the independent QuadrupedCheck.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "footfall/cito/models/so3.h"
#include "footfall/cito/terrain/terrain3d.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/cito/plan/quadruped_plan.h"
#include <map>
#include "footfall/cito/transcription/quadruped_problem.h"
#include "footfall/referee/quadruped_referee.h"

namespace footfall::cito {
namespace {

using Eigen::Vector3d;

Eigen::Matrix3d AngleAxis(double angle, const Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(So3, ExpIsTheClosedFormRotation) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double angle : {0.0, 1e-9, 1e-4, 0.0999, 0.1001, 0.5, 2.0, 3.1}) {
    const Vector3d axis = Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Matrix3d R = so3::Exp<double>(angle * axis);
    EXPECT_LT((R - AngleAxis(angle, axis)).norm(), 1e-14) << angle;
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14) << angle;
    EXPECT_LT((so3::Log(R) - angle * axis).norm(), angle > 3.0 ? 1e-7 : 1e-12) << angle;
  }
  // About z: the rotation matrix written out.
  const double a = 0.7;
  Eigen::Matrix3d Rz;
  Rz << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  EXPECT_LT((so3::Exp<double>(Vector3d(0, 0, a)) - Rz).norm(), 1e-15);
}

TEST(So3, ExpMapStepsIntegrateAConstantRateExactly) {
  // R_{k+1} = R_k Exp(h w) with a constant body rate is the closed form R_0 Exp(t w) at every
  // step; adding h w to the rotation vector is not (it drifts as soon as R_0 is not about w).
  const Vector3d w(0.3, -1.1, 0.8), theta0(0.4, 0.2, -0.5);
  const double h = 0.02;
  Eigen::Matrix3d R = so3::Exp<double>(theta0);
  Vector3d added = theta0;
  for (int k = 1; k <= 200; ++k) {
    R = R * so3::Exp<double>(h * w);
    added += h * w;
    const Eigen::Matrix3d closed = AngleAxis(theta0.norm(), theta0) * AngleAxis(k * h * w.norm(), w);
    ASSERT_LT((R - closed).norm(), 1e-12) << k;
    // The transcription's residual of the same step vanishes (rotation vectors below 3 rad,
    // where Log is well conditioned).
    const Vector3d theta1 = so3::Log(closed);
    const Vector3d theta_prev = so3::Log(closed * so3::Exp<double>(-h * w));
    if (theta1.norm() < 3.0 && theta_prev.norm() < 3.0) {
      EXPECT_LT(so3::ExpMapStepResidual<double>(theta_prev, theta1, w, h).norm(), 1e-13) << k;
    }
  }
  EXPECT_GT((so3::Exp<double>(added) - R).norm(), 0.1);
}

TEST(Terrain3d, DistanceAndNormalOfGroundFacesEdgesAndCorners) {
  const double r = 0.02;
  const Terrain3d t({TerrainBox3d{1.0, 2.0, -0.5, 0.5, 0.3}}, r);
  Vector3d n;
  auto d = [&](double x, double y, double z) {
    const double p[3] = {x, y, z};
    return t.Distance(p, n.data());
  };
  EXPECT_NEAR(d(0.0, 0.0, 0.25), 0.25, 1e-15);  // above the ground
  EXPECT_EQ(n, Vector3d(0, 0, 1));
  EXPECT_NEAR(d(1.5, 0.0, 0.4), 0.1, 1e-15);    // above the box top
  EXPECT_NEAR(d(0.95, 0.0, 0.2), 0.05, 1e-15);  // in front of the box's -x wall: 5 cm, not 20
  EXPECT_LT((n - Vector3d(-1, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(d(1.5, 0.6, 0.1), 0.1, 1e-15);    // beside the +y wall
  EXPECT_LT((n - Vector3d(0, 1, 0)).norm(), 1e-15);
  // Beyond the rounded top edge of the -x wall, and the corner above (-x, +y): distance to the
  // inner box minus r.
  const Vector3d edge_centre(1.0 + r, 0.0, 0.3 - r), corner_centre(1.0 + r, 0.5 - r, 0.3 - r);
  const Vector3d p1(0.9, 0.0, 0.4), p2(0.9, 0.6, 0.4);
  EXPECT_NEAR(d(p1.x(), p1.y(), p1.z()), (p1 - edge_centre).norm() - r, 1e-15);
  EXPECT_LT((n - (p1 - edge_centre).normalized()).norm(), 1e-15);
  EXPECT_NEAR(d(p2.x(), p2.y(), p2.z()), (p2 - corner_centre).norm() - r, 1e-15);
  // The normal is the distance's gradient (finite differences).
  for (const Vector3d& p : {p1, p2, Vector3d(0.95, 0.2, 0.2), Vector3d(1.4, 0.3, 0.35)}) {
    d(p.x(), p.y(), p.z());
    const Vector3d normal = n;
    for (int j = 0; j < 3; ++j) {
      Vector3d a = p, b = p;
      a[j] += 1e-7;
      b[j] -= 1e-7;
      EXPECT_NEAR((d(a.x(), a.y(), a.z()) - d(b.x(), b.y(), b.z())) / 2e-7, normal[j], 1e-7);
    }
  }
  // Inside the box, the nearest face; without ground, a gap is bottomless.
  EXPECT_NEAR(d(1.5, 0.0, 0.25), -0.05, 1e-15);
  const Terrain3d stones({TerrainBox3d{0.0, 0.4, -0.2, 0.2, 0.0}, TerrainBox3d{0.6, 1.0, -0.2, 0.2, 0.0}}, r, false);
  const double p[3] = {0.5, 0.0, -5.0};
  EXPECT_NEAR(stones.Distance(p), 0.1, 1e-15);  // 5 m down in the gap: 10 cm from either stone's wall
}

/// The quadruped standing still for 0.5 s: every step the feet carry m g h, each a quarter (the
/// force cost's choice among the statically indeterminate splits), no foot moves, and the
/// check agrees.
// TOWR's start for a given gait (59.9): a foot stands still through each stance phase at a
// foothold clear of every edge (here a 0.15 m gap between two stones, no ground), and swings to
// the next one lifted above the terrain.
TEST(Quadruped, GivenGaitGuessStandsOnFootholdsClearOfTheGap) {
  const ProblemDefinition p = ParseProblem(R"(model: quadruped
horizon: {steps: 48, dt: 0.05}
terrain:
  ground: false
  edge_radius: 0.02
  boxes: [{x_min: -1.0, x_max: 0.45, y_min: -1, y_max: 1, height: 0.0},
          {x_min: 0.6, x_max: 3.0, y_min: -1, y_max: 1, height: 0.0}]
contact:
  swing_clearance: 0.03
  foothold_margin: 0.03
  phases:
    - [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6]
    - [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4]
    - [0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4]
    - [0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6]
initial: {base: [0.0, 0.0, 0.45]}
final: {base: [1.0, 0.0, 0.45]}
)");
  ASSERT_TRUE(p.quadruped);
  const QuadrupedSpec& spec = *p.quadruped;
  const QuadrupedTranscription t(spec);
  const std::vector<QuadrupedKnot> guess = t.ExtractTrajectory(t.mpcc().nlp().x_initial());
  const double clear = 0.03 + 0.02;  // margin + rounding
  for (int i = 0; i < 4; ++i) {
    int crossings = 0;
    double highest = 0.0;
    for (int k = 0; k < spec.steps; ++k) {
      const Vector3d& a = guess[k].feet[i];
      const Vector3d& b = guess[k + 1].feet[i];
      highest = std::max(highest, b.z());
      crossings += (a.x() < 0.5) != (b.x() < 0.5);
      if (!spec.contact_schedule[i][k]) continue;
      EXPECT_LT((b - a).norm(), 1e-12) << "foot " << i << " slides in stance at step " << k;
      EXPECT_NEAR(b.z(), 0.0, 1e-12) << "foot " << i << " at step " << k;
      EXPECT_TRUE(b.x() <= 0.45 - clear + 1e-12 || b.x() >= 0.6 + clear - 1e-12)
          << "foot " << i << " stands at x = " << b.x() << " at step " << k;
    }
    EXPECT_EQ(crossings, 1) << "foot " << i;
    EXPECT_GT(highest, 0.03) << "foot " << i << " swings at the terrain's height";
  }
}

TEST(Quadruped, StandsStill) {
  QuadrupedSpec spec;
  spec.steps = 10;
  spec.base_final = spec.base_initial;
  const QuadrupedPlan plan = SolveQuadruped(spec, ComplementarityMethod::kRelaxation);
  ASSERT_EQ(plan.status, "solved") << plan.message;
  EXPECT_TRUE(plan.check.valid) << plan.check.dynamics_residual << " " << plan.check.complementarity_residual;
  const double weight = spec.robot.mass * 9.81 * spec.dt;
  for (int k = 0; k < spec.steps; ++k)
    for (const Vector3d& F : plan.trajectory[k].impulse) EXPECT_LT((F - Vector3d(0, 0, weight / 4)).norm(), 1e-6) << k;
  for (const auto& kn : plan.trajectory)
    for (int i = 0; i < 4; ++i) EXPECT_LT((kn.feet[i] - plan.trajectory[0].feet[i]).norm(), 1e-6);
}

/// 0.4 m forward in 1.2 s on flat ground with no gait given, with the cone and with the inscribed
/// pyramid: every foot must step (its kinematic box is 0.3 m long), each lifts off and lands ahead,
/// the plan is valid under the check (which also bounds the slip of a pushing foot) and MuJoCo's
/// counterpart executes it. 1 m in 2.4 s, TOWR's flat task, is a benchmark (bench/quadruped_bench.cc).
class QuadrupedFriction : public ::testing::TestWithParam<FrictionModel> {};

TEST_P(QuadrupedFriction, StepsForwardWithADiscoveredGait) {
  QuadrupedSpec spec;
  spec.steps = 24;
  spec.base_final = Vector3d(0.4, 0.0, 0.45);
  spec.friction = GetParam();
  const QuadrupedPlan plan = SolveQuadruped(spec, ComplementarityMethod::kRelaxation);
  ASSERT_EQ(plan.status, "solved") << plan.message;
  const QuadrupedCheck& c = plan.check;
  EXPECT_TRUE(c.valid) << "dynamics " << c.dynamics_residual << ", complementarity " << c.complementarity_residual
                       << ", penetration " << c.penetration << ", friction " << c.friction_violation
                       << ", kinematics " << c.kinematic_violation << ", slip " << c.max_stance_slip;
  const double pushing = 1e-3 * spec.robot.mass * 9.81 * spec.dt;
  for (int i = 0; i < 4; ++i) {
    int swing_steps = 0;
    double highest = 0.0;
    for (int k = 0; k < spec.steps; ++k) {
      swing_steps += plan.trajectory[k].impulse[i].z() < pushing;
      highest = std::max(highest, plan.trajectory[k].feet[i].z());
    }
    EXPECT_GT(swing_steps, 0) << "foot " << i << " never lifts";
    EXPECT_GT(highest, 0.01) << "foot " << i << " shuffles (swing clearance 3 cm)";
    EXPECT_GT(plan.trajectory.back().feet[i].x() - plan.trajectory.front().feet[i].x(), 0.2) << "foot " << i;
  }
  EXPECT_LT((plan.trajectory.back().r - spec.base_final).norm(), 1e-6);
  // The pyramid is inside the cone, and a pushing foot's tangential force stays in it.
  if (GetParam() == FrictionModel::kPyramid)
    for (int k = 0; k < spec.steps; ++k)
      for (const Vector3d& F : plan.trajectory[k].impulse) {
        EXPECT_LE(std::abs(F.x()), spec.mu / std::sqrt(2.0) * F.z() + 1e-8) << k;
        EXPECT_LE(std::abs(F.y()), spec.mu / std::sqrt(2.0) * F.z() + 1e-8) << k;
      }
  // MuJoCo's counterpart (four light feet on prismatic legs) executes it.
  const referee::QuadrupedRefereeReport report = referee::RunQuadrupedReferee(spec, plan.trajectory);
  EXPECT_TRUE(report.pass) << referee::QuadrupedReportSummary(report);
  std::printf("%s", referee::QuadrupedReportSummary(report).c_str());
}

INSTANTIATE_TEST_SUITE_P(Quadruped, QuadrupedFriction, ::testing::Values(FrictionModel::kCone, FrictionModel::kPyramid),
                         [](const auto& info) { return info.param == FrictionModel::kCone ? "cone" : "pyramid"; });

}  // namespace
}  // namespace footfall::cito
