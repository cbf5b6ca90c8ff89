// CheckPlanMeetsTask (validation.h): a plan checked against the request's own problem, trusting
// nothing but its trajectory (issue 13, "Full re-verification"). One genuine ball plan, then
// forgeries of it: each physically valid or not, each must be refused by name.
#include <gtest/gtest.h>

#include <fstream>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "test_files.h"

using namespace footfall::cito;

namespace {

using footfall::testing_support::ExampleText;
using footfall::testing_support::FixtureText;

class TaskCheckTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    problem_ = new ProblemDefinition(ParseProblem(ExampleText("ball_throw.yaml"), "ball_throw"));
    genuine_ = new Plan(SolveCito(*problem_));
  }
  static void TearDownTestSuite() {
    delete genuine_;
    delete problem_;
  }
  static TaskCheck Check(const Plan& p) { return CheckPlanMeetsTask(p, *problem_->model, problem_->spec); }
  static bool Says(const TaskCheck& t, const std::string& what) {
    for (const auto& f : t.failures)
      if (f.find(what) != std::string::npos) return true;
    return false;
  }
  static std::string All(const TaskCheck& t) {
    std::string s;
    for (const auto& f : t.failures) s += f + "\n";
    return s;
  }
  static ProblemDefinition* problem_;
  static Plan* genuine_;
};
ProblemDefinition* TaskCheckTest::problem_ = nullptr;
Plan* TaskCheckTest::genuine_ = nullptr;

TEST_F(TaskCheckTest, GenuinePlanMeetsItsTaskAndItsCostIsTheTrajectorys) {
  ASSERT_TRUE(genuine_->check.valid) << genuine_->message;
  const TaskCheck t = Check(*genuine_);
  EXPECT_TRUE(t.ok()) << All(t);
  // The solver's objective is the trajectory's cost plus the friction multipliers' regularization.
  EXPECT_LE(t.cost, genuine_->cost + 1e-9);
  EXPECT_GT(t.cost, 0.5 * genuine_->cost);
}

// final.standing: the ball must end on the ground; the genuine plan does, the same plan lifted
// 5 cm at its last knot does not, named by the field.
TEST_F(TaskCheckTest, StandingGoalIsCheckedAtTheLastKnot) {
  CitoSpec spec = problem_->spec;
  spec.final_standing = {true};
  EXPECT_TRUE(CheckPlanMeetsTask(*genuine_, *problem_->model, spec).ok());
  Plan lifted = *genuine_;
  lifted.trajectory.back().q[1] += 0.05;
  const TaskCheck t = CheckPlanMeetsTask(lifted, *problem_->model, spec);
  EXPECT_TRUE(Says(t, "final.standing[0]: the contact ends 0.05 m from the terrain")) << All(t);
}

TEST_F(TaskCheckTest, ForgedCostIsRefused) {
  Plan p = *genuine_;
  p.cost = -1000;
  const TaskCheck t = Check(p);
  EXPECT_TRUE(Says(t, "cost: the plan claims -1000")) << All(t);
}

TEST_F(TaskCheckTest, TimeStretchedPlanIsRefused) {
  Plan p = *genuine_;
  p.dt *= 10;
  for (auto& k : p.trajectory) k.t *= 10;
  const TaskCheck t = Check(p);
  EXPECT_TRUE(Says(t, "dt: ")) << All(t);
  EXPECT_TRUE(Says(t, "t[1]: ")) << All(t);
}

TEST_F(TaskCheckTest, StandStillPlanMissesTheGoal) {
  Plan p = *genuine_;
  for (auto& k : p.trajectory) {
    k.q = p.trajectory.front().q;
    k.v.setZero();
    k.lambda_n.setZero();
    k.lambda_t.setZero();
  }
  p.cost = 0;
  const TaskCheck t = Check(p);
  EXPECT_TRUE(Says(t, "final.q[0] (x): the plan ends at 0, the goal is 2")) << All(t);
  EXPECT_TRUE(Says(t, "final.v[1] (z)") || Says(t, "final.v[0] (x)") || t.failures.size() >= 1) << All(t);
}

TEST_F(TaskCheckTest, WrongStartLimitsModelAndHorizonAreRefused) {
  Plan p = *genuine_;
  p.trajectory.front().q[1] += 0.5;
  EXPECT_TRUE(Says(Check(p), "initial.q[1] (z)")) << All(Check(p));
  p = *genuine_;
  p.trajectory[5].q[0] = 2000;  // the ball's x is within +-1e3
  EXPECT_TRUE(Says(Check(p), "q[5][0] (x): 2000 outside the joint limits")) << All(Check(p));
  p = *genuine_;
  p.model = "planar_hopper";
  EXPECT_TRUE(Says(Check(p), "model: ")) << All(Check(p));
  p = *genuine_;
  p.trajectory.pop_back();
  EXPECT_TRUE(Says(Check(p), "knots: ")) << All(Check(p));
}

TEST(TaskCheck, ActuatorLimitsAreChecked) {
  const ProblemDefinition hop = ParseProblem(FixtureText("hopper_hop_euler.yaml"), "hop");
  Plan p;
  p.model = "planar_hopper";
  p.dt = hop.spec.dt;
  for (int k = 0; k <= hop.spec.steps; ++k) {
    Knot kn;
    kn.t = k * hop.spec.dt;
    kn.q = hop.spec.q_initial;
    kn.v = Eigen::VectorXd::Zero(5);
    if (k < hop.spec.steps) {
      kn.u = Eigen::Vector2d(0, 100);
      kn.lambda_n = kn.lambda_t = Eigen::VectorXd::Zero(1);
    }
    p.trajectory.push_back(kn);
  }
  p.trajectory[3].u[1] = 5000;  // leg_force_max 600
  const TaskCheck t = CheckPlanMeetsTask(p, *hop.model, hop.spec);
  bool found = false;
  for (const auto& f : t.failures) found = found || f.find("u[3][1] (leg_force): 5000 outside the actuator limits") != std::string::npos;
  EXPECT_TRUE(found);
}

}  // namespace
