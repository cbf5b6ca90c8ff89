/// @file variational_test.cc
/// @brief The midpoint variational integrator (DiscreteEulerLagrange, 59.5): known answers
/// (exercise 59.5a, free fall; a ball at rest), what semi-implicit Euler makes of the same
/// motion, and a thrown ball whose plan MuJoCo executes (footfall-verify's referee).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "footfall/cito/models/bouncing_ball.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_blocks.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/referee/referee.h"
#include "process.h"  // ReadText

using namespace footfall::cito;

namespace {

constexpr double kG = 9.81;

struct BallState {
  double x, z, vx, vz;
};

// The residuals of both equations of one step (start: lambda, end: none).
std::vector<double> Residuals(const BouncingBall& ball, const Terrain& terrain, double h, const BallState& a,
                              const BallState& b, double lambda_n, double lambda_t) {
  const Eigen::MatrixXd B = ball.InputMatrix();
  std::vector<double> out;
  double y[2];
  const double start[] = {a.x, a.z, a.vx, a.vz, b.x, b.z, lambda_n, lambda_t};
  DiscreteEulerLagrange{&ball, &terrain, B, h, false}(start, y);
  out.insert(out.end(), y, y + 2);
  const double end[] = {a.x, a.z, b.x, b.z, b.vx, b.vz};
  DiscreteEulerLagrange{&ball, &terrain, B, h, true}(end, y);
  out.insert(out.end(), y, y + 2);
  return out;
}

double Largest(const std::vector<double>& v) {
  double m = 0.0;
  for (double e : v) m = std::max(m, std::abs(e));
  return m;
}

}  // namespace

// Exercise 59.5a: for L = 1/2 m v^2 - m g z the midpoint discrete Euler-Lagrange equations hold
// exactly on the continuous free fall, knot velocities being the true velocities; semi-implicit
// Euler's position update misses it by g h^2 / 2 per step.
TEST(VariationalIntegrator, FreeFallIsExact) {
  const BouncingBall ball(BouncingBall::Parameters{});
  const Terrain flat;
  const double h = 0.05, x0 = 0.0, z0 = 3.0, vx0 = 1.5, vz0 = 2.0;
  auto at = [&](double t) { return BallState{x0 + vx0 * t, z0 + vz0 * t - 0.5 * kG * t * t, vx0, vz0 - kG * t}; };
  for (int k = 0; k < 10; ++k) {
    const BallState a = at(k * h), b = at((k + 1) * h);
    EXPECT_LT(Largest(Residuals(ball, flat, h, a, b, 0.0, 0.0)), 1e-12) << "step " << k;
    // Semi-implicit Euler's position level q_{k+1} - q_k - h v_{k+1} on the same motion:
    EXPECT_NEAR(b.z - a.z - h * b.vz, 0.5 * kG * h * h, 1e-12);
  }
}

// At rest on the ground each step's impulse is m g h and the knot velocity (before it) is
// -g h / 2: the discrete momentum gravity adds over half a step on each side of the knot.
TEST(VariationalIntegrator, BallAtRestCarriesItsWeightAsImpulses) {
  const BouncingBall ball(BouncingBall::Parameters{});  // m = 1, r = 0.1
  const Terrain flat;
  const double h = 0.04;
  const BallState rest{0.7, 0.1, 0.0, -0.5 * kG * h};
  EXPECT_LT(Largest(Residuals(ball, flat, h, rest, rest, kG * h, 0.0)), 1e-12);
  // With any other impulse the ball does not stay.
  EXPECT_GT(Largest(Residuals(ball, flat, h, rest, rest, 0.9 * kG * h, 0.0)), 0.01);
}

