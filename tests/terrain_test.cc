/// @file terrain_test.cc
/// @brief The terrain's exact signed distance and normal (terrain/terrain.h) against
/// hand-computed answers on every feature, its derivatives against finite differences on
/// every branch, and today's platform-edge step rebuilt from a stored plan of the previous
/// model (tests/fixtures): beside the wall the impulse can no longer push the hopper up.
#include <gtest/gtest.h>

#include <cmath>

#include "footfall/cito/models/bouncing_ball.h"
#include "footfall/cito/nlp/autodiff.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/terrain/contact_geometry.h"
#include "footfall/cito/transcription/cito_blocks.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"

using namespace footfall::cito;

namespace {

// hopper_platform's terrain: a 0.5 m platform from x = 0.6 m, edges rounded with r = 1 cm.
Terrain Platform() { return Terrain({TerrainBox{0.6, 3.0, 0.5}}, 0.01); }

struct Case {
  const char* where;
  double x, z;
  double distance, nx, nz;
  int feature;
};

}  // namespace

TEST(Terrain, DistanceAndNormalOfEveryFeature) {
  const Terrain t = Platform();
  const double corner = std::hypot(0.04, 0.05);  // from (0.57, 0.54) to the edge's centre (0.61, 0.49)
  const Case cases[] = {
      {"ground", 0.2, 0.3, 0.3, 0.0, 1.0, Terrain::kGround},
      // The case: 5 cm in front of the wall used to read phi = 0.15-0.29 m.
      {"in front of the wall", 0.55, 0.25, 0.05, -1.0, 0.0, 0},
      {"above the top face", 1.0, 0.7, 0.2, 0.0, 1.0, 0},
      {"beyond the far wall", 3.1, 0.3, 0.1, 1.0, 0.0, 0},
      {"around the rounded edge", 0.57, 0.54, corner - 0.01, -0.04 / corner, 0.05 / corner, 0},
      {"inside, below the top", 1.0, 0.45, -0.05, 0.0, 1.0, 0},
      {"inside, behind the wall", 0.62, 0.2, -0.02, -1.0, 0.0, 0},
      {"concave corner, nearer the ground", 0.55, 0.03, 0.03, 0.0, 1.0, Terrain::kGround},
      {"concave corner, nearer the wall", 0.58, 0.04, 0.02, -1.0, 0.0, 0},
  };
  for (const Case& c : cases) {
    double nx, nz;
    int feature;
    EXPECT_NEAR(t.Distance(c.x, c.z, &nx, &nz, &feature), c.distance, 1e-12) << c.where;
    EXPECT_NEAR(nx, c.nx, 1e-12) << c.where;
    EXPECT_NEAR(nz, c.nz, 1e-12) << c.where;
    EXPECT_EQ(feature, c.feature) << c.where;
  }
  // Top surface (pictures, features): flat top, rounded edge, ground beside it.
  EXPECT_DOUBLE_EQ(t.Height(1.0), 0.5);
  EXPECT_NEAR(t.Height(0.605), 0.49 + std::sqrt(0.01 * 0.01 - 0.005 * 0.005), 1e-12);
  EXPECT_DOUBLE_EQ(t.Height(0.5), 0.0);
}

// The distance is continuous everywhere and C^1 outside the box: across the edge region's
// borders the normal does not jump.
TEST(Terrain, NormalIsContinuousAroundTheEdge) {
  const Terrain t = Platform();
  const double r = 0.03;  // a circle around the edge, outside the box
  double prev_nx = 0, prev_nz = 0;
  for (int i = 0; i <= 400; ++i) {
    const double a = 0.5 * M_PI * i / 400.0;  // from beside the wall (-x) round the edge to above it
    double nx, nz;
    t.Distance(0.61 - (0.01 + r) * std::cos(a), 0.49 + (0.01 + r) * std::sin(a), &nx, &nz);
    if (i > 0) {
      EXPECT_LT(std::hypot(nx - prev_nx, nz - prev_nz), 0.02) << "at " << i;
    }
    prev_nx = nx;
    prev_nz = nz;
  }
}

