// The warm-start library: kd-tree vs brute force, growth rules, persistence and corrupt files,
// adaptation (boundary conditions exact, dynamics projected), and a real warm-started solve.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/warmstart/adaptation.h"
#include "footfall/warmstart/features.h"
#include "footfall/warmstart/trajectory_library.h"
#include "footfall/warmstart/warm_start_generator.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace footfall::warmstart;

namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A synthetic entry: features as given, a two-knot plan spanning `horizon` seconds.
LibraryEntry Synthetic(const std::string& sig, const Eigen::VectorXd& f, double horizon, double cost = 1.0) {
  LibraryEntry e;
  e.model = "bouncing_ball";
  e.signature = sig;
  e.features = f;
  e.cost = cost;
  cito::Knot a, b;
  a.q = a.v = b.q = b.v = Eigen::VectorXd::Zero(2);
  a.u = b.u = Eigen::VectorXd::Zero(0);
  a.lambda_n = a.lambda_t = a.phi = b.lambda_n = b.lambda_t = b.phi = Eigen::VectorXd::Zero(1);
  b.t = horizon;
  e.plan.model = "bouncing_ball";
  e.plan.dt = horizon;
  e.plan.trajectory = {a, b};
  return e;
}

fs::path TempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("footfall_warmstart_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

const std::string kBall = FOOTFALL_EXAMPLES "/ball_throw.yaml";

}  // namespace

TEST(TrajectoryLibrary, KdTreeEqualsBruteForce) {
  LibraryOptions opt;
  opt.merge_distance = 0.0;  // keep every point
  TrajectoryLibrary lib(opt);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 3.0);
  std::uniform_real_distribution<double> T(0.5, 3.0);
  for (int i = 0; i < 400; ++i) {
    Eigen::VectorXd f(6);
    for (int d = 0; d < 6; ++d) f[d] = g(rng);
    ASSERT_EQ(lib.Add(Synthetic(i % 3 ? "a" : "b", f, T(rng))), AddOutcome::kAdded);
  }
  for (int q = 0; q < 200; ++q) {
    Eigen::VectorXd f(6);
    for (int d = 0; d < 6; ++d) f[d] = g(rng);
    const double horizon = T(rng);
    for (const char* sig : {"a", "b"})
      for (int k : {1, 3, 10}) {
        const auto kd = lib.Nearest(sig, f, horizon, k);
        const auto bf = lib.NearestBruteForce(sig, f, horizon, k);
        ASSERT_EQ(kd.size(), bf.size());
        ASSERT_EQ(static_cast<int>(kd.size()), k);
        for (size_t i = 0; i < kd.size(); ++i) {
          EXPECT_EQ(kd[i].entry->id, bf[i].entry->id) << "query " << q << " k " << k << " rank " << i;
          EXPECT_NEAR(kd[i].distance, bf[i].distance, 1e-12);
        }
      }
  }
  EXPECT_TRUE(lib.Nearest("unknown", Eigen::VectorXd::Zero(6), 1.0, 3).empty());
  EXPECT_TRUE(lib.Nearest("a", Eigen::VectorXd::Zero(5), 1.0, 3).empty());  // wrong dimension
}

TEST(TrajectoryLibrary, HorizonFilter) {
  TrajectoryLibrary lib;
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 0.0), 1.0));
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 5.0), 4.0));
  const auto n = lib.Nearest("s", Eigen::VectorXd::Constant(2, 0.0), 4.0, 2);
  ASSERT_EQ(n.size(), 1u);  // T = 1 s is not compatible with 4 s (ratio 2)
  EXPECT_NEAR(n[0].entry->plan.trajectory.back().t, 4.0, 0);
}