// The thrown ball with the variational integrator: solved, valid under the independent check,
// and executed by MuJoCo within the referee's bounds (with semi-implicit Euler it ends 8 cm
// short: BENCHMARKS.md, "Physics").
TEST(VariationalIntegrator, ThrownBallPlanPassesTheReferee) {
  const ProblemDefinition problem = LoadProblemFile(FOOTFALL_EXAMPLES "/ball_throw.yaml");
  ASSERT_EQ(problem.spec.integrator, Integrator::kVariationalMidpoint);
  const Plan plan = SolveCito(problem);
  ASSERT_EQ(plan.status, "solved") << plan.message;
  EXPECT_TRUE(plan.check.valid);
  EXPECT_EQ(plan.integrator, "variational_midpoint");
  footfall::referee::RefereePlan judged;
  judged.plan = plan;
  const footfall::referee::RefereeReport report = footfall::referee::RunReferee(problem, judged);
  EXPECT_TRUE(report.pass) << footfall::referee::ReportSummary(report);
  EXPECT_LT(report.max_defect_position, 0.01);
  EXPECT_LT(report.max_base_error, 0.05);
  // The touchdown knot may register on either side of it in MuJoCo (contact at t_{k+1} exactly).
  EXPECT_LE(report.contact_mismatches, 1);

  // The same throw with semi-implicit Euler fails the referee: it is not the referee that passes
  // everything.
  ProblemDefinition euler = problem;
  euler.spec.integrator = Integrator::kSemiImplicitEuler;
  footfall::referee::RefereePlan euler_plan;
  euler_plan.plan = SolveCito(euler);
  ASSERT_EQ(euler_plan.plan.status, "solved");
  EXPECT_FALSE(footfall::referee::RunReferee(euler, euler_plan).pass);
}

// plan.json's energy report (per flight phase: change of T + V minus the inputs' work): the
// variational integrator keeps it, semi-implicit Euler loses a joule on the throw and tens of
// joules in the hopper's flight onto the platform (BENCHMARKS.md, "Physics").
TEST(VariationalIntegrator, FlightEnergyErrorIsBounded) {
  ProblemDefinition ball = LoadProblemFile(FOOTFALL_EXAMPLES "/ball_throw.yaml");
  const Plan vi = SolveCito(ball);
  ASSERT_EQ(vi.flight_energy.size(), 1u);
  EXPECT_LT(std::abs(vi.flight_energy[0].error), 1e-3);
  EXPECT_GT(vi.flight_energy[0].t_end, 0.4);  // the throw's flight, not a single step
  ball.spec.integrator = Integrator::kSemiImplicitEuler;
  const Plan euler = SolveCito(ball);
  ASSERT_FALSE(euler.flight_energy.empty());
  EXPECT_GT(std::abs(euler.flight_energy[0].error), 0.5);

  // The hopper's step onto a box (the variational integrator at dt 0.02 s). Semi-implicit Euler at
  // dt 0.05 s lost 6-51 J per flight onto the 0.5 m platform; the midpoint rule there was off by
  // about a joule (1.16 J on the one-step flight of one local optimum).
  const Plan hop = SolveCito(LoadProblemFile(FOOTFALL_FIXTURES "/hopper_step.yaml"));
  ASSERT_TRUE(hop.check.valid) << hop.status << ": " << hop.message;
  ASSERT_FALSE(hop.flight_energy.empty());
  for (const FlightEnergy& f : hop.flight_energy) EXPECT_LT(std::abs(f.error), 2.0) << f.t_start << "-" << f.t_end;
}