// Jets (the NLP's derivatives) against central differences of the double evaluation, on
// every branch: ground, wall, face, edge, inside.
TEST(Terrain, DerivativesMatchFiniteDifferences) {
  const Terrain t = Platform();
  using J2 = Jet<2, 2>;
  const double points[][2] = {{0.2, 0.3}, {0.55, 0.25}, {1.0, 0.7}, {0.57, 0.54}, {0.6, 0.515}, {1.0, 0.45}};
  for (const auto& p : points) {
    const J2 x = J2::Variable(p[0], 0), z = J2::Variable(p[1], 1);
    J2 nx, nz;
    const J2 d = t.Distance(x, z, &nx, &nz);
    const double h = 1e-6;
    auto fd = [&](auto f, int var) {
      const double e0 = var == 0 ? h : 0.0, e1 = var == 1 ? h : 0.0;
      return (f(p[0] + e0, p[1] + e1) - f(p[0] - e0, p[1] - e1)) / (2 * h);
    };
    auto dist = [&](double a, double b) { return t.Distance(a, b); };
    auto normal_x = [&](double a, double b) {
      double n0, n1;
      t.Distance(a, b, &n0, &n1);
      return n0;
    };
    for (int v = 0; v < 2; ++v) {
      EXPECT_NEAR(d.grad[v], fd(dist, v), 1e-7) << p[0] << "," << p[1];
      EXPECT_NEAR(nx.grad[v], fd(normal_x, v), 1e-5) << p[0] << "," << p[1];
    }
    // The gradient of the distance is the normal (a distance function).
    EXPECT_NEAR(d.grad[0], nx.value, 1e-12);
    EXPECT_NEAR(d.grad[1], nz.value, 1e-12);
    // Second derivatives (the curvature: 1/rho around the edge, none on faces) against
    // differences of the first-order jets' gradients.
    using J1 = Jet<2, 1>;
    for (int v = 0; v < 2; ++v) {
      auto grad = [&](double a, double b) {
        return t.Distance(J1::Variable(a, 0), J1::Variable(b, 1)).grad[v];
      };
      for (int w = 0; w < 2; ++w)
        EXPECT_NEAR(d.hess[J2::PackedIndex(std::min(v, w), std::max(v, w))], fd(grad, w), 1e-6)
            << p[0] << "," << p[1] << " d2/d" << v << "d" << w;
    }
  }
}

// The ball's gap is its centre's distance minus its radius: resting on the edge it rolls
// over it, and beside the wall its normal is horizontal.
TEST(Terrain, BallGapIsCentreDistanceMinusRadius) {
  const BouncingBall ball(BouncingBall::Parameters{});  // r = 0.1
  const Terrain t = Platform();
  const double q_side[2] = {0.45, 0.25};
  const ContactGeometry side = EvaluateContact(ball, t, q_side, 0);
  EXPECT_NEAR(side.phi, 0.05, 1e-12);
  EXPECT_NEAR(side.normal.x(), -1.0, 1e-12);
  EXPECT_NEAR(side.point.x(), 0.55, 1e-12);  // the ball's surface point towards the wall
  const double q_top[2] = {1.0, 0.6};
  EXPECT_NEAR(EvaluateContact(ball, t, q_top, 0).phi, 0.0, 1e-12);
}

