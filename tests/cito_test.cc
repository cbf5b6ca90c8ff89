// Real Ipopt solves of the shipped examples with every complementarity
// strategy and friction model; the plans are judged by the independent check
// (validation.h) and by physical facts of each task.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <thread>
#include <utility>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/transcription/cito_solver.h"

using namespace footfall::cito;

namespace {

struct Case {
  std::string example;
  ComplementarityMethod strategy;
  FrictionModel friction;
};

std::string Name(const Case& c) {
  const std::string e = std::filesystem::path(c.example).stem().string();
  return e + "_" + ToString(c.strategy) + (c.friction == FrictionModel::kCone ? "_cone" : "_pyramid");
}

Plan SolveExample(const Case& c, ProblemDefinition& def) {
  def = LoadProblemFile(c.example);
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
// The hopper tasks of the tests (tests/fixtures): a 0.5 m hop and a step onto a 0.2 m box, with
// the variational integrator at dt 0.02 s. (The semi-implicit Euler platform at dt 0.05 s solves
// in a fraction of a second, but its plans cut the platform's corner between knots: not valid.)
class HopperTest : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BallTest, ThrowLandsAndStopsWithCoulombFriction) {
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
  // Coulomb friction with maximum dissipation (59.2.4): while it slides, friction is on the
  // cone and opposes the slip; while it sticks, inside the cone.
  int sliding = 0;
  for (size_t k = 0; k + 1 < plan.trajectory.size(); ++k) {
    if (!contact[k]) continue;
    const double vt = SlipVelocity(plan, *def.model, def.spec.terrain, static_cast<int>(k), 0);
    const double ln = plan.trajectory[k].lambda_n[0], lt = plan.trajectory[k].lambda_t[0];
    if (vt > 1e-2) {
      ++sliding;
      // within the smoothing: FB leaves a b = sigma^2/2 on every pair
      EXPECT_NEAR(lt, -def.spec.mu * ln, 1e-4 * ln + 1e-6) << "step " << k;
    } else {
      EXPECT_LE(std::abs(lt), def.spec.mu * ln * (1 + 1e-4) + 1e-6) << "step " << k;
    }
  }
  // With the variational integrator the touchdown falls on a knot; alm finds the optimum that
  // lands early and slides to x = 2 m (cost 12.19), relax and fb one that lands at x = 2 m and
  // sticks at once (cost 23.4 and 27.1; BENCHMARKS.md, "Physics, fourth session").
  if (GetParam().strategy == ComplementarityMethod::kAugmentedLagrangian) {
    EXPECT_GT(sliding, 0);
  }
}

// Not in the matrix: Fischer–Burmeister with the polyhedral (pyramid) cone.
// FB holds a b = sigma^2/2 > 0 on every pair, but in flight the pyramid's cone
// slack mu lambda_n - beta+ - beta- is identically zero unless a hover force
// appears. Since the cold start moved 0.5 inside the bounds it ends "solved" on
// this ball (cost 12.8055 vs 12.7908), but with max |a b| = 9.999998e-7: at the
// 1e-6 tolerance by construction, so a test of it would pass or fail on rounding.
// (Before: cost 28.2, restoration failed at sigma = 1e-3.) See docs/strategies.md.
INSTANTIATE_TEST_SUITE_P(
    AllStrategies, BallTest,
    ::testing::Values(Case{FOOTFALL_EXAMPLES "/ball_throw.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kCone},
                      Case{FOOTFALL_EXAMPLES "/ball_throw.yaml", ComplementarityMethod::kFischerBurmeister, FrictionModel::kCone},
                      Case{FOOTFALL_EXAMPLES "/ball_throw.yaml", ComplementarityMethod::kAugmentedLagrangian, FrictionModel::kCone},
                      Case{FOOTFALL_EXAMPLES "/ball_throw.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kPyramid},
                      Case{FOOTFALL_EXAMPLES "/ball_throw.yaml", ComplementarityMethod::kAugmentedLagrangian, FrictionModel::kPyramid}),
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
  // (Ipopt's own convergence on the final NLP, which the sparsity pattern of the terrain edge
  // entries once broke, has its own test: SparsityPattern.HoldsTerrainEdgeDerivatives. The
  // step's relax plan ends "acceptable": its endgame NLP has 12 biactive pairs.)
  const auto& last = plan.trajectory.back();
  double foot[2];
  def.model->ContactPoint(last.q.data(), 0, foot);
  EXPECT_NEAR(last.phi[0], 0.0, 1e-4);
  if (!def.spec.terrain.boxes().empty()) {  // the step: on the box, away from its edge
    EXPECT_GE(foot[0], def.spec.final_contact_x[0].first - 1e-6);
    EXPECT_LE(foot[0], def.spec.final_contact_x[0].second + 1e-6);
    EXPECT_NEAR(foot[1], def.spec.terrain.boxes()[0].height, 1e-4);
  } else {
    EXPECT_NEAR(last.q[0], def.spec.q_final[0], 1e-6);
    EXPECT_NEAR(foot[1], 0.0, 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllStrategies, HopperTest,
    ::testing::Values(Case{FOOTFALL_FIXTURES "/hopper_short_hop.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kCone},
                      Case{FOOTFALL_FIXTURES "/hopper_short_hop.yaml", ComplementarityMethod::kFischerBurmeister, FrictionModel::kCone},
                      Case{FOOTFALL_FIXTURES "/hopper_short_hop.yaml", ComplementarityMethod::kAugmentedLagrangian, FrictionModel::kCone},
                      Case{FOOTFALL_FIXTURES "/hopper_step.yaml", ComplementarityMethod::kRelaxation, FrictionModel::kCone},
                      Case{FOOTFALL_FIXTURES "/hopper_step.yaml", ComplementarityMethod::kFischerBurmeister, FrictionModel::kCone},
                      Case{FOOTFALL_FIXTURES "/hopper_step.yaml", ComplementarityMethod::kAugmentedLagrangian,
                           FrictionModel::kCone}),
    [](const auto& info) { return Name(info.param); });

// The Jacobian and Hessian patterns are found by probing the blocks at random points
// (Problem::Finalize). Away from a terrain edge tanh saturates to exactly +-1, so the
// derivatives with respect to the contact's x are exactly 0 there; the pattern must still
// hold them, or Ipopt silently works with a wrong Jacobian near the edge (59.2.3).
TEST(SparsityPattern, HoldsTerrainEdgeDerivatives) {
  const ProblemDefinition def = LoadProblemFile(std::string(FOOTFALL_FIXTURES) + "/hopper_platform_euler.yaml");
  const CitoTranscription t(def.model, def.spec);
  Problem p = t.mpcc().nlp();
  p.Finalize();
  std::set<std::pair<int, int>> jac, hess;
  for (size_t k = 0; k < p.jacobian_rows().size(); ++k) jac.insert({p.jacobian_rows()[k], p.jacobian_cols()[k]});
  for (size_t k = 0; k < p.hessian_rows().size(); ++k) hess.insert({p.hessian_rows()[k], p.hessian_cols()[k]});
  // Every foot right at the platform edge (x_min 0.6, edge width 0.01).
  Eigen::VectorXd x = t.InitialGuess();
  for (int k = 0; k <= def.spec.steps; ++k) {
    double foot[2];
    def.model->ContactPoint(x.data() + t.q_index(k), 0, foot);
    x[t.q_index(k)] += 0.6 + 0.002 * (k % 5) - foot[0];
    x[t.v_index(k)] = 0.7;
  }
  // Structured AD leaves ~1e-15 cancellation residue where the model has no dependence.
  constexpr double kRoundoff = 1e-12;
  int edge_entries = 0, missing = 0;
  std::string first_missing;
  auto miss = [&](const std::string& what, int r, int c) {
    if (missing++ < 5) first_missing += " " + what + "(" + p.ConstraintName(r) + ", " + p.VariableName(c) + ")";
  };
  for (const auto& block : p.constraints()) {
    const auto& f = *block.function;
    const int m = f.rows(), n = f.cols();
    std::vector<double> local(n), y(m), J(static_cast<size_t>(m) * n), H(static_cast<size_t>(n) * n), w(m, 1.0);
    for (int i = 0; i < n; ++i) local[i] = x[f.vars()[i]];
    f.Jacobian(local.data(), y.data(), J.data());
    f.Hessian(local.data(), w.data(), H.data());
    for (int c = 0; c < n; ++c) {
      const bool is_x = (f.vars()[c] - t.q_index(0)) % def.model->nq() == 0 && f.vars()[c] < t.v_index(0);
      for (int r = 0; r < m; ++r)
        if (std::abs(J[r + c * m]) > kRoundoff) {
          if (is_x) ++edge_entries;
          if (!jac.count({block.row_offset + r, f.vars()[c]})) miss("J", block.row_offset + r, f.vars()[c]);
        }
      for (int i = 0; i < n; ++i)
        if (std::abs(H[i + c * n]) > kRoundoff) {
          const int gi = std::max(f.vars()[i], f.vars()[c]), gj = std::min(f.vars()[i], f.vars()[c]);
          if (!hess.count({gi, gj})) miss("H", block.row_offset, gi);
        }
    }
  }
  EXPECT_GT(edge_entries, 0) << "the test point does not exercise the edge";
  EXPECT_EQ(missing, 0) << first_missing;
}

// The LDL^T KKT solver keeps its factors per thread (LdlKktScope): two solves
// on two threads at once give exactly the plans of the same solves one after
// the other.
TEST(LdlKktSolver, ConcurrentSolvesOnTwoThreadsMatchSequentialOnes) {
  auto solve = [](const std::string& path) {
    ProblemDefinition def = LoadProblemFile(path);
    def.settings.nlp.linear_solver = "ldl";
    return SolveCito(def);
  };
  const Plan ball = solve(FOOTFALL_EXAMPLES "/ball_throw.yaml"), hop = solve(FOOTFALL_FIXTURES "/hopper_hop_euler.yaml");
  ASSERT_EQ(ball.status, "solved");
  ASSERT_EQ(hop.status, "solved");
  Plan ball2, hop2;
  std::thread a([&] { ball2 = solve(FOOTFALL_EXAMPLES "/ball_throw.yaml"); });
  std::thread b([&] { hop2 = solve(FOOTFALL_FIXTURES "/hopper_hop_euler.yaml"); });
  a.join();
  b.join();
  EXPECT_EQ(ball2.iterations, ball.iterations);
  EXPECT_EQ(ball2.cost, ball.cost);
  EXPECT_EQ(hop2.iterations, hop.iterations);
  EXPECT_EQ(hop2.cost, hop.cost);
}

// The endgame (docs/mpcc.md) makes a CITO plan exactly complementary: with relaxation alone the
// hop stops at max |min(phi, lambda_n)| = 1.5e-6 (above the 1e-6 validity tolerance); the
// tightened NLP from there puts every contact pair on its branch.
TEST(Endgame, HopperPlanIsExactlyComplementary) {
  ProblemDefinition def = LoadProblemFile(std::string(FOOTFALL_FIXTURES) + "/hopper_hop_euler.yaml");
  def.settings.strategy = ComplementarityMethod::kRelaxation;
  const Plan on = SolveCito(def);
  EXPECT_EQ(on.status, "solved") << on.message;
  EXPECT_TRUE(on.check.valid);
  EXPECT_EQ(on.endgame.rfind("accepted", 0), 0u) << on.endgame;
  EXPECT_LE(on.solver_complementarity, 1e-8);
  EXPECT_LE(on.check.complementarity_residual, 1e-7);
  EXPECT_GT(on.endgame_time_s, 0.0);
  def.settings.continuation.endgame = false;
  const Plan off = SolveCito(def);
  EXPECT_EQ(off.endgame, "off");
  EXPECT_GT(off.solver_complementarity, on.solver_complementarity);
  EXPECT_NEAR(off.cost, on.cost, 1e-3 * (1.0 + std::abs(on.cost)));
}

// The flight cold start (solver.initial_guess: flight): the start's pose until the flight, the
// goal's after it, a ballistic arc in between, and the contact carries the weight only where
// the guess stands. Then a solve from it still discovers its own contact modes and is valid.
TEST(InitialGuess, FlightStandsStillFliesAndStands) {
  ProblemDefinition def = LoadProblemFile(FOOTFALL_EXAMPLES "/hopper_hop_towr.yaml");
  def.spec.initial_guess = InitialGuessShape::kFlight;
  def.spec.guess_flight_time = 0.4;
  const CitoTranscription tr(def.model, def.spec);
  const Plan guess = tr.ExtractPlan(tr.InitialGuess());
  const int N = def.spec.steps, k1 = (N - 20) / 2, k2 = k1 + 20;  // 0.4 s of 0.02 s steps
  const auto foot = [&](int k) {
    Eigen::Vector2d p;
    def.model->ContactPoint(guess.trajectory[k].q.data(), 0, p.data());
    return p;
  };
  for (int k = 0; k <= k1; ++k) EXPECT_LT((foot(k) - foot(0)).norm(), 1e-12) << "stance foot moves at knot " << k;
  for (int k = k2; k <= N; ++k) EXPECT_LT((foot(k) - foot(N)).norm(), 1e-12) << "stance foot moves at knot " << k;
  EXPECT_NEAR(foot(N)[0] - foot(0)[0], 1.0, 1e-9);
  // The apex: z0 + g T^2 / 8 in the middle of the flight.
  const double z0 = guess.trajectory[0].q[1];
  EXPECT_NEAR(guess.trajectory[(k1 + k2) / 2].q[1] - z0, 9.81 * 0.4 * 0.4 / 8, 1e-9);
  for (int k = k1 + 2; k + 2 < k2; ++k) EXPECT_EQ(guess.trajectory[k].lambda_n[0], 0.0) << "knot " << k;
  EXPECT_GT(guess.trajectory[0].lambda_n[0], 0.0);
  EXPECT_GT(guess.trajectory[N - 1].lambda_n[0], 0.0);
}

// Two steps leave no room for stance, flight and stance: the guess stays the straight line.
TEST(InitialGuess, FlightOnTwoStepsIsTheStraightLine) {
  ProblemDefinition def = LoadProblemFile(FOOTFALL_EXAMPLES "/hopper_hop_towr.yaml");
  def.spec.steps = 2;
  const Eigen::VectorXd line = CitoTranscription(def.model, def.spec).InitialGuess();
  def.spec.initial_guess = InitialGuessShape::kFlight;
  EXPECT_EQ(CitoTranscription(def.model, def.spec).InitialGuess(), line);
}

TEST(InitialGuess, SolveFromAFlightIsValidAndHops) {
  ProblemDefinition def = LoadProblemFile(FOOTFALL_FIXTURES "/hopper_short_hop.yaml");
  def.spec.initial_guess = InitialGuessShape::kFlight;
  const Plan plan = SolveCito(def);
  ExpectValid(plan);
  EXPECT_EQ(plan.status, "solved") << plan.message;
  int airborne = 0;
  for (const auto& k : plan.trajectory) airborne += k.phi[0] > 0.02;
  EXPECT_GT(airborne, 3);
}

// ---------------------------------------------------------------------------------------------
// The phase-based variant (59.9): a given contact schedule instead of complementarity.

TEST(PhaseBased, PhasesMapToStepsByTheirMidpointsAndBack) {
  // dt 0.02, 10 steps: stance [0, 0.1] -> steps 0-4, swing (0.1, 0.14] -> 5-6, stance -> 7-9.
  const auto s = ScheduleFromPhases({{0.1, 0.04, 0.06}, {0.0, 0.1, 0.1}}, 10, 0.02);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0], (std::vector<bool>{1, 1, 1, 1, 1, 0, 0, 1, 1, 1}));
  EXPECT_EQ(s[1], (std::vector<bool>{0, 0, 0, 0, 0, 1, 1, 1, 1, 1}));  // a leading 0 starts in swing
  const auto p = PhasesOfSchedule(s, 0.02);
  ASSERT_EQ(p[0].size(), 3u);
  EXPECT_NEAR(p[0][0], 0.1, 1e-12);
  EXPECT_NEAR(p[0][1], 0.04, 1e-12);
  EXPECT_NEAR(p[0][2], 0.06, 1e-12);
  ASSERT_EQ(p[1].size(), 3u);
  EXPECT_EQ(p[1][0], 0.0);
  EXPECT_EQ(ScheduleFromPhases(p, 10, 0.02), s);
}

TEST(PhaseBased, PhasesThatDoNotFillTheHorizonOrAreNegativeAreRefused) {
  const auto says = [](const std::vector<std::vector<double>>& phases, const std::string& what) {
    try {
      ScheduleFromPhases(phases, 10, 0.02);
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  says({{0.1, 0.04}}, "contact 0: the phases add up to 0.14");
  says({{0.1, 0.1}, {0.3, -0.1}}, "contact 1: a phase duration must be >= 0");
  says({{0.1, NAN, 0.1}}, "contact 0");
  says({{}}, "contact 0");
}

// With no slip every pair is decided by the schedule: one smooth NLP, no complementarity. The
// plan keeps the schedule exactly: no impulse in swing, the gap closed in stance.
TEST(PhaseBased, HopWithAGivenGaitHasNoPairsAndKeepsIt) {
  const ProblemDefinition def = LoadProblemFile(FOOTFALL_EXAMPLES "/hopper_hop_phases.yaml");
  ASSERT_TRUE(def.spec.no_slip);
  EXPECT_EQ(def.spec.contact_schedule, ScheduleFromPhases({{0.8, 0.4, 0.8}}, def.spec.steps, def.spec.dt));
  EXPECT_TRUE(CitoTranscription(def.model, def.spec).mpcc().pairs().empty());
  const Plan plan = SolveCito(def);
  ExpectValid(plan);
  ASSERT_EQ(plan.stages.size(), 1u) << "one NLP, no homotopy";
  EXPECT_EQ(plan.endgame, "off");
  ASSERT_EQ(plan.contact_phases.size(), 1u);
  EXPECT_NEAR(plan.contact_phases[0][1], 0.4, 1e-12);
  for (int k = 0; k < def.spec.steps; ++k) {
    const bool stance = def.spec.contact_schedule[0][k];
    if (stance) EXPECT_LE(std::abs(plan.trajectory[k + 1].phi[0]), 1e-6) << "stance step " << k;
    else EXPECT_EQ(plan.trajectory[k].lambda_n[0], 0.0) << "swing step " << k;
  }
  EXPECT_GT(plan.trajectory[50].phi[0], 0.05) << "airborne in the middle of the flight";
  // plan.json says which schedule it was given.
  EXPECT_EQ(PlanFromJson(PlanToJson(plan)).contact_phases, plan.contact_phases);
}

// A discovered gait seeds a phase-based refinement: the contact timeline of the contact-implicit
// plan, given as the schedule, from the plan itself, comes back valid with the same timeline and
// no higher cost. With slip: free (this fixture) the stance steps keep their friction pairs.
TEST(PhaseBased, RefinementOfADiscoveredGaitKeepsItsTimeline) {
  ProblemDefinition def = LoadProblemFile(FOOTFALL_FIXTURES "/hopper_short_hop.yaml");
  const Plan found = SolveCito(def);
  ExpectValid(found);
  def.spec.contact_schedule = ScheduleFromPlan(found, DiscoveredContactImpulse(*def.model, def.spec));
  const CitoTranscription phased(def.model, def.spec);
  EXPECT_FALSE(phased.mpcc().pairs().empty());
  for (const auto& p : phased.mpcc().pairs()) EXPECT_EQ(p.name.find("NonPenetration"), std::string::npos) << p.name;
  CitoSolveOptions options;
  options.warm_start = &found;
  const Plan refined = SolveCito(def, options);
  ExpectValid(refined);
  EXPECT_LE(refined.cost, found.cost + 1e-3 * std::abs(found.cost));
  EXPECT_EQ(ScheduleFromPlan(refined, 0.0) == def.spec.contact_schedule ||
                PhasesOfSchedule(ScheduleFromPlan(refined, DiscoveredContactImpulse(*def.model, def.spec)),
                                 def.spec.dt) == PhasesOfSchedule(def.spec.contact_schedule, def.spec.dt),
            true);
}

// TOWR's heuristic start for a given gait (solver.initial_guess: footholds): the foot stands
// still through each stance phase, on the terrain (the start's foot, then the goal's), and in the
// flight the base rises g t (T - t) / 2 and the foot 5 cm above that.
TEST(InitialGuess, FootholdsStandStillThroughStanceAndLiftInSwing) {
  ProblemDefinition def = LoadProblemFile(FOOTFALL_EXAMPLES "/hopper_hop_phases.yaml");
  ASSERT_EQ(def.spec.initial_guess, InitialGuessShape::kFootholds);
  const CitoTranscription tr(def.model, def.spec);
  const Plan guess = tr.ExtractPlan(tr.InitialGuess());
  const int N = def.spec.steps;  // stance steps 0-39, flight 40-59, stance 60-99
  const auto foot = [&](int k) {
    Eigen::Vector2d p;
    def.model->ContactPoint(guess.trajectory[k].q.data(), 0, p.data());
    return p;
  };
  for (int k = 0; k <= N; ++k) {
    if (k <= 40) {
      EXPECT_LT((foot(k) - foot(0)).norm(), 1e-6) << "knot " << k;
    }
    if (k >= 60) {
      EXPECT_LT((foot(k) - foot(N)).norm(), 1e-6) << "knot " << k;
    }
    if (k <= 40 || k >= 60) {
      EXPECT_LT(std::abs(guess.trajectory[k].phi[0]), 1e-6) << "knot " << k;
    }
  }
  EXPECT_NEAR(foot(N).x() - foot(0).x(), 1.0, 1e-9);
  const double line_z = 0.5 * (guess.trajectory[0].q[1] + guess.trajectory[N].q[1]);
  EXPECT_NEAR(guess.trajectory[50].q[1] - line_z, 9.81 * 0.4 * 0.4 / 8, 1e-9);
  EXPECT_NEAR(guess.trajectory[50].phi[0], 0.05 + 9.81 * 0.4 * 0.4 / 8, 1e-6);
  EXPECT_EQ(guess.trajectory[50].lambda_n[0], 0.0);
  EXPECT_GT(guess.trajectory[20].lambda_n[0], 0.0);
}

// The biped's run (examples/biped_run_phases.yaml) is a run: in each 0.1 s flight of its gait
// both feet are off the ground, not touching without force.
TEST(PhaseBased, BipedRunLeavesTheGroundInEachFlight) {
  const ProblemDefinition def = LoadProblemFile(FOOTFALL_EXAMPLES "/biped_run_phases.yaml");
  const Plan plan = SolveCito(def);
  ExpectValid(plan);
  int flights = 0;
  for (int k = 1; k < def.spec.steps; ++k) {
    const bool airborne = !def.spec.contact_schedule[0][k - 1] && !def.spec.contact_schedule[1][k - 1] &&
                          !def.spec.contact_schedule[0][k] && !def.spec.contact_schedule[1][k];
    if (!airborne) continue;  // knot k lies inside a flight
    ++flights;
    EXPECT_GT(std::min(plan.trajectory[k].phi[0], plan.trajectory[k].phi[1]), 0.001) << "knot " << k;
  }
  EXPECT_EQ(flights, 3 * 4) << "three flights of 5 steps, 4 inner knots each";
}