// A stepping stone with no ground around it (terrain.ground: false): the thrown ball can only
// come to rest on the stone. Whenever it is in contact its point is on the stone, and MuJoCo,
// whose twin then has no ground plane, executes the plan. With alm: relax from the cold start
// ends infeasible here (and with a 2 m stone), fb stops at once (ipopt status -10); with the
// ground (or a stone under the whole throw) relax solves it as ball_throw.yaml.
TEST(VariationalIntegrator, ThrownBallComesToRestOnASteppingStone) {
  std::string text = footfall::testing_support::ReadText(FOOTFALL_EXAMPLES "/ball_throw.yaml");
  text += "terrain: {ground: false, boxes: [{x_min: 1.7, x_max: 2.3, height: 0.0}]}\n";
  text.replace(text.find("  v: [0.0, 0.0]\n"), 15, "  v: [0.0, 0.0]\n  standing: [true]\n");
  const ProblemDefinition problem = ParseProblem(text);
  ASSERT_FALSE(problem.spec.terrain.has_ground());
  ProblemDefinition alm = problem;
  alm.settings.strategy = ComplementarityMethod::kAugmentedLagrangian;
  const Plan plan = SolveCito(alm);
  ASSERT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message;
  EXPECT_TRUE(plan.check.valid);
  const double touching = 1e-3 * problem.model->total_mass() * 9.81 * problem.spec.dt;
  int contacts = 0;
  for (size_t k = 0; k + 1 < plan.trajectory.size(); ++k) {
    if (plan.trajectory[k].lambda_n[0] <= touching) continue;
    ++contacts;
    const double x = plan.trajectory[k + 1].q[0];
    EXPECT_GE(x, 1.7) << "knot " << k + 1;
    EXPECT_LE(x, 2.3) << "knot " << k + 1;
  }
  EXPECT_GT(contacts, 0);
  footfall::referee::RefereePlan judged;
  judged.plan = plan;
  const footfall::referee::RefereeReport report = footfall::referee::RunReferee(problem, judged);
  EXPECT_TRUE(report.pass) << footfall::referee::ReportSummary(report);
}

// With inputs linear between knots the plan says so, the independent check closes on the
// same equations, and the referee replays the inputs linearly.
TEST(VariationalIntegrator, LinearInputsAreWrittenAndChecked) {
  ProblemDefinition hop = LoadProblemFile(FOOTFALL_FIXTURES "/hopper_short_hop.yaml");  // the plumbing, quickly
  hop.spec.linear_inputs = true;
  const Plan plan = SolveCito(hop);
  // The plumbing is under test, not the optimum: Ipopt's acceptable level will do, if valid.
  ASSERT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message;
  EXPECT_TRUE(plan.check.valid);
  EXPECT_EQ(plan.input_interpolation, "linear");
  const footfall::referee::RefereePlan judged = footfall::referee::RefereePlanFromJson(PlanToJson(plan));
  EXPECT_EQ(judged.interpolation, footfall::referee::InputInterpolation::kLinear);
  // Read as held inputs, the same plan no longer closes its dynamics.
  Plan held = plan;
  ProblemDefinition held_problem = hop;
  held_problem.spec.linear_inputs = false;
  EXPECT_FALSE(CheckPlan(held, *hop.model, held_problem.spec).valid);
}

// slip: none with the variational integrator: a foot that pushes stays where it is, by the
// contact points themselves (SlipDisplacement). Its knot velocity precedes the knot's impulse,
// and the slip taken from it (J v) let the stance foot slide 5-9 cm/s.
TEST(VariationalIntegrator, NoSlipFootStaysPutWhileItPushes) {
  ProblemDefinition hop = LoadProblemFile(FOOTFALL_EXAMPLES "/hopper_hop_towr.yaml");
  hop.spec.steps = 40;
  hop.spec.dt = 0.05;
  // The example's swing clearance is not what this tests: with it the coarse plan tunnels 1.1 mm
  // between knots (not valid), and it takes 2115 iterations.
  hop.spec.swing_clearance = 0.0;
  const Plan plan = SolveCito(hop);
  ASSERT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message;
  ASSERT_TRUE(plan.check.valid);
  const double pushing_impulse = 1e-2 * hop.model->total_mass() * 9.81 * hop.spec.dt;
  int pushing = 0;
  for (int k = 0; k < hop.spec.steps; ++k) {
    if (plan.trajectory[k].lambda_n[0] < pushing_impulse) continue;
    ++pushing;
    double a[2], b[2];
    hop.model->ContactPoint(plan.trajectory[k].q.data(), 0, a);
    hop.model->ContactPoint(plan.trajectory[k + 1].q.data(), 0, b);
    EXPECT_LT(std::abs(b[0] - a[0]), 1e-5) << "step " << k << " slides";
    EXPECT_LT(std::abs(SlipVelocity(plan, *hop.model, hop.spec.terrain, k, 0)), 1e-4) << "step " << k;
  }
  EXPECT_GT(pushing, 10);
}

