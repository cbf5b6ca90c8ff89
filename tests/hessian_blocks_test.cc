/// @file hessian_blocks_test.cc
/// @brief Derivatives of every constraint and cost block of the CITO NLP.
///
/// 1. AD vs finite differences on every block (in the manner of Crocoddyl's derivative
///    tests): for the hopper (cone and pyramid friction, a rounded step in the terrain, all
///    cost terms, a foothold region), the bouncing ball and the complementarity rows of the
///    three strategies, each LocalFunction's Jacobian against central differences of
///    Evaluate, and its Hessian against central differences of the Jacobian, at random
///    points near the initial guess.
/// 2. The fast derivative paths (jets, the structured TimeSteppingDynamics and
///    SlidingVelocity derivatives) against the plain dense AD1 / AD2 evaluation of the
///    same functor over all its local variables, to round-off (1e-10 relative).
///
/// Build (not part of tests/CMakeLists.txt):
///   g++ -std=c++20 -O2 -Iplanners/cito/include -I/usr/include/eigen3 tests/hessian_blocks_test.cc
///     build/planners/cito/libfootfall_cito.a -lipopt -lnlopt -lyaml-cpp -lgtest -lgtest_main -pthread

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "footfall/cito/transcription/cito_blocks.h"
#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/mpcc/complementarity.h"
#include "footfall/cito/nlp/local_function.h"
#include "footfall/cito/models/bouncing_ball.h"
#include "footfall/cito/models/planar_biped.h"
#include "footfall/cito/models/planar_hopper.h"
#include "footfall/cito/transcription/quadruped_problem.h"

