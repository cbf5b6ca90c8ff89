// footfall-solve as a user runs it: real process, real files. Bad input of
// every kind gets exit code 2, one error line naming the field, and no output file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/problem_file.h"

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int exit_code = -1;
  std::string err;
};

class SolveCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("footfall_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string Out() const { return (dir_ / "plan.json").string(); }

  CliRun Solve(const std::string& args) {
    const std::string err_file = (dir_ / "stderr.txt").string();
    const std::string cmd = std::string(FOOTFALL_SOLVE) + " " + args + " > /dev/null 2> " + err_file;
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err_file);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
    return r;
  }

  // Runs a problem text that must be rejected with `field` named in one error line.
  void ExpectRejected(const std::string& yaml, const std::string& field) {
    const std::string path = Write("problem.yaml", yaml);
    const CliRun r = Solve("--problem " + path + " --out " + Out());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << "error should name '" << field << "': " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(Out()));
  }

  fs::path dir_;
};

const char* kBall = R"(model: bouncing_ball
horizon: {steps: 20, dt: 0.05}
friction: {mu: 0.5}
initial: {q: [0.0, 1.0], v: [null, null]}
final: {q: [1.5, null], v: [0, 0]}
costs: {launch: 1.0}
)";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_F(SolveCli, MissingProblemFileIsNamed) {
  const CliRun r = Solve("--problem " + (dir_ / "nope.yaml").string() + " --out " + Out());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(SolveCli, MalformedYaml) { ExpectRejected("model: [unclosed\n", "line"); }
TEST_F(SolveCli, UnknownModel) { ExpectRejected(Replace(kBall, "bouncing_ball", "unicycle"), "model"); }
TEST_F(SolveCli, UnknownField) { ExpectRejected(Replace(kBall, "launch:", "lunch:"), "costs.lunch"); }
TEST_F(SolveCli, NonPositiveSteps) { ExpectRejected(Replace(kBall, "steps: 20", "steps: 0"), "horizon.steps"); }
TEST_F(SolveCli, AbsurdSteps) { ExpectRejected(Replace(kBall, "steps: 20", "steps: 100000000"), "horizon.steps"); }
TEST_F(SolveCli, NaNValue) { ExpectRejected(Replace(kBall, "q: [0.0, 1.0]", "q: [.nan, 1.0]"), "initial.q[0]"); }
TEST_F(SolveCli, NegativeFriction) { ExpectRejected(Replace(kBall, "mu: 0.5", "mu: -0.1"), "friction.mu"); }
TEST_F(SolveCli, WrongVectorLength) { ExpectRejected(Replace(kBall, "q: [1.5, null]", "q: [1.5]"), "final.q"); }
TEST_F(SolveCli, NotANumber) { ExpectRejected(Replace(kBall, "dt: 0.05", "dt: fast"), "horizon.dt"); }
TEST_F(SolveCli, MissingHorizon) { ExpectRejected(Replace(kBall, "horizon: {steps: 20, dt: 0.05}\n", ""), "horizon"); }
TEST_F(SolveCli, UnknownLinearSolver) {
  ExpectRejected(Replace(kBall, "costs: {launch: 1.0}\n", "costs: {launch: 1.0}\nsolver: {linear_solver: ma57}\n"),
                 "solver.linear_solver");
}
TEST_F(SolveCli, BadModelParameter) {
  ExpectRejected(Replace(kBall, "model: bouncing_ball\n", "model: bouncing_ball\nparameters: {radius: -1}\n"),
                 "parameters.radius");
}
TEST_F(SolveCli, UnknownStrategyFlag) {
  const std::string path = Write("problem.yaml", kBall);
  const CliRun r = Solve("--problem " + path + " --out " + Out() + " --strategy magic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--strategy"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}
TEST_F(SolveCli, CorruptWarmStartIsNamed) {
  const std::string path = Write("problem.yaml", kBall);
  const std::string warm = Write("warm.json", "{\"status\": \"solved\", \"trajectory\": 3");
  const CliRun r = Solve("--problem " + path + " --out " + Out() + " --warm-start " + warm);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("warm.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(SolveCli, SolvesAndWritesPlanAndSvg) {
  const std::string path = std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml";
  const std::string svg = (dir_ / "motion.svg").string();
  const CliRun r = Solve("--problem " + path + " --out " + Out() + " --svg " + svg);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto plan = footfall::cito::ReadPlanFile(Out());
  EXPECT_EQ(plan.status, "solved");
  EXPECT_EQ(plan.strategy, "relax");
  EXPECT_EQ(plan.solver, "ipopt");
  EXPECT_EQ(plan.trajectory.size(), 31u);
  EXPECT_LE(plan.check.complementarity_violation, 1e-6);
  EXPECT_TRUE(plan.check.valid);
  EXPECT_GT(plan.iterations, 0);
  EXPECT_TRUE(fs::exists(svg));
  // the plan file holds the fields the issue names, at top level
  std::ifstream in(Out());
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const char* key : {"\"status\"", "\"cost\"", "\"complementarity_violation\"", "\"dynamics_residual\"",
                          "\"iterations\"", "\"solve_time_s\"", "\"strategy\"", "\"solver\"", "\"dt\"",
                          "\"trajectory\"", "\"lambda_n\"", "\"phi\""})
    EXPECT_NE(text.find(key), std::string::npos) << key;
}

TEST_F(SolveCli, WarmStartFromOwnPlanSolvesInFewerIterations) {
  const std::string path = std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml";
  ASSERT_EQ(Solve("--problem " + path + " --out " + Out()).exit_code, 0);
  const auto cold = footfall::cito::ReadPlanFile(Out());
  const std::string warm_out = (dir_ / "warm.json").string();
  const CliRun r = Solve("--problem " + path + " --out " + warm_out + " --warm-start " + Out());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto warm = footfall::cito::ReadPlanFile(warm_out);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-4 * std::abs(cold.cost));
}