// Problem files name the integrator; a wrong one is an error naming the field.
TEST(VariationalIntegrator, ProblemFileNamesTheIntegrator) {
  const std::string head =
      "model: bouncing_ball\ninitial: {q: [0, 1], v: [0, 0]}\nfinal: {q: [1, null], v: [0, 0]}\n";
  try {
    ParseProblem(head + "horizon: {steps: 10, dt: 0.05, integrator: rk4}\n");
    ADD_FAILURE() << "accepted";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "horizon.integrator");
    EXPECT_NE(e.message().find("semi_implicit_euler or variational_midpoint"), std::string::npos);
  }
  EXPECT_EQ(ParseProblem(head + "horizon: {steps: 10, dt: 0.05}\n").spec.integrator, Integrator::kSemiImplicitEuler);
  try {
    ParseProblem(head + "horizon: {steps: 10, dt: 0.05, inputs: linear}\n");
    ADD_FAILURE() << "linear inputs accepted with semi-implicit Euler";
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.field(), "horizon.inputs");
  }
  EXPECT_TRUE(ParseProblem(head + "horizon: {steps: 10, dt: 0.05, integrator: variational_midpoint, inputs: linear}\n")
                  .spec.linear_inputs);
}

// The independent check follows a variational step as the motion it stands for: from q_k at the
// velocity after the knot's impulse, under a constant acceleration, to q_{k+1}. A ball on the
// ground moving down at 1 m/s with no impulse, whose next knot is where it is: the knots and the
// straight line between them stay on the ground, the motion dips h/4 = 1 cm into it (s = 1/2).
// With the impulse that stops it, m * 1 m/s, nothing dips.
TEST(VariationalIntegrator, SweptCheckFollowsThePostImpulsePath) {
  const BouncingBall ball(BouncingBall::Parameters{});
  const double r = ball.contact_radius(0), m = ball.total_mass(), h = 0.04;
  CitoSpec spec;
  spec.steps = 1;
  spec.dt = h;
  spec.integrator = Integrator::kVariationalMidpoint;
  spec.q_initial = Eigen::Vector2d(0.0, r);
  spec.v_initial = spec.q_final = spec.v_final = Eigen::Vector2d::Constant(NAN);
  Plan plan;
  plan.model = ball.name();
  plan.dt = h;
  plan.integrator = ToString(Integrator::kVariationalMidpoint);
  plan.trajectory.resize(2);
  for (Knot& k : plan.trajectory) {
    k.q = Eigen::Vector2d(0.0, r);
    k.v = Eigen::Vector2d(0.0, -1.0);
    k.u = Eigen::VectorXd(0);
    k.lambda_n = k.lambda_t = Eigen::VectorXd::Zero(1);
  }
  plan.trajectory[1].t = h;
  EXPECT_NEAR(CheckPlan(plan, ball, spec).swept_penetration, h / 4, 1e-4) << "no impulse: it dips";
  plan.trajectory[0].lambda_n[0] = m * 1.0;
  const Eigen::VectorXd w = VelocityAfterImpulse(plan.trajectory[0], plan.trajectory[1].q, ball, spec.terrain);
  EXPECT_NEAR(w[1], 0.0, 1e-12);
  EXPECT_LT(CheckPlan(plan, ball, spec).swept_penetration, 1e-12) << "the impulse stops it";
}
