// The quadruped in the pipeline's formats (issue 14): its problem file (every bad field named),
// its plan in plan.json's layout (round trip, recomputed fields), the task check a receiver runs
// on a plan it did not solve, and warm starts.
#include <gtest/gtest.h>

#include <string>

#include "footfall/cito/plan/quadruped_plan.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"
#include "test_files.h"

using namespace footfall::cito;
using footfall::testing_support::ExampleText;
using Eigen::Vector3d;

namespace {

/// A short task: 0.2 m forward in 0.8 s.
const char* kShort = R"(model: quadruped
horizon: {steps: 16, dt: 0.05}
initial: {base: [0.0, 0.0, 0.45]}
final: {base: [0.2, 0.0, 0.45]}
solver: {strategy: alm}
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The field a rejected problem text names ("" and a test failure if it parses).
std::string RejectedField(const std::string& text) {
  try {
    ParseProblem(text, "problem");
  } catch (const ProblemError& e) {
    return e.field();
  }
  ADD_FAILURE() << "parsed:\n" << text;
  return "";
}

/// The short task solved once for every test that needs a plan.
const Plan& ShortPlan() {
  static const Plan plan = SolveCito(ParseProblem(kShort));
  return plan;
}

}  // namespace

TEST(QuadrupedProblemFile, TheExampleIsTowrsFlatTaskWithTheDefaultRobot) {
  const ProblemDefinition p = ParseProblem(ExampleText("quadruped_trot.yaml"), "quadruped_trot.yaml");
  ASSERT_NE(p.quadruped, nullptr);
  EXPECT_EQ(p.model, nullptr);
  EXPECT_EQ(p.model_name(), "quadruped");
  const QuadrupedSpec& s = *p.quadruped;
  const QuadrupedSpec defaults;
  EXPECT_EQ(s.steps, 48);
  EXPECT_DOUBLE_EQ(s.dt, 0.05);
  EXPECT_EQ(p.spec.steps, 48);  // what the pipeline reads of any problem
  EXPECT_DOUBLE_EQ(p.spec.dt, 0.05);
  EXPECT_EQ(s.robot.mass, defaults.robot.mass);
  EXPECT_TRUE(s.robot.inertia.isApprox(defaults.robot.inertia, 1e-12));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.robot.nominal_feet[i], defaults.robot.nominal_feet[i]);
  EXPECT_EQ(s.base_final, Vector3d(1.0, 0.0, 0.45));
  EXPECT_EQ(p.settings.strategy, ComplementarityMethod::kAugmentedLagrangian);
  EXPECT_TRUE(s.terrain.has_ground());
  EXPECT_TRUE(s.terrain.boxes().empty());
}

TEST(QuadrupedProblemFile, TerrainBoxesFootholdsAndWeights) {
  const ProblemDefinition p = ParseProblem(std::string(kShort) + R"(terrain:
  edge_radius: 0.02
  boxes: [{x_min: 0.5, x_max: 1.0, y_min: -1, y_max: 1, height: 0.2}]
costs: {force: 0.5, angular_velocity: 2}
contact: {max_foot_speed: 2.5}
)");
  const QuadrupedSpec& s = *p.quadruped;
  ASSERT_EQ(s.terrain.boxes().size(), 1u);
  EXPECT_DOUBLE_EQ(s.terrain.boxes()[0].height, 0.2);
  EXPECT_DOUBLE_EQ(s.terrain.edge_radius(), 0.02);
  EXPECT_DOUBLE_EQ(s.weights.force, 0.5);
  EXPECT_DOUBLE_EQ(s.weights.angular_velocity, 2.0);
  EXPECT_DOUBLE_EQ(s.max_foot_speed, 2.5);
  const auto feet = InitialFootholds(s);
  EXPECT_NEAR(feet[0].x(), 0.34, 1e-12);
  EXPECT_NEAR(feet[0].z(), 0.0, 1e-12);
}