TEST(TrajectoryLibrary, NearDuplicatesKeepTheCheaperAndSizeIsBounded) {
  LibraryOptions opt;
  opt.max_entries = 3;
  opt.merge_distance = 0.1;
  TrajectoryLibrary lib(opt);
  EXPECT_EQ(lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 0.0), 1.0, 5.0)), AddOutcome::kAdded);
  EXPECT_EQ(lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 0.01), 1.0, 6.0)), AddOutcome::kKeptExisting);
  EXPECT_EQ(lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 0.02), 1.0, 4.0)), AddOutcome::kReplacedDuplicate);
  ASSERT_EQ(lib.size(), 1u);
  EXPECT_EQ(lib.entries()[0]->cost, 4.0);
  // Same features, another signature: not a duplicate.
  EXPECT_EQ(lib.Add(Synthetic("t", Eigen::VectorXd::Constant(2, 0.0), 1.0)), AddOutcome::kAdded);
  LibraryEntry nan = Synthetic("s", Eigen::VectorXd::Constant(2, NAN), 1.0);
  EXPECT_EQ(lib.Add(nan), AddOutcome::kRejected);
  // Fill beyond the bound: the least recently used goes; a used one stays.
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 1.0), 1.0));
  lib.MarkUsed(lib.Nearest("s", Eigen::VectorXd::Constant(2, 0.0), 1.0, 1), NowUnixNs() + 1000000000ull);
  std::vector<std::string> evicted;
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 2.0), 1.0), &evicted);
  EXPECT_EQ(lib.size(), 3u);
  ASSERT_EQ(evicted.size(), 1u);
  for (const auto& e : lib.entries()) EXPECT_NE(e->id, evicted[0]);
  EXPECT_EQ(lib.Nearest("s", Eigen::VectorXd::Constant(2, 0.0), 1.0, 1).at(0).entry->cost, 4.0);
}

TEST(TrajectoryLibrary, PersistenceRoundTrip) {
  const cito::ProblemDefinition ball = cito::LoadProblemFile(kBall);
  cito::Plan plan = cito::SolveCito(ball);
  ASSERT_EQ(plan.status, "solved");
  TrajectoryLibrary lib;
  ASSERT_EQ(lib.Add(MakeEntry("ball", ReadText(kBall), plan)), AddOutcome::kAdded);
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(3, 0.1234567890123), 1.0));
  const fs::path file = TempFile("roundtrip.ffl");
  lib.Save(file.string());
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  const TrajectoryLibrary back = TrajectoryLibrary::Load(file.string());
  ASSERT_EQ(back.size(), lib.size());
  for (size_t i = 0; i < lib.size(); ++i) {
    const LibraryEntry& a = *lib.entries()[i];
    const LibraryEntry& b = *back.entries()[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.signature, b.signature);
    EXPECT_EQ(a.features, b.features);  // bit for bit
    EXPECT_EQ(a.problem_yaml, b.problem_yaml);
    EXPECT_EQ(cito::PlanToJson(a.plan), cito::PlanToJson(b.plan));
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.created_unix_ns, b.created_unix_ns);
  }
  // Ids keep counting after a reload.
  TrajectoryLibrary again = TrajectoryLibrary::Load(file.string());
  again.Add(Synthetic("s", Eigen::VectorXd::Constant(3, 9.0), 1.0));
  std::set<std::string> ids;
  for (const auto& e : again.entries()) ids.insert(e->id);
  EXPECT_EQ(ids.size(), again.size());
}

