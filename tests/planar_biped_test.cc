// The five-link biped (planar_biped.h): its kinematics against closed-form legs, its terms on
// the shared planar tree, and a real solve of one step that MuJoCo executes (issue 14, item 1).
#include <gtest/gtest.h>

#include <cmath>

#include "footfall/cito/models/planar_biped.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/referee/referee.h"
#include "test_files.h"

using namespace footfall;
using namespace footfall::cito;

namespace {

Eigen::VectorXd Pose(double x, double z, double pitch, double hl, double kl, double hr, double kr) {
  Eigen::VectorXd q(7);
  q << x, z, pitch, hl, kl, hr, kr;
  return q;
}

Eigen::Vector2d Point(const PlanarBiped& m, const Eigen::VectorXd& q, int c) {
  Eigen::Vector2d p;
  m.ContactPoint(q.data(), c, p.data());
  return p;
}

}  // namespace

// A leg pointing down at thigh angle a and shin angle a + k reaches hip + (-l1 sin a - l2 sin(a + k),
// -l1 cos a - l2 cos(a + k)) (planar_rigid_body.h: a positive angle swings it towards -x).
TEST(PlanarBiped, FeetAndKneesWhereTheLegsReach) {
  const PlanarBiped m(PlanarBiped::Parameters{});
  const double pitch = 0.1, hl = -0.4, kl = 0.7, hr = 0.3, kr = 0.2;
  const Eigen::VectorXd q = Pose(0.2, 0.9, pitch, hl, kl, hr, kr);
  const auto reach = [&](double a, double k) {
    return Eigen::Vector2d(0.2 - 0.4 * std::sin(a) - 0.4 * std::sin(a + k), 0.9 - 0.4 * std::cos(a) - 0.4 * std::cos(a + k));
  };
  EXPECT_LT((Point(m, q, 0) - reach(pitch + hl, kl)).norm(), 1e-12);
  EXPECT_LT((Point(m, q, 1) - reach(pitch + hr, kr)).norm(), 1e-12);
  EXPECT_LT((Point(m, q, 2) - Eigen::Vector2d(0.2 - 0.4 * std::sin(pitch + hl), 0.9 - 0.4 * std::cos(pitch + hl))).norm(),
            1e-12);
  EXPECT_LT((Point(m, q, 4) - 0.5 * (Point(m, q, 2) + Point(m, q, 0))).norm(), 1e-12);  // mid-shin
  EXPECT_EQ(m.num_contacts(), 2);
  EXPECT_EQ(m.num_collision_points(), 4);
  EXPECT_NEAR(m.total_mass(), 12.0 + 2 * (6.8 + 3.2), 1e-12);
  // The fixture's standing pose: both feet on the ground, 0.3 m apart.
  const Eigen::VectorXd stand = Pose(0.0, 0.74, 0.0, -0.5368078184, 0.6736297235, -0.1368219052, 0.6736297235);
  EXPECT_LT((Point(m, stand, 0) - Eigen::Vector2d(0.15, 0.0)).norm(), 1e-9);
  EXPECT_LT((Point(m, stand, 1) - Eigen::Vector2d(-0.15, 0.0)).norm(), 1e-9);
}

// Potential energy from the links' centres of mass, and the motors on the four joints.
TEST(PlanarBiped, EnergyAndInputsAreTheLinks) {
  const PlanarBiped m(PlanarBiped::Parameters{});
  const Eigen::VectorXd q = Pose(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0), v = Eigen::VectorXd::Zero(7);
  // Upright: torso COM 0.24 above the hip, thighs' 0.11 below, shins' 0.4 + 0.24 below.
  const double V = 9.81 * (12.0 * 1.24 + 2 * 6.8 * 0.89 + 2 * 3.2 * 0.36);
  EXPECT_NEAR(m.Energy(q.data(), v.data()), V, 1e-9);
  const Eigen::MatrixXd B = m.InputMatrix();
  EXPECT_EQ(B.topRows(3).norm(), 0.0);
  EXPECT_EQ((B.bottomRows(4) - Eigen::MatrixXd::Identity(4, 4)).norm(), 0.0);
}

// One step with no schedule given: the plan is valid by the independent check (no tunnelling of
// the feet, knees or shins between knots), a foot leaves the ground and lands ahead, and MuJoCo's
// twin of the biped executes it.
TEST(PlanarBiped, OneStepIsValidAndMujocoExecutesIt) {
  const ProblemDefinition def = LoadProblemFile(testing_support::Fixture("biped_step.yaml"));
  const Plan plan = SolveCito(def);
  ASSERT_TRUE(plan.check.valid) << plan.status << ": " << plan.message;
  EXPECT_LE(plan.check.swept_penetration, 1e-3);
  const PlanarBiped& m = static_cast<const PlanarBiped&>(*def.model);
  double highest_foot = 0.0;
  for (const Knot& k : plan.trajectory)
    for (int c = 0; c < 2; ++c) highest_foot = std::max(highest_foot, Point(m, k.q, c)[1]);
  EXPECT_GT(highest_foot, 0.02) << "no foot swung";
  const Knot& last = plan.trajectory.back();
  EXPECT_NEAR(Point(m, last.q, 1)[0] - Point(m, last.q, 0)[0], 0.3, 1e-3);  // the right foot ahead
  const referee::RefereeReport r = referee::RunReferee(def, referee::RefereePlan{plan});
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
}