TEST(QuadrupedProblemFile, EveryBadFieldIsNamed) {
  const std::string t = kShort;
  EXPECT_EQ(RejectedField(Replace(t, "steps: 16", "steps: 2")), "horizon.steps");
  EXPECT_EQ(RejectedField(Replace(t, "steps: 16", "steps: 100000")), "horizon.steps");
  EXPECT_EQ(RejectedField(Replace(t, "dt: 0.05", "dt: .nan")), "horizon.dt");
  EXPECT_EQ(RejectedField(Replace(t, "base: [0.0, 0.0, 0.45]}", "base: [0.0, 0.45]}")), "initial.base");
  EXPECT_EQ(RejectedField(Replace(t, "base: [0.2, 0.0, 0.45]", "base: [null, 0.0, 0.45]")), "final.base");
  EXPECT_EQ(RejectedField(Replace(t, "final: {base:", "final: {rotation: [0, 0, 9], base:")), "final.rotation");
  EXPECT_EQ(RejectedField(t + "parameters: {inertia: [1, 1, 1, 2, 0, 0]}\n"), "parameters.inertia");
  EXPECT_EQ(RejectedField(t + "parameters: {nominal_feet: [[0.3, 0.2, -0.4]]}\n"), "parameters.nominal_feet");
  EXPECT_EQ(RejectedField(t + "parameters: {mass: -3}\n"), "parameters.mass");
  EXPECT_EQ(RejectedField(t + "parameters: {foot_mass: 8}\n"), "parameters.foot_mass");
  EXPECT_EQ(RejectedField(t + "parameters: {max_deviation: [0.1, 0, 0.1]}\n"), "parameters.max_deviation");
  EXPECT_EQ(RejectedField(t + "parameters: {legs: 6}\n"), "parameters.legs");
  EXPECT_EQ(RejectedField(t + "terrain: {boxes: [{x_min: 1, x_max: 1.01, y_min: 0, y_max: 1, height: 0.1}]}\n"),
            "terrain.boxes[0].x_max");
  EXPECT_EQ(RejectedField(t + "terrain: {boxes: [{x_min: 1, x_max: 2, y_min: 0, y_max: 1}]}\n"),
            "terrain.boxes[0].height");
  EXPECT_EQ(RejectedField(t + "terrain: {ground: false}\n"), "terrain.ground");
  EXPECT_EQ(RejectedField(t + "friction: {mu: 0}\n"), "friction.mu");
  EXPECT_EQ(RejectedField(t + "costs: {force: -1}\n"), "costs.force");
  EXPECT_EQ(RejectedField(t + "contact: {max_foot_speed: 0}\n"), "contact.max_foot_speed");
  EXPECT_EQ(RejectedField(t + "contact: {slip: free}\n"), "contact.slip");
  EXPECT_EQ(RejectedField(t + "contact: {chord_points: 12}\n"), "contact.chord_points");
  EXPECT_EQ(RejectedField(t + "contact: {foothold_margin: -0.1}\n"), "contact.foothold_margin");
  EXPECT_EQ(ParseProblem(t + "contact: {chord_points: 3, foothold_margin: 0.03}\n").quadruped->chord_points, 3);
  EXPECT_EQ(RejectedField(Replace(t, "{strategy: alm}", "{strategy: alm, backend: nlopt}")), "solver.backend");
  EXPECT_EQ(RejectedField(Replace(t, "{strategy: alm}", "{strategy: newton}")), "solver.strategy");
  // The start must stand: a foothold in the air, one outside its kinematic box, and stepping
  // stones with no stone under a nominal foothold.
  EXPECT_EQ(RejectedField(Replace(t, "initial: {base: [0.0, 0.0, 0.45]}",
                                  "initial: {base: [0.0, 0.0, 0.45], feet: [[0.34, 0.19, 0], [0.34, -0.19, 0], "
                                  "[-0.34, 0.19, 0.1], [-0.34, -0.19, 0]]}")),
            "initial.feet[2]");
  EXPECT_EQ(RejectedField(Replace(t, "initial: {base: [0.0, 0.0, 0.45]}",
                                  "initial: {base: [0.0, 0.0, 0.45], feet: [[0.6, 0.19, 0], [0.34, -0.19, 0], "
                                  "[-0.34, 0.19, 0], [-0.34, -0.19, 0]]}")),
            "initial.feet[0]");
  EXPECT_EQ(RejectedField(t + "terrain: {ground: false, boxes: [{x_min: 0.2, x_max: 0.6, y_min: -1, y_max: 1, "
                              "height: 0}]}\n"),
            "initial.base");
}

