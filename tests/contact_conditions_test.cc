/// @file contact_conditions_test.cc
/// @brief What legged-robot users expect of contact (issue "Footfall physics", item 4):
/// `contact.slip: none` (a foot that carries an impulse does not slide, TOWR's stance) and
/// `contact.max_touchdown_speed`, checked on solved plans against the plan's own motion, and
/// their problem-file errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/terrain/contact_geometry.h"
#include "footfall/cito/transcription/cito_solver.h"

using namespace footfall::cito;

namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The short hop (tests/fixtures/hopper_short_hop.yaml: 0.5 m in 0.8 s, dt 0.02 s) with extra
// contact conditions, by semi-implicit Euler unless the variational integrator is asked for.
// (The Euler hop at dt 0.05 s solves as fast, but whether its plan tunnels between knots depends
// on the local optimum: with slip: none one optimum swept 7 mm under the ground.)
ProblemDefinition Hop(const std::string& contact, bool variational = false) {
  std::string text = ReadText(FOOTFALL_FIXTURES "/hopper_short_hop.yaml");
  if (!variational) {
    const std::string vi = "integrator: variational_midpoint";
    text.replace(text.find(vi), vi.size(), "integrator: semi_implicit_euler");
  }
  text += "contact: {" + contact + "}\n";
  return ParseProblem(text);
}

// Slip speed of contact 0 at the end of step k (where its impulse acts).
double SlipSpeed(const ContactModel& m, const Terrain& t, const Plan& p, int k) {
  const Knot& b = p.trajectory[k + 1];
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;
  m.ContactJacobian(b.q.data(), 0, J);
  return std::abs(EvaluateContact(m, t, b.q.data(), 0).tangent.dot(J * b.v));
}

}  // namespace

TEST(ContactConditions, NoSlipStopsTheFootWhileItCarriesAnImpulse) {
  const ProblemDefinition def = Hop("slip: none");
  ASSERT_TRUE(def.spec.no_slip);
  const Plan plan = SolveCito(def);
  ASSERT_EQ(plan.status, "solved") << plan.message;
  EXPECT_TRUE(plan.check.valid);
  int stance_steps = 0;
  for (int k = 0; k + 1 < static_cast<int>(plan.trajectory.size()); ++k) {
    if (plan.trajectory[k].lambda_n[0] < 1e-3) continue;
    ++stance_steps;
    EXPECT_LT(SlipSpeed(*def.model, def.spec.terrain, plan, k), 1e-4) << "step " << k;
  }
  EXPECT_GT(stance_steps, 5);
  // Without the option the same hop slides in stance somewhere (what the option is for).
  const ProblemDefinition free_def = Hop("slip: free");
  const Plan free_plan = SolveCito(free_def);
  ASSERT_EQ(free_plan.status, "solved");
  double fastest = 0.0;
  for (int k = 0; k + 1 < static_cast<int>(free_plan.trajectory.size()); ++k)
    if (free_plan.trajectory[k].lambda_n[0] >= 1e-3)
      fastest = std::max(fastest, SlipSpeed(*free_def.model, free_def.spec.terrain, free_plan, k));
  EXPECT_GT(fastest, 1e-2);
}

TEST(ContactConditions, TouchdownSpeedIsLimited) {
  const double v_max = 1.0;
  const ProblemDefinition def = Hop("slip: none, max_touchdown_speed: 1.0");
  const Plan plan = SolveCito(def);
  ASSERT_EQ(plan.status, "solved") << plan.message;
  EXPECT_TRUE(plan.check.valid);
  for (int k = 0; k + 1 < static_cast<int>(plan.trajectory.size()); ++k) {
    if (plan.trajectory[k].lambda_n[0] < 1e-3) continue;
    // The gap closed within the step that carries the impulse: at most h v_max.
    const double gap = EvaluateContact(*def.model, def.spec.terrain, plan.trajectory[k].q.data(), 0).phi;
    EXPECT_LE(gap, def.spec.dt * v_max + 1e-6) << "step " << k;
  }
}