// A warm-start plan with the right number of knots but states of the wrong size is bad input:
// exit 2 and a message naming --warm-start and the knot (it used to end in an uncaught exception).
TEST_F(SolveCli, WarmStartOfTheWrongSizeIsExitTwoNamingTheKnot) {
  const std::string path = Write("problem.yaml", kBall);
  ASSERT_EQ(Solve("--problem " + path + " --out " + Out() + " --quiet").exit_code, 0);
  footfall::cito::Plan plan = footfall::cito::ReadPlanFile(Out());
  for (auto& k : plan.trajectory) k.q = Eigen::VectorXd::Zero(5);  // a hopper's state in a ball's plan
  const std::string warm = Write("wrong_size.json", footfall::cito::PlanToJson(plan, -1));
  fs::remove(Out());
  const CliRun r = Solve("--problem " + path + " --out " + Out() + " --warm-start " + warm);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--warm-start: knot 0 has 5 q, the model has 2 coordinates"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}

// The phase-based refinement of a discovered gait: the ball's own plan gives the schedule, and
// the plan written says so (contact_phases) and is valid.
TEST_F(SolveCli, PhasesFromItsOwnPlanRefineTheGait) {
  const std::string path = std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml";
  ASSERT_EQ(Solve("--problem " + path + " --out " + Out() + " --quiet").exit_code, 0);
  const auto found = footfall::cito::ReadPlanFile(Out());
  EXPECT_TRUE(found.contact_phases.empty());
  const std::string refined_out = (dir_ / "refined.json").string();
  const CliRun r =
      Solve("--problem " + path + " --out " + refined_out + " --quiet --phases-from " + Out() + " --warm-start " + Out());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto refined = footfall::cito::ReadPlanFile(refined_out);
  EXPECT_TRUE(refined.check.valid);
  ASSERT_EQ(refined.contact_phases.size(), 1u);
  EXPECT_GE(refined.contact_phases[0].size(), 2u) << "flight, then the ball on the ground";
  EXPECT_LE(refined.cost, found.cost + 1e-4 * std::abs(found.cost));
}

TEST_F(SolveCli, PhasesFromAPlanWithoutImpulsesOrOfAnotherHorizonAreExitTwo) {
  const std::string path = Write("problem.yaml", kBall);
  ASSERT_EQ(Solve("--problem " + path + " --out " + Out() + " --quiet").exit_code, 0);
  footfall::cito::Plan plan = footfall::cito::ReadPlanFile(Out());
  fs::remove(Out());
  footfall::cito::Plan bare = plan;
  for (auto& k : bare.trajectory) k.lambda_n.resize(0);
  CliRun r = Solve("--problem " + path + " --out " + Out() + " --phases-from " + Write("bare.json", PlanToJson(bare, -1)));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--phases-from: knot 0 has no lambda_n"), std::string::npos) << r.err;
  plan.trajectory.pop_back();
  r = Solve("--problem " + path + " --out " + Out() + " --phases-from " + Write("short.json", PlanToJson(plan, -1)));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--phases-from: the plan has 20 knots"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}

// A plan whose standing contact carries nothing over the last step cannot give the schedule of a
// problem that ends standing there: exit 2, as contact.phases ending in a swing is refused.
TEST_F(SolveCli, PhasesFromAPlanThatEndsInTheAirForAStandingGoalIsExitTwo) {
  const std::string path = std::string(FOOTFALL_EXAMPLES) + "/hopper_hop_phases.yaml";
  footfall::cito::Plan plan;
  const footfall::cito::ProblemDefinition def = footfall::cito::LoadProblemFile(path);
  plan.model = def.model->name();
  plan.status = "solved";
  plan.dt = def.spec.dt;
  plan.trajectory.resize(def.spec.steps + 1);
  for (auto& k : plan.trajectory) {
    k.q = def.spec.q_initial;
    k.v = Eigen::VectorXd::Zero(5);
    k.u = Eigen::VectorXd::Zero(2);
    k.lambda_n = Eigen::VectorXd::Constant(1, 1.0);
    k.lambda_t = Eigen::VectorXd::Zero(1);
  }
  plan.trajectory[def.spec.steps - 1].lambda_n[0] = 0.0;
  const CliRun r = Solve("--problem " + path + " --out " + Out() + " --phases-from " +
                         Write("air.json", footfall::cito::PlanToJson(plan, -1)));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--phases-from: contact 0 carries no impulse over the plan's last step"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(SolveCli, FootholdsStartWithoutAGaitIsExitTwo) {
  const std::string hop = std::string(FOOTFALL_EXAMPLES) + "/hopper_hop_towr.yaml";
  const CliRun r = Solve("--problem " + hop + " --out " + Out() + " --initial-guess footholds");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--initial-guess: footholds needs a gait: contact.phases or --phases-from"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(Out()));
}

// The quadruped as a user runs it (issue 14): a bad field is exit 2 naming it; a short walk is
// solved, written as plan.json in the quadruped's layout, and passes MuJoCo (--verify).
TEST_F(SolveCli, QuadrupedBadFieldIsNamed) {
  ExpectRejected("model: quadruped\nhorizon: {steps: 16, dt: 0.05}\ninitial: {base: [0, 0, 0.45]}\n"
                 "final: {base: [0.2, 0, 0.45]}\nparameters: {inertia: [1, 1, 1, 2, 0, 0]}\n",
                 "parameters.inertia");
}

TEST_F(SolveCli, QuadrupedSolvesAndPassesTheReferee) {
  const std::string problem = Write("walk.yaml",
                                    "model: quadruped\nhorizon: {steps: 16, dt: 0.05}\ninitial: {base: [0, 0, 0.45]}\n"
                                    "final: {base: [0.2, 0, 0.45]}\n");
  const CliRun r = Solve("--problem " + problem + " --out " + Out() + " --verify");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const footfall::cito::Plan plan = footfall::cito::ReadPlanFile(Out());
  EXPECT_EQ(plan.model, "quadruped");
  EXPECT_TRUE(plan.check.valid);
  ASSERT_EQ(plan.trajectory.size(), 17u);
  EXPECT_EQ(plan.trajectory[0].q.size(), 18);
  EXPECT_EQ(plan.trajectory[0].contact_impulse[0].size(), 3);
}

// The quadruped's phase-based refinement (59.9): the contact schedule of its own discovered plan,
// warm-started from it, solves to the same plan in a fraction of the iterations.
TEST_F(SolveCli, QuadrupedPhasesFromItsOwnPlan) {
  const std::string problem = Write("walk.yaml",
                                    "model: quadruped\nhorizon: {steps: 16, dt: 0.05}\ninitial: {base: [0, 0, 0.45]}\n"
                                    "final: {base: [0.2, 0, 0.45]}\n");
  ASSERT_EQ(Solve("--problem " + problem + " --out " + Out()).exit_code, 0);
  const std::string seed = (dir_ / "seed.json").string();
  std::filesystem::rename(Out(), seed);
  const CliRun r = Solve("--problem " + problem + " --out " + Out() + " --phases-from " + seed + " --warm-start " + seed);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const footfall::cito::Plan discovered = footfall::cito::ReadPlanFile(seed), refined = footfall::cito::ReadPlanFile(Out());
  EXPECT_TRUE(refined.check.valid);
  ASSERT_EQ(refined.contact_phases.size(), 4u);
  EXPECT_LT(refined.iterations, discovered.iterations / 2);
  EXPECT_NEAR(refined.cost, discovered.cost, 1e-3 * discovered.cost);
}