TEST(QuadrupedProblemFile, ContactPhasesGiveTheScheduleOrNameTheFoot) {
  const ProblemDefinition p = ParseProblem(ExampleText("quadruped_trot_phases.yaml"), "quadruped_trot_phases.yaml");
  const auto& schedule = p.quadruped->contact_schedule;
  ASSERT_EQ(schedule.size(), 4u);
  EXPECT_EQ(p.spec.contact_schedule, schedule);  // what the gateway reads of any problem's gait
  // The diagonal pairs move together and never both at once.
  EXPECT_EQ(schedule[0], schedule[3]);
  EXPECT_EQ(schedule[1], schedule[2]);
  for (int k = 0; k < 48; ++k) EXPECT_TRUE(schedule[0][k] || schedule[1][k]) << k;
  EXPECT_FALSE(schedule[0][8]);  // LF swings over [0.4, 0.6)
  EXPECT_TRUE(schedule[1][8]);
  const std::string t = kShort;
  EXPECT_EQ(RejectedField(t + "contact: {phases: [[0.8], [0.8], [0.8]]}\n"), "contact.phases");
  EXPECT_EQ(RejectedField(t + "contact: {phases: [[0.8], [0.8], [0.8], [0.3, 0.2, 0.2]]}\n"), "contact.phases[3]");
  EXPECT_EQ(RejectedField(t + "contact: {phases: [[0.6, 0.2], [0.6, 0.2], [0.6, 0.2], [0.6, 0.2]]}\n"),
            "contact.phases");  // every foot in the air at the end
}

TEST(QuadrupedPlanJson, RoundTripKeepsTheKnotsAndRecomputesTheContactFields) {
  const Plan& plan = ShortPlan();
  ASSERT_TRUE(plan.check.valid) << plan.status << ": " << plan.message;
  EXPECT_EQ(plan.model, "quadruped");
  EXPECT_EQ(plan.integrator, "newton_euler_trapezoidal");
  ASSERT_EQ(plan.trajectory.size(), 17u);
  EXPECT_EQ(plan.trajectory[0].q.size(), 18);
  EXPECT_EQ(plan.trajectory[0].v.size(), 6);
  EXPECT_EQ(plan.trajectory[0].contact_impulse.size(), 4u);
  EXPECT_EQ(plan.trajectory[0].contact_impulse[0].size(), 3);
  EXPECT_TRUE(plan.trajectory.back().contact_impulse.empty());
  Plan read = PlanFromJson(PlanToJson(plan));
  const auto a = QuadrupedKnotsOf(plan), b = QuadrupedKnotsOf(read);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].r, b[k].r);
    EXPECT_EQ(a[k].theta, b[k].theta);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(a[k].feet[i], b[k].feet[i]);
      EXPECT_EQ(a[k].impulse[i], b[k].impulse[i]);
    }
  }
  // A receiver recomputes lambda_n, lambda_t, phi and the contact vectors from the impulses.
  const ProblemDefinition p = ParseProblem(kShort);
  for (auto& kn : read.trajectory) {
    kn.lambda_n.setConstant(99.0);
    kn.phi.setConstant(-1.0);
  }
  RecomputeQuadrupedFields(*p.quadruped, read);
  for (size_t k = 0; k < read.trajectory.size(); ++k) {
    EXPECT_LT((read.trajectory[k].lambda_n - plan.trajectory[k].lambda_n).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_LT((read.trajectory[k].phi - plan.trajectory[k].phi).cwiseAbs().maxCoeff(), 1e-12) << k;
  }
  // From rest to rest the feet carry the weight over the horizon: sum of lambda_n = n . F (n up
  // on flat ground) = m g T.
  double carried = 0.0;
  for (const auto& kn : plan.trajectory) carried += kn.lambda_n.sum();
  EXPECT_NEAR(carried, 29.5 * 9.81 * 0.05 * 16, 1e-6);
}