// With the variational integrator an impulse needs the contact closed at q_k already (the knot
// where it acts), so the limit bounds the gap the step before closed: phi(q_{k-1}) <= h v_max.
// (It bounded phi(q_k), which is then 0: no limit at all.)
TEST(ContactConditions, TouchdownSpeedIsLimitedWithTheVariationalIntegrator) {
  const double v_max = 1.0;
  const ProblemDefinition def = Hop("slip: none, max_touchdown_speed: 1.0", true);
  ASSERT_EQ(def.spec.integrator, Integrator::kVariationalMidpoint);
  const Plan plan = SolveCito(def);
  ASSERT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message;
  EXPECT_TRUE(plan.check.valid);
  int impulses = 0;
  for (int k = 1; k + 1 < static_cast<int>(plan.trajectory.size()); ++k) {
    if (plan.trajectory[k].lambda_n[0] < 1e-3) continue;
    ++impulses;
    const double gap = EvaluateContact(*def.model, def.spec.terrain, plan.trajectory[k - 1].q.data(), 0).phi;
    EXPECT_LE(gap, def.spec.dt * v_max + 1e-6) << "step " << k;
  }
  EXPECT_GT(impulses, 0);
}

// final.standing: the hop ends with its foot on the ground (FinalStanding), and the independent
// task check agrees.
TEST(ContactConditions, StandingGoalEndsOnTheGround) {
  const ProblemDefinition def = Hop("slip: none", true);
  ASSERT_EQ(def.spec.final_standing, std::vector<bool>{true});
  const Plan plan = SolveCito(def);
  ASSERT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message;
  EXPECT_TRUE(plan.check.valid);
  const double phi = EvaluateContact(*def.model, def.spec.terrain, plan.trajectory.back().q.data(), 0).phi;
  EXPECT_NEAR(phi, 0.0, 1e-6);
  const TaskCheck task = CheckPlanMeetsTask(plan, *def.model, def.spec);
  EXPECT_TRUE(task.ok()) << (task.failures.empty() ? "" : task.failures.front());

  // Standing is an equilibrium (FinalEquilibrium): the last two steps do not move, so the last
  // step's impulse carries the weight, m g h on flat ground (the inputs are internal forces).
  const int N = def.spec.steps;
  const auto& tr = plan.trajectory;
  EXPECT_LT((tr[N - 1].q - tr[N - 2].q).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(tr[N - 1].lambda_n[0], def.model->total_mass() * 9.81 * def.spec.dt, 1e-3);

  // A plan that arrives at the same last knot at the apex of a small hop (moving up one step
  // before) touches the ground at zero velocity without standing: the task check refuses it.
  Plan apex = plan;
  apex.trajectory[N - 2].q[1] -= 0.01;
  const TaskCheck apex_task = CheckPlanMeetsTask(apex, *def.model, def.spec);
  ASSERT_FALSE(apex_task.ok());
  EXPECT_NE(apex_task.failures.front().find("final.v[1] (z): the plan must end still for 5 steps (final.standing, final.hold), but the step ending at knot 39 moves at 0.5"),
            std::string::npos)
      << apex_task.failures.front();
}

TEST(ContactConditions, ProblemFileErrorsNameTheField) {
  auto error_of = [](const std::string& contact) {
    try {
      Hop(contact);
    } catch (const ProblemError& e) {
      return e.field() + ": " + e.message();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of("slip: sometimes"), "contact.slip: expected free or none, got 'sometimes'");
  EXPECT_NE(error_of("max_touchdown_speed: -1").find("contact.max_touchdown_speed: must be in (0, 100] m/s"),
            std::string::npos);
  EXPECT_NE(error_of("slide: none").find("contact.slide: unknown field"), std::string::npos);
}