namespace footfall::cito {
namespace {

using Eigen::VectorXd;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr int kPoints = 3;                  // random points per block
constexpr double kFdTolerance = 1e-6;       // relative to max(1, |reference|)
constexpr double kDenseTolerance = 1e-10;   // fast path vs dense AD, same relative measure

/// max |a - b| / max(1, max |b|).
double RelativeError(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0.0, scale = 1.0;
  for (size_t k = 0; k < a.size(); ++k) {
    diff = std::max(diff, std::abs(a[k] - b[k]));
    scale = std::max(scale, std::abs(b[k]));
  }
  return diff / scale;
}

/// Jacobian by central differences of Evaluate.
std::vector<double> FdJacobian(const LocalFunction& f, std::vector<double> x) {
  const int m = f.rows(), n = f.cols();
  std::vector<double> J(static_cast<size_t>(m) * n), yp(m), ym(m);
  for (int c = 0; c < n; ++c) {
    const double x0 = x[c], h = 1e-6 * std::max(1.0, std::abs(x0));
    x[c] = x0 + h;
    f.Evaluate(x.data(), yp.data());
    x[c] = x0 - h;
    f.Evaluate(x.data(), ym.data());
    x[c] = x0;
    for (int r = 0; r < m; ++r) J[r + c * m] = (yp[r] - ym[r]) / (2 * h);
  }
  return J;
}

/// Gradient of w^T f from the (AD) Jacobian.
std::vector<double> WeightedGradient(const LocalFunction& f, const std::vector<double>& x,
                                     const std::vector<double>& w) {
  const int m = f.rows(), n = f.cols();
  std::vector<double> y(m), J(static_cast<size_t>(m) * n), g(n, 0.0);
  f.Jacobian(x.data(), y.data(), J.data());
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < m; ++r) g[c] += w[r] * J[r + c * m];
  return g;
}

/// Hessian of w^T f by central differences of the Jacobian.
std::vector<double> FdHessian(const LocalFunction& f, std::vector<double> x, const std::vector<double>& w,
                              double step = 1e-5) {
  const int n = f.cols();
  std::vector<double> H(static_cast<size_t>(n) * n);
  for (int c = 0; c < n; ++c) {
    const double x0 = x[c], h = step * std::max(1.0, std::abs(x0));
    x[c] = x0 + h;
    const std::vector<double> gp = WeightedGradient(f, x, w);
    x[c] = x0 - h;
    const std::vector<double> gm = WeightedGradient(f, x, w);
    x[c] = x0;
    for (int r = 0; r < n; ++r) H[r + c * n] = (gp[r] - gm[r]) / (2 * h);
  }
  return H;
}

/// Checks one block at x (local values): value consistency, Jacobian and Hessian vs finite
/// differences, Hessian symmetry.
void CheckAgainstFiniteDifferences(const LocalFunction& f, const std::vector<double>& x, std::mt19937& rng,
                                   double hessian_step = 1e-5) {
  const int m = f.rows(), n = f.cols();
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> y(m), y_eval(m), J(static_cast<size_t>(m) * n), H(static_cast<size_t>(n) * n), w(m);
  for (double& e : w) e = u(rng);
  f.Evaluate(x.data(), y_eval.data());
  f.Jacobian(x.data(), y.data(), J.data());
  EXPECT_LT(RelativeError(y, y_eval), 1e-12) << f.name() << ": Jacobian's y differs from Evaluate";
  EXPECT_LT(RelativeError(J, FdJacobian(f, x)), kFdTolerance) << f.name() << ": Jacobian vs finite differences";
  f.Hessian(x.data(), w.data(), H.data());
  std::vector<double> Ht(H.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Ht[i + j * n] = H[j + i * n];
  EXPECT_LT(RelativeError(H, Ht), 1e-14) << f.name() << ": Hessian not symmetric";
  EXPECT_LT(RelativeError(H, FdHessian(f, x, w, hessian_step)), kFdTolerance)
      << f.name() << ": Hessian vs finite differences";
}

/// Every constraint and cost of `problem` at kPoints random points near x0; returns the
/// block kinds seen (names up to the first '[' or '.').
/// hessian_step: the relative step of the Hessian's central differences.
std::set<std::string> CheckProblem(const Problem& problem, const VectorXd& x0, unsigned seed,
                                   double hessian_step = 1e-5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::set<std::string> kinds;
  auto check = [&](const LocalFunction& f) {
    kinds.insert(f.name().substr(0, f.name().find_first_of("[.")));
    for (int p = 0; p < kPoints; ++p) {
      std::vector<double> x(f.cols());
      for (int i = 0; i < f.cols(); ++i) x[i] = x0[f.vars()[i]] + 0.1 * u(rng);
      CheckAgainstFiniteDifferences(f, x, rng, hessian_step);
    }
  };
  for (const auto& c : problem.constraints()) check(*c.function);
  for (const auto& c : problem.costs()) check(*c);
  return kinds;
}

std::shared_ptr<PlanarHopper> Hopper() { return std::make_shared<PlanarHopper>(PlanarHopper::Parameters{}); }

/// Three knots of the hopper moving onto a step with rounded edges, every cost term on.
CitoSpec HopperSpec(FrictionModel friction) {
  CitoSpec s;
  s.model = "planar_hopper";
  s.steps = 3;
  s.dt = 0.05;
  s.mu = 0.8;
  s.friction = friction;
  s.terrain = Terrain({{0.15, 2.0, 0.1}}, 0.05);  // the feet of the guess cross the edge
  s.q_initial = (VectorXd(5) << 0.0, 0.55, 0.0, 0.0, 0.55).finished();
  s.v_initial = (VectorXd(5) << 0.0, 0.0, kNan, 0.0, 0.0).finished();
  s.q_final = (VectorXd(5) << 0.3, 0.65, 0.0, 0.0, 0.55).finished();
  s.v_final = VectorXd::Zero(5);
  s.final_tolerance = 1e-2;
  s.final_contact_x = {{0.2, 0.4}};
  s.weights.effort = Eigen::Vector2d(1e-2, 1e-4);
  s.weights.goal = 1.0;
  s.weights.q_goal = (VectorXd(5) << 0.3, kNan, 0.0, kNan, kNan).finished();
  s.weights.force_rate = 1e-2;
  s.weights.launch = 1e-3;
  return s;
}

/// Three knots of the biped stepping towards a rounded step, two contacts and four collision
/// points, with the variational integrator, swept rows, no slip and a touchdown-speed limit.
CitoSpec BipedSpec() {
  CitoSpec s;
  s.model = "planar_biped";
  s.steps = 3;
  s.dt = 0.05;
  s.mu = 0.8;
  s.terrain = Terrain({{0.2, 2.0, 0.05}}, 0.03);  // the front foot of the guess crosses the edge
  s.integrator = Integrator::kVariationalMidpoint;
  s.swept_samples = 1;
  s.no_slip = true;
  s.max_touchdown_speed = 1.0;
  s.swing_clearance = 0.03;
  s.q_initial = (VectorXd(7) << 0.0, 0.8, 0.0, -0.5368, 0.6736, -0.1368, 0.6736).finished();
  s.v_initial = VectorXd::Zero(7);
  s.q_final = (VectorXd(7) << 0.2, 0.85, 0.05, -0.1368, 0.6736, -0.5368, 0.6736).finished();
  s.v_final = VectorXd::Zero(7);
  s.final_tolerance = 1e-2;
  s.weights.effort = Eigen::Vector4d(1e-3, 1e-3, 1e-3, 1e-3);
  s.weights.force_rate = 1e-2;
  return s;
}

/// The thrown ball: no inputs, free initial velocity (launch cost), flat ground.
CitoSpec BallSpec() {
  CitoSpec s;
  s.model = "bouncing_ball";
  s.steps = 3;
  s.dt = 0.05;
  s.q_initial = Eigen::Vector2d(0.0, 0.5);
  s.v_initial = Eigen::Vector2d(kNan, kNan);
  s.q_final = Eigen::Vector2d(0.5, 0.1);
  s.v_final = Eigen::Vector2d(kNan, kNan);
  s.weights.launch = 1e-2;
  s.weights.force_rate = 1e-2;
  return s;
}

TEST(HessianBlocks, HopperConeBlocksMatchFiniteDifferences) {
  const CitoTranscription tr(Hopper(), HopperSpec(FrictionModel::kCone));
  const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 1);
  for (const char* k : {"TimeSteppingDynamics", "SemiImplicitEuler", "phi", "FrictionCone+", "FrictionCone-",
                        "MaximumDissipation+", "MaximumDissipation-", "FinalFoothold", "Effort", "GoalTracking",
                        "LaunchEffort", "FrictionMultiplierRegularization", "ForceRateSmoothing"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
}

// The single-rigid-body quadruped's blocks (quadruped_blocks.h): three steps towards a box with
// rounded edges that the guess's front feet cross, with the smooth cone and with the pyramid.
TEST(HessianBlocks, QuadrupedBlocksMatchFiniteDifferences) {
  QuadrupedSpec spec;
  spec.steps = 3;
  spec.terrain = Terrain3d({TerrainBox3d{0.4, 2.0, -0.5, 0.5, 0.05}}, 0.03);
  spec.base_final = Eigen::Vector3d(0.3, 0.05, 0.5);
  spec.theta_final = Eigen::Vector3d(0.05, -0.1, 0.2);
  spec.chord_points = 2;        // ChordGap3d
  spec.foothold_margin = 0.05;  // FootholdDistance, near the box's edge that the feet cross
  for (FrictionModel friction : {FrictionModel::kCone, FrictionModel::kPyramid}) {
    spec.friction = friction;
    const QuadrupedTranscription tr(spec);
    const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 11);
    for (const char* k : {"LinearMomentum", "ContactTorque", "AngularMomentum", "PositionStep", "OrientationStep",
                          "KinematicBox", "FootStep", "phi", "lambda_n", "SlipSpeed", "TouchdownSpeed",
                          "SwingClearance", "ContactConditions", "ForceRate", "FootSpeed", "AngularVelocity",
                          "ContactMultiplierRegularization", "FrictionCone", "Force", "ChordGap", "FootholdDistance"})
      EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
    EXPECT_EQ(kinds.count("FrictionDisc"), friction == FrictionModel::kCone ? 1u : 0u);
  }
  // A given gait (59.9): a stance's slip is an equality row (StanceSlip); each pair of feet
  // swings once.
  spec.friction = FrictionModel::kCone;
  spec.contact_schedule = {{true, false, true}, {true, true, false}, {true, true, false}, {true, false, true}};
  const QuadrupedTranscription given(spec);
  const std::set<std::string> kinds = CheckProblem(given.mpcc().nlp(), given.InitialGuess(), 13);
  for (const char* k : {"StanceSlip", "SlipSpeed", "FootholdDistance", "OrientationStep", "KinematicBox"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
}

// The variational integrator's blocks (their Hessian takes L's third derivatives by a
// difference of exact Hessians), the tunnelling rows and the variational final velocity.
TEST(HessianBlocks, HopperVariationalAndSweptBlocksMatchFiniteDifferences) {
  CitoSpec spec = HopperSpec(FrictionModel::kCone);
  spec.integrator = Integrator::kVariationalMidpoint;
  spec.swept_samples = 1;
  const CitoTranscription tr(Hopper(), spec);
  const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 5);
  for (const char* k : {"DiscreteEulerLagrange", "SweptDistance", "CollisionDistance", "FinalVelocity", "phi",
                        "PostImpulseVelocity", "PostImpulsePath"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
  EXPECT_FALSE(kinds.count("TimeSteppingDynamics"));
  spec.linear_inputs = true;  // inputs linear between knots: u_{k+1} joins the blocks
  const CitoTranscription linear(Hopper(), spec);
  EXPECT_TRUE(CheckProblem(linear.mpcc().nlp(), linear.InitialGuess(), 8).count("DiscreteEulerLagrange"));
}

TEST(HessianBlocks, HopperNoSlipAndTouchdownBlocksMatchFiniteDifferences) {
  for (FrictionModel friction : {FrictionModel::kCone, FrictionModel::kPyramid}) {
    CitoSpec spec = HopperSpec(friction);
    spec.no_slip = true;
    spec.max_touchdown_speed = 1.0;
    const CitoTranscription tr(Hopper(), spec);
    const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 7);
    for (const char* k : {"TouchdownSpeed", "ContactConditions", "SlipSpeed+", "SlipSpeed-", "FrictionCone"})
      EXPECT_TRUE(kinds.count(k) || (friction == FrictionModel::kCone && std::string(k) == "FrictionCone"))
          << "no " << k << " block checked";
    EXPECT_FALSE(kinds.count("MaximumDissipation+"));
  }
}

// The biped runs on the jet paths (VisitJetModel) like the hopper: every block of its
// transcription against finite differences of its own Jacobian.
TEST(HessianBlocks, BipedBlocksMatchFiniteDifferences) {
  const CitoTranscription tr(std::make_shared<PlanarBiped>(PlanarBiped::Parameters{}), BipedSpec());
  // SwingClearance's d^2 / (d^2 + delta^2) with delta = 0.5 m/s * 0.05 s = 2.5 cm curves enough that
  // the default 1e-5 central difference of its Hessian is off by 6e-6 relative; the error falls
  // as the step squared (5.3e-5 at 3e-5), so the exact Hessian is checked at 3e-6.
  const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 9, 3e-6);
  for (const char* k : {"DiscreteEulerLagrange", "SweptDistance", "CollisionDistance", "phi", "PostImpulseVelocity",
                        "PostImpulsePath", "TouchdownSpeed", "ContactConditions", "SwingClearance", "Effort",
                        "ForceRateSmoothing"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
}

TEST(HessianBlocks, BallVariationalBlocksMatchFiniteDifferences) {
  CitoSpec spec = BallSpec();
  spec.integrator = Integrator::kVariationalMidpoint;
  spec.v_final = Eigen::Vector2d(0.0, 0.0);
  const CitoTranscription tr(std::make_shared<BouncingBall>(BouncingBall::Parameters{}), spec);
  const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 6);
  for (const char* k : {"DiscreteEulerLagrange", "FinalVelocity"}) EXPECT_TRUE(kinds.count(k)) << "no " << k;
}

TEST(HessianBlocks, HopperPyramidBlocksMatchFiniteDifferences) {
  const CitoTranscription tr(Hopper(), HopperSpec(FrictionModel::kPyramid));
  const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 2);
  for (const char* k : {"PolyhedralFriction", "Sliding+", "Sliding-", "FrictionCone"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
}

TEST(HessianBlocks, BallBlocksMatchFiniteDifferences) {
  const CitoTranscription tr(std::make_shared<BouncingBall>(BouncingBall::Parameters{}), BallSpec());
  const std::set<std::string> kinds = CheckProblem(tr.mpcc().nlp(), tr.InitialGuess(), 3);
  for (const char* k : {"TimeSteppingDynamics", "SemiImplicitEuler", "phi", "MaximumDissipation+", "LaunchEffort"})
    EXPECT_TRUE(kinds.count(k)) << "no " << k << " block checked";
}

/// Records the NLP a strategy hands to the solver (with its complementarity rows or costs)
/// and cancels the homotopy.
class CapturingSolver final : public NlpSolver {
 public:
  std::string name() const override { return "capture"; }
  SolveResult Solve(const Problem& problem, const PrimalDual& start, const SolverOptions&,
                    const ProgressCallback&) override {
    captured = std::make_unique<Problem>(problem);
    SolveResult r;
    r.message = "cancelled";
    r.solution = start;
    return r;
  }
  std::unique_ptr<Problem> captured;
};

TEST(HessianBlocks, ComplementarityBlocksMatchFiniteDifferences) {
  const CitoTranscription tr(Hopper(), HopperSpec(FrictionModel::kCone));
  PrimalDual start;
  start.x = tr.InitialGuess();
  const std::pair<ComplementarityMethod, const char*> methods[] = {
      {ComplementarityMethod::kRelaxation, "relaxed"},
      {ComplementarityMethod::kFischerBurmeister, "fischer_burmeister"},
      {ComplementarityMethod::kAugmentedLagrangian, "augmented_lagrangian"}};
  for (const auto& [method, suffix] : methods) {
    CapturingSolver solver;
    MakeStrategy(method, ContinuationOptions{})->Solve(tr.mpcc(), solver, start, SolverOptions{});
    ASSERT_NE(solver.captured, nullptr) << suffix;
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int checked = 0;
    auto check = [&](const LocalFunction& f) {
      if (f.name().find(suffix) == std::string::npos) return;
      std::vector<double> x(f.cols());
      for (int i = 0; i < f.cols(); ++i) x[i] = start.x[f.vars()[i]] + 0.1 * u(rng);
      CheckAgainstFiniteDifferences(f, x, rng);
      ++checked;
    };
    for (const auto& c : solver.captured->constraints()) check(*c.function);
    for (const auto& c : solver.captured->costs()) check(*c);
    EXPECT_EQ(checked, static_cast<int>(tr.mpcc().pairs().size())) << suffix;
  }
}

// ---------------------------------------------------------------------------------------
// Fast paths vs the plain dense AD of the functor over all its local variables.

/// y, J by AD1 and H = sum_r w_r y_r'' by forward-over-forward AD2, seeded on all n locals.
template <class F>
void DenseAD(const F& f, int m, int n, const std::vector<double>& x, const std::vector<double>& w,
             std::vector<double>& y, std::vector<double>& J, std::vector<double>& H) {
  std::vector<AD1> x1(n), y1(m);
  for (int i = 0; i < n; ++i) x1[i] = AD1(x[i], n, i);
  f(x1.data(), y1.data());
  y.assign(m, 0.0);
  J.assign(static_cast<size_t>(m) * n, 0.0);
  for (int r = 0; r < m; ++r) {
    y[r] = y1[r].value();
    for (int c = 0; c < y1[r].derivatives().size(); ++c) J[r + c * m] = y1[r].derivatives()[c];
  }
  std::vector<AD2> x2(n), y2(m);
  for (int i = 0; i < n; ++i) {
    DerivativeVector2 d(n);
    for (int j = 0; j < n; ++j) d(j) = AD1(i == j ? 1.0 : 0.0, DerivativeVector::Zero(n));
    x2[i] = AD2(AD1(x[i], n, i), d);
  }
  f(x2.data(), y2.data());
  H.assign(static_cast<size_t>(n) * n, 0.0);
  for (int r = 0; r < m; ++r)
    for (int i = 0; i < y2[r].derivatives().size(); ++i)
      for (int j = 0; j < y2[r].derivatives()[i].derivatives().size(); ++j)
        H[i + j * n] += w[r] * y2[r].derivatives()[i].derivatives()[j];
}

/// AutoDiffFunction<F> (whichever path it takes) vs DenseAD at random points; prints the
/// largest absolute differences.
template <class F>
void CheckAgainstDenseAD(const std::string& name, const F& f, int m, int n, unsigned seed) {
  std::vector<int> vars(n);
  for (int i = 0; i < n; ++i) vars[i] = i;
  const AutoDiffFunction<F> block(name, m, vars, f);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double dy = 0.0, dJ = 0.0, dH = 0.0;
  for (int p = 0; p < 5; ++p) {
    std::vector<double> x(n), w(m), y(m), J(static_cast<size_t>(m) * n), H(static_cast<size_t>(n) * n);
    for (double& e : x) e = u(rng);
    for (double& e : w) e = u(rng);
    std::vector<double> y_ref, J_ref, H_ref;
    DenseAD(f, m, n, x, w, y_ref, J_ref, H_ref);
    block.Jacobian(x.data(), y.data(), J.data());
    block.Hessian(x.data(), w.data(), H.data());
    EXPECT_LT(RelativeError(y, y_ref), kDenseTolerance) << name;
    EXPECT_LT(RelativeError(J, J_ref), kDenseTolerance) << name;
    EXPECT_LT(RelativeError(H, H_ref), kDenseTolerance) << name;
    for (int k = 0; k < m; ++k) dy = std::max(dy, std::abs(y[k] - y_ref[k]));
    for (size_t k = 0; k < J.size(); ++k) dJ = std::max(dJ, std::abs(J[k] - J_ref[k]));
    for (size_t k = 0; k < H.size(); ++k) dH = std::max(dH, std::abs(H[k] - H_ref[k]));
  }
  std::printf("  %-32s max |dy| %.1e  max |dJ| %.1e  max |dH| %.1e\n", name.c_str(), dy, dJ, dH);
}

TEST(HessianBlocks, FastPathsMatchDenseAD) {
  const auto hopper = Hopper();
  const BouncingBall ball(BouncingBall::Parameters{});
  const Terrain flat, step({{-0.2, 2.0, 0.1}}, 0.05);
  for (const Terrain* t : {&flat, &step}) {
    const std::string on = t == &flat ? " (flat)" : " (step)";
    CheckAgainstDenseAD("hopper TimeSteppingDynamics" + on,
                        TimeSteppingDynamics{hopper.get(), t, hopper->InputMatrix(), 0.05}, 5, 24, 11);
    CheckAgainstDenseAD("hopper SlidingVelocity" + on, SlidingVelocity{hopper.get(), t, 0, -1.0}, 1, 11, 12);
    CheckAgainstDenseAD("hopper ContactDistance" + on, ContactDistance{hopper.get(), t, 0}, 1, 5, 13);
    CheckAgainstDenseAD("ball TimeSteppingDynamics" + on, TimeSteppingDynamics{&ball, t, ball.InputMatrix(), 0.05},
                        2, 10, 14);
    CheckAgainstDenseAD("ball SlidingVelocity" + on, SlidingVelocity{&ball, t, 0, 1.0}, 1, 5, 15);
    CheckAgainstDenseAD("hopper SlipDisplacement" + on, SlipDisplacement{hopper.get(), t, 0, -1.0, 0.05}, 1, 11, 21);
    CheckAgainstDenseAD("ball SlipDisplacement" + on, SlipDisplacement{&ball, t, 0, 1.0, 0.02}, 1, 5, 22);
  }
  CheckAgainstDenseAD("hopper ContactAbscissa", ContactAbscissa{hopper.get(), 0}, 1, 5, 16);
  CheckAgainstDenseAD("SemiImplicitEuler", SemiImplicitEuler{5, 0.05}, 5, 15, 17);
  CheckAgainstDenseAD("LinearForm", LinearForm{Eigen::Vector3d(0.8, -1.0, 1.0)}, 1, 3, 18);
  CheckAgainstDenseAD("WeightedSquares", WeightedSquares{Eigen::Vector3d(0.3, 0.5, 2.0), Eigen::Vector3d(0.1, -0.2, 0.4)},
                      1, 3, 19);
  CheckAgainstDenseAD("ImpulseRate", ImpulseRate{2, 0.01}, 1, 4, 20);
}

/// The elementary functions of the jets that nested AD2 supports too (its pow and abs do not compile).
struct ElementaryFunctions {
  template <class T>
  void operator()(const T* x, T* y) const {
    using std::acos, std::asin, std::atan2, std::cos, std::cosh, std::exp, std::log, std::sin, std::sinh,
        std::sqrt, std::tan, std::tanh;
    y[0] = sqrt(x[0] * x[0] + 1.0) * exp(x[1]) / (2.0 + sin(x[2])) - 1.0 / (3.0 + x[1]);
    y[1] = log(3.0 + x[0]) - cos(x[0] * x[2]) + tan(0.5 * x[1]);
    y[2] = asin(0.5 * x[0]) + acos(0.4 * x[1]) + atan2(x[0], x[1] + 2.0) + atan2(x[2] + 2.0, x[0]);
    y[3] = sinh(x[0]) * cosh(x[1]) + tanh(x[2]) + (x[0] - x[1]) / (x[2] + 3.0);
    T m = x[0];
    m -= 0.5 * x[1];
    m *= x[2];
    m /= 2.0 + x[1];
    y[4] = m + (x[0] < x[1] ? T(x[0] * x[1]) : T(x[1] - x[2]));
  }
};

TEST(HessianBlocks, JetElementaryFunctionsMatchDenseAD) {
  CheckAgainstDenseAD("ElementaryFunctions", ElementaryFunctions{}, 5, 3, 21);
}

/// ElementaryFunctions with kMaxVars: only the jet sizes up to 4 are compiled for it.
struct BoundedElementaryFunctions : ElementaryFunctions {
  static constexpr int kMaxVars = 3;
};

TEST(HessianBlocks, BoundedFunctorMatchesDenseADAndRefusesMoreVariables) {
  static_assert(MaxLocalVars<BoundedElementaryFunctions>() == 3 && MaxLocalVars<ElementaryFunctions>() == kMaxLocalVars);
  CheckAgainstDenseAD("BoundedElementaryFunctions", BoundedElementaryFunctions{}, 5, 3, 23);
  try {
    MakeAutoDiff("four", 5, {0, 1, 2, 3}, BoundedElementaryFunctions{});
    ADD_FAILURE() << "a block with more variables than kMaxVars was made";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "four: 4 local variables, at most 3 (its functor's kMaxVars)");
  }
}

// pow, abs, min and max against equivalent expressions, all with jets.
TEST(HessianBlocks, JetPowAbsMinMaxMatchEquivalentExpressions) {
  const double x[2] = {1.7, 0.4}, w[1] = {1.0};
  auto same = [&](auto f, auto g) {
    double yf[1], yg[1], Jf[2], Jg[2], Hf[4], Hg[4];
    JetJacobian<2>(f, 2, 1, x, yf, Jf);
    JetJacobian<2>(g, 2, 1, x, yg, Jg);
    JetHessian<2>(f, 2, 1, x, w, Hf);
    JetHessian<2>(g, 2, 1, x, w, Hg);
    EXPECT_NEAR(yf[0], yg[0], 1e-13);
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(Jf[k], Jg[k], 1e-13);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(Hf[k], Hg[k], 1e-12);
  };
  same([](const auto* v, auto* y) { y[0] = pow(v[0] + v[1], 2.5); },
       [](const auto* v, auto* y) { y[0] = exp(2.5 * log(v[0] + v[1])); });
  same([](const auto* v, auto* y) { y[0] = abs(v[1] * v[1] - v[0]); },
       [](const auto* v, auto* y) { y[0] = v[0] - v[1] * v[1]; });
  same([](const auto* v, auto* y) { y[0] = min(v[0] * v[1], v[0]) + max(v[0] * v[1], v[0]); },
       [](const auto* v, auto* y) { y[0] = v[0] * v[1] + v[0]; });
}

}  // namespace
}  // namespace footfall::cito