TEST(TrajectoryLibrary, MissingFileIsEmptyCorruptFileIsAnErrorNamingIt) {
  EXPECT_EQ(TrajectoryLibrary::Load(TempFile("absent.ffl").string()).size(), 0u);
  TrajectoryLibrary lib;
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 1.0), 1.0));
  lib.Add(Synthetic("s", Eigen::VectorXd::Constant(2, 3.0), 1.0));
  const fs::path good = TempFile("good.ffl");
  lib.Save(good.string());
  const std::string text = ReadText(good.string());
  auto expect_error = [&](const std::string& name, const std::string& content, const std::string& why) {
    const fs::path bad = TempFile(name);
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << content;
    try {
      TrajectoryLibrary::Load(bad.string());
      ADD_FAILURE() << name << " loaded";
    } catch (const LibraryFileError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  std::string flipped = text;
  flipped[text.size() / 2] ^= 0x01;
  expect_error("flipped.ffl", flipped, "checksum");
  expect_error("truncated.ffl", text.substr(0, text.size() * 2 / 3), "checksum");
  expect_error("garbage.ffl", "hello world\n{}", "bad header");
  expect_error("empty.ffl", "", "bad header");
}

TEST(Adaptation, ResampleKeepsEndpointsAndForces) {
  const cito::ProblemDefinition ball = cito::LoadProblemFile(kBall);
  const cito::Plan plan = cito::SolveCito(ball);
  ASSERT_EQ(plan.status, "solved");
  const cito::Plan r = Resample(plan, 45, plan.dt * 30 / 45);
  ASSERT_EQ(r.trajectory.size(), 46u);
  EXPECT_TRUE(r.trajectory.front().q.isApprox(plan.trajectory.front().q));
  EXPECT_TRUE(r.trajectory.back().q.isApprox(plan.trajectory.back().q));
  // Total impulse (integral of the force) is kept to interpolation accuracy.
  double before = 0, after = 0;
  for (const auto& k : plan.trajectory) before += k.lambda_n.sum();
  for (const auto& k : r.trajectory) after += k.lambda_n.sum();
  EXPECT_NEAR(after, before, 0.1 * std::abs(before));
}

TEST(Adaptation, BoundaryConditionsExactAndDynamicsProjected) {
  const std::string text = ReadText(kBall);
  const cito::ProblemDefinition source = cito::ParseProblem(text);
  const cito::Plan plan = cito::SolveCito(source);
  ASSERT_EQ(plan.status, "solved");
  // Another problem: new start height, goal, horizon and step count.
  std::string other = Replace(text, "q: [0.0, 1.0]", "q: [0.3, 1.2]");
  other = Replace(other, "q: [2.0, null]", "q: [2.4, null]");
  other = Replace(other, "steps: 30, dt: 0.04", "steps: 36, dt: 0.035");
  const cito::ProblemDefinition target = cito::ParseProblem(other);
  const cito::CitoTranscription tr(target.model, target.spec);
  const DynamicsProjection projection(tr);
  const Candidate c = AdaptNeighbour({"ball", 1.0, &plan, &source}, target, tr, projection);
  ASSERT_EQ(c.plan.trajectory.size(), 37u);
  EXPECT_EQ(c.plan.trajectory.front().q[0], 0.3);
  EXPECT_EQ(c.plan.trajectory.front().q[1], 1.2);
  EXPECT_EQ(c.plan.trajectory.back().q[0], 2.4);
  EXPECT_GT(c.projection.iterations, 0);
  EXPECT_LT(c.projection.residual_after, 1e-3 * c.projection.residual_before);
  EXPECT_LT(c.projection.residual_after, 1e-6);
  // At rest at the end: with the variational integrator that is the last step's motion (its
  // FinalVelocity rows, held by the projection), with semi-implicit Euler the knot velocity.
  const auto& knots = c.plan.trajectory;
  ASSERT_EQ(target.spec.integrator, cito::Integrator::kVariationalMidpoint);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR((knots[36].q[i] - knots[35].q[i]) / 0.035, 0.0, 1e-6) << i;
  for (const auto& k : c.plan.trajectory) EXPECT_GE(k.lambda_n.minCoeff(), 0.0);
}

// The hopper steps onto a box (tests/fixtures/hopper_step.yaml); the target's box is 0.05 m lower
// and the goal 0.1 m further. The standing foot must not move during the initial stance, the final stance moves
// by the goal change, the projection converges, and the warm relax solve starts at eps 1e-5
// although the guess satisfies no stage. (A platform 0.1 m higher leaves the shifted stance
// feet inside it: the projection holds the dynamics only, and inside a box the closest face,
// with it the impulse's normal, changes from knot to knot, so it stalls at max |r| ~ 1 N s.)
TEST(Adaptation, HopperShiftKeepsTheStanceAndWarmSolveStartsLate) {
  const std::string text = ReadText(FOOTFALL_FIXTURES "/hopper_step.yaml");
  const cito::ProblemDefinition source = cito::ParseProblem(text);
  const cito::Plan plan = cito::SolveCito(source);
  ASSERT_TRUE(plan.check.valid) << plan.status << ": " << plan.message;
  std::string other = Replace(text, "height: 0.2}", "height: 0.15}");
  other = Replace(other, "q: [0.5, null,", "q: [0.6, null,");
  other = Replace(other, "contact_x: [[0.4, 0.7]]", "contact_x: [[0.5, 0.8]]");
  const cito::ProblemDefinition target = cito::ParseProblem(other);
  const cito::Plan shifted = ShiftTowards(plan, source, target);
  const int N = static_cast<int>(plan.trajectory.size()) - 1;
  int stance = 0;  // knots 0..stance stand on the ground (the foot within 1 cm)
  while (stance < N && plan.trajectory[stance + 1].phi.minCoeff() <= 0.01) ++stance;
  ASSERT_GT(stance, 2);
  for (int k = 0; k <= stance; ++k)
    EXPECT_LT((shifted.trajectory[k].q - plan.trajectory[k].q).norm(), 1e-12) << "knot " << k;
  EXPECT_NEAR(shifted.trajectory[N].q[0] - plan.trajectory[N].q[0], 0.1, 1e-12);
  EXPECT_NEAR(shifted.trajectory[N].q[1] - plan.trajectory[N].q[1], -0.05, 1e-9);  // follows the platform
  // A plan whose knot has the wrong state size (a crafted library entry) is refused, not read.
  cito::Plan short_knot = plan;
  short_knot.trajectory[N / 2].q.conservativeResize(2);
  EXPECT_THROW(ShiftTowards(short_knot, source, target), std::invalid_argument);

  const cito::CitoTranscription tr(target.model, target.spec);
  const DynamicsProjection projection(tr);
  const Candidate c = AdaptNeighbour({"hop", 1.0, &plan, &source}, target, tr, projection);
  EXPECT_LT(c.projection.residual_after, 1e-6) << "from " << c.projection.residual_before;
  const Eigen::VectorXd guess = tr.GuessFromPlan(c.plan);
  ASSERT_GT(tr.mpcc().MaxComplementarityViolation(guess.data()), 1e-3);  // satisfies no stage but the first
  cito::CitoSolveOptions warm;
  warm.warm_start = &c.plan;
  const cito::Plan warm_plan = cito::SolveCito(target, warm);
  ASSERT_EQ(warm_plan.status, "solved");
  EXPECT_TRUE(warm_plan.check.valid);
  ASSERT_FALSE(warm_plan.stages.empty());
  EXPECT_DOUBLE_EQ(warm_plan.stages.front().parameter, 1e-5);
  EXPECT_LT(warm_plan.iterations, cito::SolveCito(target).iterations);
}

// A variational plan adapted to its own problem (the same request again) is the plan: its knot
// velocities precede the knots' impulses, and re-derived as chords they started 2.9 N s off the
// dynamics of hopper_block_towr's plan, which the projection left at 1.1.
TEST(Adaptation, VariationalPlanAdaptedToItsOwnProblemIsKept) {
  const cito::ProblemDefinition hop = cito::LoadProblemFile(FOOTFALL_FIXTURES "/hopper_short_hop.yaml");
  ASSERT_EQ(hop.spec.integrator, cito::Integrator::kVariationalMidpoint);
  const cito::Plan plan = cito::SolveCito(hop);
  ASSERT_TRUE(plan.check.valid) << plan.status << ": " << plan.message;
  const cito::CitoTranscription tr(hop.model, hop.spec);
  const DynamicsProjection projection(tr);
  const Candidate c = AdaptNeighbour({"hop", 0.0, &plan, &hop}, hop, tr, projection);
  EXPECT_LT(c.projection.residual_before, 1e-5);
  for (size_t k = 0; k < plan.trajectory.size(); ++k) {
    EXPECT_LT((c.plan.trajectory[k].q - plan.trajectory[k].q).cwiseAbs().maxCoeff(), 1e-6) << "knot " << k;
    EXPECT_LT((c.plan.trajectory[k].v - plan.trajectory[k].v).cwiseAbs().maxCoeff(), 1e-4) << "knot " << k;
  }
}

TEST(WarmStartGenerator, WarmStartSolvesInFewerIterations) {
  const std::string text = ReadText(kBall);
  const cito::Plan plan = cito::SolveCito(cito::ParseProblem(text));
  ASSERT_EQ(plan.status, "solved");
  TrajectoryLibrary lib;
  ASSERT_EQ(lib.Add(MakeEntry("ball", text, plan)), AddOutcome::kAdded);
  const cito::ProblemDefinition target = cito::ParseProblem(Replace(text, "q: [2.0, null]", "q: [2.2, null]"));
  const GeneratorResult g = GenerateWarmStarts(lib, target);
  ASSERT_EQ(g.candidates.size(), 1u) << g.message;  // one neighbour, no blend
  EXPECT_EQ(g.candidates[0].sources, std::vector<std::string>{"ball"});
  cito::CitoSolveOptions warm;
  warm.warm_start = &g.candidates[0].plan;
  const cito::Plan cold_plan = cito::SolveCito(target);
  const cito::Plan warm_plan = cito::SolveCito(target, warm);
  ASSERT_EQ(cold_plan.status, "solved");
  ASSERT_EQ(warm_plan.status, "solved");
  EXPECT_LT(warm_plan.iterations, cold_plan.iterations);
  EXPECT_TRUE(warm_plan.check.valid);
  EXPECT_EQ(lib.entries()[0]->uses, 1u);
  // An empty library and an incompatible problem say why there is nothing.
  TrajectoryLibrary empty;
  EXPECT_NE(GenerateWarmStarts(empty, target).message.find("empty"), std::string::npos);
  const cito::ProblemDefinition hopper = cito::LoadProblemFile(FOOTFALL_FIXTURES "/hopper_hop_euler.yaml");
  EXPECT_NE(GenerateWarmStarts(lib, hopper).message.find("signature"), std::string::npos);
}