// A foot pressing the side wall is pushed horizontally: the impulse's vertical part can only
// be friction along the wall, at most mu lambda_n; the NLP block puts the impulse in the frame
// at q_{k+1}, so the previous model's edge step (ground normal at q_k while the foot ends in
// the wall) no longer satisfies the dynamics.
TEST(Terrain, EdgeStepOfThePreviousModelIsRejected) {
  const ProblemDefinition def = LoadProblemFile(FOOTFALL_FIXTURES "/hopper_platform_euler.yaml");
  const Plan old_plan = ReadPlanFile(FOOTFALL_FIXTURES "/hopper_platform_euler_relax_2026-12.json");
  // The step: an upward impulse (old frame at q_k, on the ground) while the foot ends in the wall.
  int edge_step = -1;
  for (int k = 0; k + 1 < static_cast<int>(old_plan.trajectory.size()); ++k) {
    const ContactGeometry end = EvaluateContact(*def.model, def.spec.terrain, old_plan.trajectory[k + 1].q.data(), 0);
    if (old_plan.trajectory[k].lambda_n[0] > 1.0 && end.normal.x() < -0.99) edge_step = k;
  }
  ASSERT_GE(edge_step, 0) << "the fixture has no impulse at the wall";
  const Knot& a = old_plan.trajectory[edge_step];
  const ContactGeometry end = EvaluateContact(*def.model, def.spec.terrain, old_plan.trajectory[edge_step + 1].q.data(), 0);
  // The old model called this contact (phi ~ 0); the exact distance says the foot is 1.3 cm
  // inside the wall.
  EXPECT_LT(end.phi, -0.01);
  EXPECT_NEAR(old_plan.trajectory[edge_step + 1].phi[0], 0.0, 1e-6);
  // In the frame at q_{k+1} the normal impulse is horizontal, into -x.
  const Eigen::Vector2d impulse = end.normal * a.lambda_n[0] + end.tangent * a.lambda_t[0];
  EXPECT_NEAR((end.normal * a.lambda_n[0]).y(), 0.0, 1e-12);
  EXPECT_LT(impulse.x(), 0.0);
  // The independent check rejects the old plan: the dynamics no longer close and the foot
  // penetrates.
  const PlanCheck check = CheckPlan(old_plan, *def.model, def.spec);
  EXPECT_FALSE(check.valid);
  EXPECT_GT(check.dynamics_residual, 1.0);
  EXPECT_GT(check.penetration, 0.01);

  // The NLP block evaluates the same frame: at the old step its residual is as large.
  const auto& m = *def.model;
  const int nq = m.nq(), nu = m.nu();
  std::vector<double> x;
  auto append = [&](const Eigen::VectorXd& v) { x.insert(x.end(), v.data(), v.data() + v.size()); };
  append(a.q);
  append(a.v);
  append(old_plan.trajectory[edge_step + 1].v);
  append(a.u);
  append(a.lambda_n);
  append(a.lambda_t);
  append(old_plan.trajectory[edge_step + 1].q);
  ASSERT_EQ(static_cast<int>(x.size()), 4 * nq + nu + 2);
  const TimeSteppingDynamics dynamics{def.model.get(), &def.spec.terrain, m.InputMatrix(), def.spec.dt};
  std::vector<double> y(nq);
  dynamics(x.data(), y.data());
  double largest = 0.0;
  for (double e : y) largest = std::max(largest, std::abs(e));
  EXPECT_GT(largest, 1.0);
}