TEST(QuadrupedPlanJson, PlansThatDoNotFitNameTheKnotAndField) {
  Plan p = ShortPlan();
  p.trajectory[3].q.conservativeResize(17);
  EXPECT_THROW(QuadrupedKnotsOf(p), std::invalid_argument);
  try {
    QuadrupedKnotsOf(p);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("knot 3: q has 17 entries"), std::string::npos) << e.what();
  }
  p = ShortPlan();
  p.trajectory[5].contact_impulse.pop_back();
  try {
    QuadrupedKnotsOf(p);
    ADD_FAILURE() << "accepted 3 impulses";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("knot 5: contact_impulse needs 4 vectors"), std::string::npos) << e.what();
  }
  const ProblemDefinition problem = ParseProblem(kShort);
  p = ShortPlan();
  p.trajectory[2].v[1] = NAN;
  try {
    CheckWarmStart(p, problem, "warm_start_json");
    ADD_FAILURE() << "accepted a NaN";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "warm_start_json");
    EXPECT_NE(e.message().find("knot 2"), std::string::npos) << e.what();
  }
}

TEST(QuadrupedTaskCheck, TheSolvedPlanMeetsItsTaskAndForgeriesDoNot) {
  const ProblemDefinition problem = ParseProblem(kShort);
  const Plan& plan = ShortPlan();
  EXPECT_TRUE(CheckTaskOf(problem, plan).ok()) << CheckTaskOf(problem, plan).failures.front();
  EXPECT_TRUE(CheckPlanOf(problem, plan).valid);
  // The recomputed cost is the solver's less the contact multipliers' small regularization.
  const TaskCheck task = CheckTaskOf(problem, plan);
  EXPECT_LE(task.cost, plan.cost + 1e-9);
  EXPECT_GT(task.cost, 0.9 * plan.cost);

  auto first_failure = [&](const Plan& forged) {
    const TaskCheck t = CheckTaskOf(problem, forged);
    return t.failures.empty() ? std::string() : t.failures.front();
  };
  Plan forged = plan;
  for (auto& kn : forged.trajectory) kn.q[0] += 0.3;  // the whole plan moved 0.3 m ahead
  EXPECT_EQ(first_failure(forged).rfind("initial.base[0] (x)", 0), 0u) << first_failure(forged);
  forged = plan;
  forged.cost = 0.5 * plan.cost;
  EXPECT_EQ(first_failure(forged).rfind("cost:", 0), 0u) << first_failure(forged);
  forged = plan;
  forged.model = "planar_hopper";
  EXPECT_EQ(first_failure(forged).rfind("model:", 0), 0u) << first_failure(forged);
  forged = plan;
  forged.trajectory.pop_back();
  EXPECT_EQ(first_failure(forged).rfind("knots:", 0), 0u) << first_failure(forged);
  // Fields a sender derived itself are not kept: the receiver recomputes them from the impulses
  // and says it did, so that it publishes its own serialization.
  forged = plan;
  forged.trajectory[3].lambda_n[1] = 1e3;
  forged.trajectory[7].contact_normal[2] = Eigen::Vector3d(1, 0, 0);
  EXPECT_TRUE(RecomputeDerivedFields(problem, forged));
  EXPECT_EQ(forged.trajectory[3].lambda_n, plan.trajectory[3].lambda_n);
  EXPECT_EQ(forged.trajectory[7].contact_normal[2], plan.trajectory[7].contact_normal[2]);
  EXPECT_FALSE(RecomputeDerivedFields(problem, forged));
  // An impulse no physics explains is caught by the check, not the task.
  forged = plan;
  forged.trajectory[4].contact_impulse[0].z() += 5.0;
  EXPECT_FALSE(CheckPlanOf(problem, forged).valid);
  EXPECT_GT(CheckPlanOf(problem, forged).dynamics_residual, 1.0);
}

TEST(QuadrupedWarmStart, FromItsOwnPlanItConvergesInFewerIterations) {
  const ProblemDefinition problem = ParseProblem(kShort);
  const Plan& cold = ShortPlan();
  ASSERT_TRUE(cold.check.valid);
  CitoSolveOptions options;
  options.warm_start = &cold;
  const Plan warm = SolveCito(problem, options);
  ASSERT_TRUE(warm.check.valid) << warm.status << ": " << warm.message;
  EXPECT_LT(warm.iterations, cold.iterations);
  // Never worse than where it started (it may go on to a better local minimum).
  EXPECT_LE(warm.cost, cold.cost * (1 + 1e-6));
}
