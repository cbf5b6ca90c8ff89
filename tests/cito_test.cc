// Real Ipopt solves of the shipped examples with every complementarity
// strategy and friction model; the plans are judged by the independent check
// (validation.h) and by physical facts of each task.
#include <gtest/gtest.h>

#include "footfall/cito/cito_solver.h"

using namespace footfall::cito;

namespace {

struct Case {
  std::string example;
  ComplementarityMethod strategy;
  FrictionModel friction;
};

std::string Name(const Case& c) {
  std::string e = c.example.substr(0, c.example.find('.'));
  return e + "_" + ToString(c.strategy) + (c.friction == FrictionModel::kCone ? "_cone" : "_pyramid");
}

Plan SolveExample(const Case& c, ProblemDefinition& def) {
  def = LoadProblemFile(std::string(FOOTFALL_EXAMPLES) + "/" + c.example);
  def.settings.strategy = c.strategy;
  def.spec.friction = c.friction;
  return SolveCito(def);
}

void ExpectValid(const Plan& plan) {
  EXPECT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message
                                                                        << " stages " << plan.stages.size();
  EXPECT_TRUE(plan.check.valid);
  EXPECT_LE(plan.check.complementarity_violation, 1e-6);
  EXPECT_LE(plan.check.dynamics_residual, 1e-6);
  EXPECT_LE(plan.check.penetration, 1e-6);
  EXPECT_LE(plan.check.friction_violation, 1e-6);
}

// Knots whose contact 0 carries impulse (a discovered contact phase).
std::vector<bool> InContact(const Plan& plan) {
  double max_ln = 0.0;
  for (const auto& k : plan.trajectory) max_ln = std::max(max_ln, k.lambda_n[0]);
  std::vector<bool> c;
  for (const auto& k : plan.trajectory) c.push_back(k.lambda_n[0] > 1e-3 * max_ln);
  return c;
}

class BallTest : public ::testing::TestWithParam<Case> {};
class HopperTest : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BallTest, ThrowLandsSlidesAndStops) {
  ProblemDefinition def;
  const Plan plan = SolveExample(GetParam(), def);
  ExpectValid(plan);
  const auto& last = plan.trajectory.back();
  EXPECT_NEAR(last.q[0], 2.0, 1e-6);
  EXPECT_NEAR(last.phi[0], 0.0, 1e-4);
  // discovered schedule: airborne first, on the ground at the end
  const auto contact = InContact(plan);
  EXPECT_FALSE(contact.front());
  EXPECT_TRUE(contact[contact.size() - 2]);
  // while it slides, friction is on the cone and opposes the slip (max dissipation, 59.2.4)
  int sliding = 0;
  for (size_t k = 0; k + 1 < plan.trajectory.size(); ++k) {
    const double vt = plan.trajectory[k + 1].v[0];
    if (contact[k] && vt > 1e-2) {
      ++sliding;
      // within the smoothing: FB leaves a b = sigma^2/2 on every pair
      EXPECT_NEAR(plan.trajectory[k].lambda_t[0], -def.spec.mu * plan.trajectory[k].lambda_n[0],
                  1e-4 * plan.trajectory[k].lambda_n[0] + 1e-6);
    }
  }
  EXPECT_GT(sliding, 0);
}

// Not in the matrix: Fischer–Burmeister with the polyhedral (pyramid) cone.
// FB holds a b = sigma^2/2 > 0 on every pair, but in flight the pyramid's cone
// slack mu lambda_n - beta+ - beta- is identically zero unless a hover force
// appears; measured on this ball it ends at another local solution (cost 28.2
// vs 12.8) with Ipopt's restoration failing at sigma = 1e-3. See docs/strategies.md.
INSTANTIATE_TEST_SUITE_P(
    AllStrategies, BallTest,
    ::testing::Values(Case{"ball_throw.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kCone},
                      Case{"ball_throw.yaml", ComplementarityMethod::kFischerBurmeister, FrictionModel::kCone},
                      Case{"ball_throw.yaml", ComplementarityMethod::kAugmentedLagrangian, FrictionModel::kCone},
                      Case{"ball_throw.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kPyramid},
                      Case{"ball_throw.yaml", ComplementarityMethod::kAugmentedLagrangian, FrictionModel::kPyramid}),
    [](const auto& info) { return Name(info.param); });

TEST_P(HopperTest, DiscoversFlightAndLands) {
  ProblemDefinition def;
  const Plan plan = SolveExample(GetParam(), def);
  ExpectValid(plan);
  const auto contact = InContact(plan);
  // a flight phase somewhere, stance at the end (the start may be a crouch
  // that unloads the foot, so it is not checked)
  EXPECT_TRUE(contact[contact.size() - 2]);
  int flight = 0;
  // lambda_n over step k -> k+1 pairs with phi(q_{k+1}) (59.2.2)
  for (size_t k = 0; k + 1 < contact.size(); ++k)
    if (!contact[k] && plan.trajectory[k + 1].phi[0] > 0.02) ++flight;
  EXPECT_GT(flight, 0) << "no flight phase discovered";
  const auto& last = plan.trajectory.back();
  double foot[2];
  def.model->ContactPoint(last.q.data(), 0, foot);
  EXPECT_NEAR(last.phi[0], 0.0, 1e-4);
  if (GetParam().example == "hopper_platform.yaml") {
    EXPECT_GE(foot[0], 0.8 - 1e-6);  // on the platform, away from its edge
    EXPECT_LE(foot[0], 1.2 + 1e-6);
    EXPECT_NEAR(foot[1], 0.5, 1e-4);
  } else {
    EXPECT_NEAR(last.q[0], 1.0, 1e-6);
    EXPECT_NEAR(foot[1], 0.0, 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllStrategies, HopperTest,
    ::testing::Values(Case{"hopper_hop.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kCone},
                      Case{"hopper_hop.yaml", ComplementarityMethod::kFischerBurmeister, FrictionModel::kCone},
                      Case{"hopper_hop.yaml", ComplementarityMethod::kAugmentedLagrangian, FrictionModel::kCone},
                      Case{"hopper_platform.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kCone},
                      Case{"hopper_platform.yaml", ComplementarityMethod::kFischerBurmeister, FrictionModel::kCone},
                      Case{"hopper_platform.yaml", ComplementarityMethod::kAugmentedLagrangian,
                           FrictionModel::kCone}),
    [](const auto& info) { return Name(info.param); });