// Problem files: the edge radius and box geometry are checked where they are read.
TEST(Terrain, ProblemFileRejectsBadBoxes) {
  const std::string head =
      "model: bouncing_ball\nhorizon: {steps: 10, dt: 0.05}\ninitial: {q: [0, 1], v: [0, 0]}\n"
      "final: {q: [1, null], v: [0, 0]}\n";
  auto error_of = [&](const std::string& terrain) {
    try {
      ParseProblem(head + terrain);
    } catch (const ProblemError& e) {
      return e.field() + ": " + e.message();
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of("terrain: {edge_radius: 0}").find("terrain.edge_radius"), std::string::npos);
  EXPECT_NE(error_of("terrain: {edge_radius: 0.05, boxes: [{x_min: 0, x_max: 0.05, height: 1}]}")
                .find("terrain.boxes[0].x_max: the box must be at least 2 edge_radius wide"),
            std::string::npos);
  EXPECT_NE(error_of("terrain: {boxes: [{x_min: 0, x_max: 1, height: -0.2}]}").find("terrain.boxes[0].height"),
            std::string::npos);
  EXPECT_NE(error_of("terrain: {edge_width: 0.01}").find("unknown field"), std::string::npos);
  EXPECT_EQ(error_of("terrain: {boxes: [{x_min: 0, x_max: 1, height: 0.2}]}"), "accepted");
  // Without the ground: a box is needed, and its top may be at or below z = 0.
  EXPECT_EQ(error_of("terrain: {ground: false}"), "terrain.ground: false needs at least one box: there is nothing to stand on");
  EXPECT_EQ(error_of("terrain: {ground: sometimes, boxes: [{x_min: 0, x_max: 1, height: 0.2}]}"),
            "terrain.ground: expected true or false");
  EXPECT_EQ(error_of("terrain: {ground: false, boxes: [{x_min: 0, x_max: 1, height: -0.2}]}"), "accepted");
}

// Stepping stones (ground: false): the gaps between the boxes have no floor. Above a gap the
// distance is to the closer stone's rounded edge; deep in it, to the closer wall; the picture's
// and the features' height reads kGapDepth below the lowest top there.
TEST(Terrain, SteppingStonesHaveNoFloorBetweenThem) {
  const double r = 0.01;
  const Terrain stones({TerrainBox{-1.0, 0.4, 0.0}, TerrainBox{0.6, 2.0, 0.1}}, r, false);
  EXPECT_FALSE(stones.has_ground());
  double nx = 0, nz = 0;
  int feature = 0;
  // Above the gap, nearer the left stone's edge (inner corner at (0.39, -0.01)).
  double d = stones.Distance(0.45, 0.05, &nx, &nz, &feature);
  EXPECT_NEAR(d, std::hypot(0.06, 0.06) - r, 1e-12);
  EXPECT_EQ(feature, 0);
  EXPECT_NEAR(nx, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(nz, std::sqrt(0.5), 1e-12);
  // Half a metre down in the gap: the right stone's wall is closer (0.6 - 0.52), not a floor.
  d = stones.Distance(0.52, -0.5, &nx, &nz, &feature);
  EXPECT_NEAR(d, 0.08, 1e-12);
  EXPECT_EQ(feature, 1);
  EXPECT_EQ(nx, -1.0);
  EXPECT_EQ(nz, 0.0);
  // Far below everything there is still no floor: the distance is to the walls.
  EXPECT_NEAR(stones.Distance(0.5, -100.0), 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(stones.Height(0.5), 0.0 - Terrain::kGapDepth);
  EXPECT_DOUBLE_EQ(stones.Height(1.0), 0.1);
  EXPECT_DOUBLE_EQ(stones.Height(-0.5), 0.0);
  // With the ground the same point in the gap is 0.5 m inside it.
  const Terrain grounded({TerrainBox{-1.0, 0.4, 0.1}, TerrainBox{0.6, 2.0, 0.1}}, r);
  EXPECT_NEAR(grounded.Distance(0.52, -0.5), -0.5, 1e-12);
}

// No tunnelling (validation.cc, SweptPenetration): the swept check sees a foot or a leg pass
// through the terrain between knots, and not a standing foot that the robot turns about.
namespace {

// A plan of one step, inputs zero, impulse lambda_n over the step.
Plan OneStep(const ContactModel& m, const Eigen::VectorXd& qa, const Eigen::VectorXd& qb, double h, double lambda_n) {
  Plan plan;
  plan.model = m.name();
  plan.dt = h;
  plan.integrator = ToString(Integrator::kSemiImplicitEuler);
  plan.trajectory.resize(2);
  plan.trajectory[0].q = qa;
  plan.trajectory[1].q = qb;
  plan.trajectory[1].t = h;
  for (Knot& k : plan.trajectory) {
    k.v = (qb - qa) / h;
    k.u = Eigen::VectorXd::Zero(m.nu());
    k.lambda_n = Eigen::VectorXd::Constant(m.num_contacts(), lambda_n);
    k.lambda_t = Eigen::VectorXd::Zero(m.num_contacts());
  }
  return plan;
}

// The hopper standing on its foot at (foot_x, 0) with the leg turned by `lean` from vertical.
Eigen::VectorXd Standing(const ContactModel& m, double foot_x, double lean) {
  Eigen::VectorXd q(5);
  q << 0.0, 0.0, 0.0, lean, 0.55;
  double p[2];
  m.ContactPoint(q.data(), 0, p);
  q[0] = foot_x - p[0];
  q[1] = -p[1];
  return q;
}

}  // namespace

TEST(Terrain, SweptCheckTurnsAStandingFootAboutItsPoint) {
  ProblemDefinition hop = LoadProblemFile(FOOTFALL_FIXTURES "/hopper_hop_euler.yaml");
  hop.spec.steps = 1;
  const ContactModel& m = *hop.model;
  const double h = 0.05, weight = m.total_mass() * 9.81 * h;
  const Eigen::VectorXd a = Standing(m, 0.0, -0.25), b = Standing(m, 0.0, 0.25);
  ASSERT_NEAR(EvaluateContact(m, hop.spec.terrain, a.data(), 0).phi, 0.0, 1e-12);
  ASSERT_NEAR(EvaluateContact(m, hop.spec.terrain, b.data(), 0).phi, 0.0, 1e-12);
  // Linear in q the foot would dip by L (1 - cos(0.25)) = 1.7 cm at mid-step; the standing foot
  // is turned about instead, and nothing dips.
  EXPECT_LT(CheckPlan(OneStep(m, a, b, h, weight), m, hop.spec).swept_penetration, 1e-9);
  // A foot that is not on the ground at both knots is swept linearly in q: the same turn, ending
  // 1 mm up, dips.
  Eigen::VectorXd up = b;
  up[1] += 1e-3;
  EXPECT_NEAR(CheckPlan(OneStep(m, a, up, h, 0.0), m, hop.spec).swept_penetration, 0.55 * (1 - std::cos(0.25)), 2e-3);
}

TEST(Terrain, SweptCheckSeesAFootSlideOverACornerAndALegCutIt) {
  // The ball, on the ground at x = 0.4 at one knot and on the platform's top at x = 0.8 at the
  // next, pushed all the way: its chord passes 0.6 m, 0.3 m, 3 cm inside the platform's wall.
  const BouncingBall ball(BouncingBall::Parameters{});
  const double r = ball.contact_radius(0);
  CitoSpec spec;
  spec.steps = 1;
  spec.dt = 0.05;
  spec.terrain = Platform();
  const Plan slide = OneStep(ball, Eigen::Vector2d(0.4, r), Eigen::Vector2d(0.8, 0.5 + r), 0.05, 1.0);
  const double swept = CheckPlan(slide, ball, spec).swept_penetration;
  EXPECT_GT(swept, 0.05);
  EXPECT_FALSE(CheckPlan(slide, ball, spec).valid);
  // The Euler platform task's plan: its leg cuts the platform's corner between knots (4 cm).
  ProblemDefinition platform = LoadProblemFile(FOOTFALL_FIXTURES "/hopper_platform_euler.yaml");
  const Plan plan = SolveCito(platform);
  EXPECT_LE(plan.check.dynamics_residual, 1e-6);
  EXPECT_LE(plan.check.penetration, 1e-6);
  EXPECT_GT(plan.check.swept_penetration, 0.01);
  EXPECT_FALSE(plan.check.valid);
  EXPECT_EQ(plan.status, "infeasible");
}
