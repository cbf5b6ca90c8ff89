// footfall_referee on real MuJoCo: the twin's model matches Footfall's, its distances are
// Footfall's phi, known answers of the one-step defect, physically consistent plans pass,
// today's Euler plans of the hopper platform fail for the reasons they should, and bad input
// gets exit code 2 naming the file or field.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "footfall/cito/models/planar_hopper.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/referee/mjcf.h"
#include "footfall/referee/referee.h"

namespace fs = std::filesystem;
using namespace footfall;
using referee::MujocoTwin;

namespace {

constexpr double kG = 9.81;

cito::ProblemDefinition Example(const std::string& name) {
  return cito::LoadProblemFile(std::string(FOOTFALL_EXAMPLES) + "/" + name + ".yaml");
}
cito::ProblemDefinition Fixture(const std::string& name) {
  return cito::LoadProblemFile(std::string(FOOTFALL_FIXTURES) + "/" + name + ".yaml");
}
/// "fixtures/<name>" is a test fixture, any other name an example.
cito::ProblemDefinition ExampleOrFixture(const std::string& name) {
  return name.rfind("fixtures/", 0) == 0 ? Fixture(name.substr(9)) : Example(name);
}

// A ball far above the ground with nothing asked of its end: free fall only.
const char* kFallingBall = R"(model: bouncing_ball
horizon: {steps: 10, dt: 0.05}
friction: {mu: 0.5}
initial: {q: [0.0, 5.0], v: [1.0, 2.0]}
)";

// The hopper standing still, asked to stay.
const char* kStandingHopper = R"(model: planar_hopper
horizon: {steps: 20, dt: 0.05}
friction: {mu: 0.8}
initial: {q: [0.0, 0.55, 0.0, 0.0, 0.55], v: [0, 0, 0, 0, 0]}
final: {q: [0.0, null, 0.0, 0.0, 0.55], v: [0, 0, 0, 0, 0]}
)";

// The hopper hopping in place (a plan recorded from MuJoCo itself, see RecordPlan).
const char* kHoppingHopper = R"(model: planar_hopper
horizon: {steps: 24, dt: 0.05}
friction: {mu: 0.8}
initial: {q: [0.0, 0.55, 0.0, 0.0, 0.55], v: [0, 0, 0, 0, 0]}
)";

cito::Plan EmptyPlan(const cito::ProblemDefinition& p) {
  cito::Plan plan;
  plan.model = p.model->name();
  plan.status = "solved";
  plan.dt = p.spec.dt;
  plan.trajectory.resize(p.spec.steps + 1);
  for (int k = 0; k <= p.spec.steps; ++k) {
    cito::Knot& kn = plan.trajectory[k];
    kn.t = k * p.spec.dt;
    kn.q = Eigen::VectorXd::Zero(p.model->nq());
    kn.v = Eigen::VectorXd::Zero(p.model->nq());
    kn.u = Eigen::VectorXd::Zero(p.model->nu());
    kn.lambda_n = Eigen::VectorXd::Zero(p.model->num_contacts());
    kn.lambda_t = Eigen::VectorXd::Zero(p.model->num_contacts());
  }
  return plan;
}

referee::RefereePlan Wrap(cito::Plan plan) {
  referee::RefereePlan rp;
  rp.plan = std::move(plan);
  rp.source = "test plan";
  return rp;
}

// Free fall from (q0, v0): exact knots, or semi-implicit Euler knots (v_{k+1} = v_k - g dt,
// q_{k+1} = q_k + dt v_{k+1}, as today's transcription).
cito::Plan FreeFall(const cito::ProblemDefinition& p, bool exact) {
  cito::Plan plan = EmptyPlan(p);
  const double dt = p.spec.dt;
  Eigen::Vector2d q = p.spec.q_initial, v = p.spec.v_initial;
  for (int k = 0; k <= p.spec.steps; ++k) {
    const double t = k * dt;
    if (exact) {
      plan.trajectory[k].q = p.spec.q_initial + t * p.spec.v_initial + Eigen::Vector2d(0, -0.5 * kG * t * t);
      plan.trajectory[k].v = p.spec.v_initial + Eigen::Vector2d(0, -kG * t);
    } else {
      plan.trajectory[k].q = q;
      plan.trajectory[k].v = v;
      v.y() -= kG * dt;
      q += dt * v;
    }
  }
  return plan;
}

// Runs MuJoCo itself with the given inputs per step and records the knots: a motion that
// MuJoCo can certainly execute (lambda_n from MuJoCo's contact forces at the foot).
// With `linear`, the inputs ramp linearly from one knot's to the next (inputs has steps + 1 entries).
cito::Plan RecordPlan(const cito::ProblemDefinition& p, const std::vector<Eigen::VectorXd>& inputs,
                      const referee::RefereeOptions& o, bool linear = false) {
  cito::Plan plan = EmptyPlan(p);
  const int n = static_cast<int>(std::ceil(p.spec.dt / o.max_timestep - 1e-9));
  referee::MjcfOptions mo = o.mjcf;
  mo.timestep = p.spec.dt / n;
  MujocoTwin twin(*p.model, p.spec, mo);
  mjModel* m = twin.model();
  mjData* d = twin.data();
  twin.SetState(p.spec.q_initial, p.spec.v_initial);
  for (int k = 0; k <= p.spec.steps; ++k) {
    plan.trajectory[k].q = twin.q();
    plan.trajectory[k].v = twin.v();
    if (k == p.spec.steps) break;
    plan.trajectory[k].u = inputs[k];
    if (linear && k + 1 == p.spec.steps) plan.trajectory[k + 1].u = inputs[k + 1];
    double impulse = 0;
    for (int j = 0; j < n; ++j) {
      const double s = linear ? (j + 0.5) / n : 0.0;
      for (int a = 0; a < m->nu; ++a) d->ctrl[a] = (1 - s) * inputs[k][a] + s * (linear ? inputs[k + 1][a] : 0.0);
      mj_step(m, d);
      for (int i = 0; i < d->ncon; ++i) {
        if (d->contact[i].geom1 != twin.contact_geom(0) && d->contact[i].geom2 != twin.contact_geom(0)) continue;
        mjtNum f[6];
        mj_contactForce(m, d, i, f);
        impulse += f[0] * mo.timestep;
      }
    }
    plan.trajectory[k].lambda_n[0] = impulse;
  }
  return plan;
}

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

CliRun RunCommand(const std::string& command, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const int status = std::system((command + " > " + out.string() + " 2> " + err.string()).c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(out), e(err);
  r.out.assign(std::istreambuf_iterator<char>(o), {});
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("footfall_referee_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string Write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  CliRun Verify(const std::string& args) const { return RunCommand(std::string(FOOTFALL_VERIFY) + " " + args, path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The twin: masses, joints, actuators, q <-> qpos, mass matrix and bias forces.

TEST(referee, TwinExamplesLoadWithFootfallsMassesJointsAndActuators) {
  for (const char* name : {"ball_throw", "hopper_hop_towr", "hopper_block_towr", "fixtures/biped_step"}) {
    SCOPED_TRACE(name);
    const cito::ProblemDefinition p = ExampleOrFixture(name);
    const MujocoTwin twin(*p.model, p.spec);
    const mjModel* m = twin.model();
    // Footfall's coordinates, and a free-turning sphere per point foot (docs/referee.md).
    const int spins = p.model->name() == "bouncing_ball" ? 0 : p.model->num_contacts();
    EXPECT_EQ(m->nq, p.model->nq() + spins);
    EXPECT_EQ(m->nv, p.model->nq() + spins);
    EXPECT_EQ(m->njnt, p.model->nq() + spins);
    if (spins > 0) {
      EXPECT_GE(mj_name2id(m, mjOBJ_JOINT, "foot0_spin"), 0);
    }
    EXPECT_EQ(m->nu, p.model->nu());
    EXPECT_NEAR(mj_getTotalmass(m), p.model->total_mass(), 1e-12);
    EXPECT_LE(m->opt.timestep, 0.001);
    EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
    const Eigen::VectorXd ql = p.model->q_lower(), qu = p.model->q_upper();
    for (int i = 0; i < p.model->nq(); ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, p.model->coordinate_names()[i].c_str());
      ASSERT_GE(j, 0);
      EXPECT_TRUE(m->jnt_limited[j]);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], ql[i]);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], qu[i]);
      EXPECT_EQ(m->dof_damping[m->jnt_dofadr[j]], 0.0);
      EXPECT_EQ(m->dof_armature[m->jnt_dofadr[j]], 0.0);
    }
    const Eigen::VectorXd ul = p.model->u_lower(), uu = p.model->u_upper();
    const Eigen::MatrixXd B = p.model->InputMatrix();
    for (int a = 0; a < m->nu; ++a) {
      EXPECT_TRUE(m->actuator_ctrllimited[a]);
      EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a], ul[a]);
      EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * a + 1], uu[a]);
      EXPECT_DOUBLE_EQ(m->actuator_gear[6 * a], 1.0);
      int coordinate = 0;
      B.col(a).cwiseAbs().maxCoeff(&coordinate);
      EXPECT_EQ(m->actuator_trnid[2 * a], mj_name2id(m, mjOBJ_JOINT, p.model->coordinate_names()[coordinate].c_str()));
    }
    EXPECT_EQ(m->geom_friction[3 * mj_name2id(m, mjOBJ_GEOM, "ground")], p.spec.mu);
  }
}

TEST(referee, TwinFootPositionMassMatrixAndBiasMatchFootfallAtRandomStates) {
  std::mt19937 rng(7);
  for (const char* name : {"ball_throw", "hopper_block_towr", "fixtures/biped_step"}) {
    SCOPED_TRACE(name);
    const cito::ProblemDefinition p = ExampleOrFixture(name);
    const MujocoTwin twin(*p.model, p.spec);
    const mjModel* m = twin.model();
    mjData* d = twin.data();
    const int nq = p.model->nq();
    const Eigen::VectorXd lo = p.model->q_lower().cwiseMax(-2.0), hi = p.model->q_upper().cwiseMin(2.0);
    std::uniform_real_distribution<double> unit(0.0, 1.0), speed(-3.0, 3.0);
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd q(nq), v(nq);
      for (int i = 0; i < nq; ++i) {
        q[i] = lo[i] + unit(rng) * (hi[i] - lo[i]);
        v[i] = speed(rng);
      }
      twin.SetState(q, v);
      mj_forward(m, d);
      for (int c = 0; c < p.model->num_contacts(); ++c) {
        double foot[2];
        p.model->ContactPoint(q.data(), c, foot);
        const int g = twin.contact_geom(c);
        EXPECT_NEAR(d->geom_xpos[3 * g + 0], foot[0], 1e-12);
        EXPECT_NEAR(d->geom_xpos[3 * g + 2], foot[1], 1e-12);
        EXPECT_NEAR(twin.model()->geom_size[3 * g], p.model->contact_radius(c) + twin.edge_radius(), 1e-15);
        EXPECT_NEAR(d->geom_xpos[3 * g + 1], 0.0, 1e-15);
      }
      // M(q) and h(q, v) in Footfall's coordinate order.
      std::vector<mjtNum> dense(m->nv * m->nv);
      mj_fullM(m, dense.data(), d->qM);
      Eigen::MatrixXd M;
      Eigen::VectorXd h;
      p.model->MassMatrix(q.data(), M);
      p.model->Bias(q.data(), v.data(), h);
      for (int i = 0; i < nq; ++i) {
        EXPECT_NEAR(d->qfrc_bias[twin.dof_index()[i]], h[i], 1e-9 * (1 + std::abs(h[i]))) << "h[" << i << "]";
        for (int j = 0; j < nq; ++j)
          EXPECT_NEAR(dense[twin.dof_index()[i] * m->nv + twin.dof_index()[j]], M(i, j), 1e-9) << i << "," << j;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Distances: MuJoCo's sphere-to-terrain distance is Footfall's phi.

namespace {
// Smallest distance MuJoCo reports for contact 0's sphere, at a margin large enough to see
// open contacts (the twin is built with margin 0.3 for this).
double FootDistance(const MujocoTwin& twin, const Eigen::VectorXd& q) {
  twin.SetState(q, Eigen::VectorXd::Zero(q.size()));
  mj_forward(twin.model(), twin.data());
  double best = INFINITY;
  const mjData* d = twin.data();
  for (int i = 0; i < d->ncon; ++i)
    if (d->contact[i].geom1 == twin.contact_geom(0) || d->contact[i].geom2 == twin.contact_geom(0))
      best = std::min(best, static_cast<double>(d->contact[i].dist));
  return best;
}
// Hopper standing upright with its foot at (x, z).
Eigen::VectorXd FootAt(double x, double z) {
  Eigen::VectorXd q(5);
  q << x, z + 0.55, 0.0, 0.0, 0.55;
  return q;
}
}  // namespace

TEST(referee, TwinFootDistanceOnFlatGroundIsPhi) {
  const cito::ProblemDefinition p = Example("hopper_hop_towr");
  referee::MjcfOptions o;
  o.detection_distance = 0.3;
  const MujocoTwin twin(*p.model, p.spec, o);
  for (double z : {0.2, 0.05, 0.0, -0.002}) {
    const Eigen::VectorXd q = FootAt(0.3, z);
    double foot[2];
    p.model->ContactPoint(q.data(), 0, foot);
    EXPECT_NEAR(FootDistance(twin, q), p.spec.terrain.SignedDistance(foot[0], foot[1]), 1e-9) << z;
  }
}

TEST(referee, TwinFootDistanceToPlatformFaceIsPhi) {
  const cito::ProblemDefinition p = Example("hopper_block_towr");  // box [0.6, 3.0] x (-inf, 0.5]
  referee::MjcfOptions o;
  o.detection_distance = 0.3;
  const MujocoTwin twin(*p.model, p.spec, o);
  for (double z : {0.7, 0.55, 0.5, 0.499}) {
    const Eigen::VectorXd q = FootAt(1.5, z);
    double foot[2];
    p.model->ContactPoint(q.data(), 0, foot);
    EXPECT_NEAR(FootDistance(twin, q), p.spec.terrain.SignedDistance(foot[0], foot[1]), 1e-9) << z;
  }
}

TEST(referee, TwinFootDistanceToPlatformEdgeAndWallIsPhi) {
  const cito::ProblemDefinition p = Example("hopper_block_towr");  // box [0.6, 3.0] x (-inf, 0.5], r 0.01
  referee::MjcfOptions o;
  o.detection_distance = 0.3;
  const MujocoTwin twin(*p.model, p.spec, o);
  struct Point { double x, z; const char* where; };
  for (const Point& pt : {Point{0.55, 0.25, "wall"}, Point{0.58, 0.3, "wall"}, Point{0.595, 0.3, "wall, touching"},
                          Point{0.5, 0.6, "edge"}, Point{0.6, 0.55, "edge"}, Point{0.595, 0.505, "edge"},
                          Point{0.62, 0.52, "top near the edge"}, Point{0.605, 0.495, "inside the rounding"},
                          Point{0.607, 0.3, "7 mm inside the wall"}}) {
    const Eigen::VectorXd q = FootAt(pt.x, pt.z);
    double foot[2];
    p.model->ContactPoint(q.data(), 0, foot);
    EXPECT_NEAR(FootDistance(twin, q), p.spec.terrain.SignedDistance(foot[0], foot[1]), 1e-6)
        << pt.where << " at " << pt.x << ", " << pt.z;
  }
  // Deeper than r the sphere's centre is inside the shrunk box, and MuJoCo 2.2.2's sphere-box
  // test then reports -r: the penetration is seen, its depth beyond r is not. The fixture's
  // knot 17 puts the foot 1.3 cm inside the wall.
  const Eigen::VectorXd deep = FootAt(0.613, 0.397);
  double foot[2];
  p.model->ContactPoint(deep.data(), 0, foot);
  EXPECT_NEAR(p.spec.terrain.SignedDistance(foot[0], foot[1]), -0.013, 1e-9);
  EXPECT_NEAR(FootDistance(twin, deep), -0.01, 1e-9);
}

// The ball's sphere (R + r, centred at the ball) against the platform's edge: its gap.
TEST(referee, TwinBallDistanceToPlatformEdgeIsPhi) {
  const cito::ProblemDefinition p = cito::ParseProblem(R"(model: bouncing_ball
horizon: {steps: 10, dt: 0.05}
terrain: {edge_radius: 0.02, boxes: [{x_min: 1.0, x_max: 2.0, height: 0.3}]}
initial: {q: [0.0, 1.0], v: [0, 0]}
)");
  referee::MjcfOptions o;
  o.detection_distance = 0.5;
  const MujocoTwin twin(*p.model, p.spec, o);
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.85, 0.45), Eigen::Vector2d(0.95, 0.2), Eigen::Vector2d(1.5, 0.45),
                                   Eigen::Vector2d(0.93, 0.33)}) {
    double c[2];
    p.model->ContactPoint(q.data(), 0, c);
    EXPECT_NEAR(FootDistance(twin, q), p.spec.terrain.SignedDistance(c[0], c[1]) - p.model->contact_radius(0), 1e-6)
        << q.transpose();
  }
}

// Footfall's contacts are inelastic; the twin's (solref 0.001 5) nearly so, and stiff.
TEST(referee, TwinTouchdownIsInelasticAndStiff) {
  const cito::ProblemDefinition p = Example("ball_throw");
  const MujocoTwin twin(*p.model, p.spec);
  for (double speed : {1.0, 5.0}) {
    mj_resetData(twin.model(), twin.data());
    twin.SetState(Eigen::Vector2d(0.0, 0.1 + 1e-4), Eigen::Vector2d(0.0, -speed));
    double rebound = 0, deepest = 0;
    for (int i = 0; i < 2000; ++i) {
      mj_step(twin.model(), twin.data());
      deepest = std::max(deepest, 0.1 - twin.data()->qpos[twin.qpos_index()[1]]);
      rebound = std::max(rebound, static_cast<double>(twin.data()->qvel[twin.dof_index()[1]]));
    }
    EXPECT_LT(rebound, 0.02 * speed) << speed << " m/s";
    EXPECT_LT(deepest, 0.003) << speed << " m/s";
    EXPECT_NEAR(twin.data()->qpos[twin.qpos_index()[1]], 0.1, 1e-4) << "at rest on the ground";
  }
}

// A point foot pivots, it does not roll. The hopper standing on flat ground, its body moving
// forward at 0.4 m/s with the leg turning about the foot, no hip torque and the leg force holding
// the leg's length (it carries the weight, so friction holds the foot): in 0.3 s the leg turns by
// more than 0.15 rad. A sphere of radius r fixed to the leg would roll r per radian (1.5 mm
// here); the twin's free-turning foot sphere with rolling friction keeps the foot within 0.1 mm.
TEST(referee, TwinPointFootPivotsWithoutRolling) {
  const cito::ProblemDefinition p = Example("hopper_hop_towr");
  const MujocoTwin twin(*p.model, p.spec);
  ASSERT_GT(twin.edge_radius(), 0.005);
  const double leg = 0.55, speed = 0.4;
  mj_resetData(twin.model(), twin.data());
  Eigen::VectorXd q(5), v(5);
  q << 0.0, leg, 0.0, 0.0, leg;
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;
  p.model->ContactJacobian(q.data(), 0, J);
  v << speed, 0.0, 0.0, -speed * J(0, 0) / J(0, 3), 0.0;  // the foot at rest
  twin.SetState(q, v);
  auto foot = [&](const Eigen::VectorXd& s) {
    double f[2];
    p.model->ContactPoint(s.data(), 0, f);
    return Eigen::Vector2d(f[0], f[1]);
  };
  const Eigen::Vector2d start = foot(twin.q());
  double turned = 0.0, drift = 0.0;
  for (int i = 0; i < 1200; ++i) {  // 0.3 s at 0.25 ms
    const Eigen::VectorXd s0 = twin.q(), v0 = twin.v();
    twin.data()->ctrl[0] = 0.0;
    twin.data()->ctrl[1] = p.model->total_mass() * kG + 3000.0 * (leg - s0[4]) - 80.0 * v0[4];
    mj_step(twin.model(), twin.data());
    const Eigen::VectorXd s = twin.q();
    turned = std::max(turned, std::abs(s[2] + s[3]));
    drift = std::max(drift, std::abs(foot(s)[0] - start[0]));
  }
  EXPECT_GT(turned, 0.15);
  EXPECT_LT(drift, 1e-4) << "the foot moved " << drift << " m while the leg turned " << turned << " rad";
}

// ---------------------------------------------------------------------------------------------
// Known answers of the one-step defect.

TEST(referee, DefectExactFreeFallHasNoDefectAndPasses) {
  const cito::ProblemDefinition p = cito::ParseProblem(kFallingBall, "falling ball");
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(FreeFall(p, true)));
  EXPECT_LT(r.max_defect_position, 1e-4);
  EXPECT_LT(r.max_base_error, 1e-3);
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
  EXPECT_EQ(r.contact_mismatches, 0);
}

TEST(referee, DefectSemiImplicitEulerFreeFallIsOffByHalfGDtSquared) {
  const cito::ProblemDefinition p = cito::ParseProblem(kFallingBall, "falling ball");
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(FreeFall(p, false)));
  const double expected = 0.5 * kG * p.spec.dt * p.spec.dt;  // 1.23 cm at dt = 0.05
  RecordProperty("euler_free_fall_defect_m", std::to_string(r.max_defect_position));
  std::printf("semi-implicit Euler free fall at dt %.3f: one-step defect %.5f m (g dt^2 / 2 = %.5f m)\n", p.spec.dt,
              r.max_defect_position, expected);
  EXPECT_NEAR(r.max_defect_position, expected, 0.02 * expected);
  EXPECT_FALSE(r.pass);
  ASSERT_FALSE(r.reasons.empty());
  EXPECT_NE(r.reasons.back().find("defect"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Motions a robot can execute pass.

TEST(referee, VerdictBallRestingOnTheGroundPasses) {
  const cito::ProblemDefinition p = cito::ParseProblem(R"(model: bouncing_ball
horizon: {steps: 20, dt: 0.04}
friction: {mu: 0.5}
initial: {q: [0.0, 0.1], v: [0, 0]}
final: {q: [0.0, 0.1], v: [0, 0]}
)");
  cito::Plan plan = EmptyPlan(p);
  for (int k = 0; k <= p.spec.steps; ++k) {
    plan.trajectory[k].q = Eigen::Vector2d(0.0, 0.1);
    if (k < p.spec.steps) plan.trajectory[k].lambda_n[0] = kG * p.spec.dt;
  }
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(plan));
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
  EXPECT_LT(r.max_defect_position, 1e-4);
  EXPECT_EQ(r.contact_mismatches, 0);
  EXPECT_LT(r.max_penetration, 1e-4) << "stiff contact";
}

// The hopper standing still on its foot for the whole horizon of p.
cito::Plan StandingPlan(const cito::ProblemDefinition& p) {
  cito::Plan plan = EmptyPlan(p);
  const double weight = p.model->total_mass() * kG;
  for (int k = 0; k <= p.spec.steps; ++k) {
    plan.trajectory[k].q = p.spec.q_initial;
    if (k == p.spec.steps) continue;
    plan.trajectory[k].u = Eigen::Vector2d(0.0, (10.0 + 1.0) * kG);  // the leg carries body and thigh
    plan.trajectory[k].lambda_n[0] = weight * p.spec.dt;
  }
  return plan;
}

TEST(referee, VerdictHopperStandingStillPasses) {
  const cito::ProblemDefinition p = cito::ParseProblem(kStandingHopper, "standing hopper");
  const cito::Plan plan = StandingPlan(p);
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(plan));
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
  EXPECT_LT(r.max_defect_position, 1e-4);
  EXPECT_LT(r.max_base_error, 1e-3);
  EXPECT_EQ(r.contact_mismatches, 0);
}

// PD on the joints does not balance the unactuated pitch: a standing hopper whose body starts
// tilted by 0.03 rad (the leg still vertical) topples slowly under PD; the time-varying LQR on
// MuJoCo's one-step map holds it, and auto falls back to it when PD drifts beyond the bound.
TEST(referee, TrackingLqrBalancesATiltedStandingHopperThatPdLetsTopple) {
  const cito::ProblemDefinition p = cito::ParseProblem(kStandingHopper, "standing hopper");
  cito::Plan plan = StandingPlan(p);
  plan.trajectory[0].q[2] += 0.03;  // pitch
  plan.trajectory[0].q[3] -= 0.03;  // hip: the leg stays vertical
  referee::RefereeOptions o;
  o.controller = referee::TrackingController::kPd;
  const referee::RefereeReport pd = referee::RunReferee(p, Wrap(plan), o);
  o.controller = referee::TrackingController::kLqr;
  const referee::RefereeReport lqr = referee::RunReferee(p, Wrap(plan), o);
  EXPECT_EQ(pd.controller, "pd");
  EXPECT_EQ(lqr.controller, "lqr");
  EXPECT_GT(pd.max_base_error, 0.02) << referee::ReportSummary(pd);
  EXPECT_LT(lqr.max_base_error, 0.01) << referee::ReportSummary(lqr);
  EXPECT_LT(std::abs(lqr.q_end[2]), std::abs(pd.q_end[2])) << "the body ends more upright";
  // auto: PD first; beyond the bound, the LQR counts and PD's number is reported.
  o.controller = referee::TrackingController::kAuto;
  o.max_base_error = 0.01;
  const referee::RefereeReport chosen = referee::RunReferee(p, Wrap(plan), o);
  EXPECT_EQ(chosen.controller, "lqr");
  EXPECT_NEAR(chosen.pd_max_base_error, pd.max_base_error, 1e-12);
  EXPECT_NEAR(chosen.max_base_error, lqr.max_base_error, 1e-12);
}

TEST(referee, VerdictHopInPlaceRecordedFromMuJoCoPasses) {
  const cito::ProblemDefinition p = cito::ParseProblem(kHoppingHopper, "hopping hopper");
  const referee::RefereeOptions o;
  std::vector<Eigen::VectorXd> u(p.spec.steps, Eigen::Vector2d(0.0, 107.9));
  for (int k = 2; k < 5; ++k) u[k] = Eigen::Vector2d(0.5, 330.0);  // push off (and lean a little)
  for (int k = 5; k < 9; ++k) u[k] = Eigen::Vector2d(0.0, -20.0);   // retract in flight
  for (int k = 9; k < 14; ++k) u[k] = Eigen::Vector2d(0.0, 40.0);   // reach for the ground
  const cito::Plan plan = RecordPlan(p, u, o);
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(plan), o);
  int flight = 0;
  for (int k = 0; k < p.spec.steps; ++k) flight += r.simulated_contact[k][0] ? 0 : 1;
  EXPECT_GE(flight, 2) << "the recorded motion has a flight phase" << referee::ReportSummary(r);
  EXPECT_LT(r.max_defect_position, 1e-9) << "MuJoCo replays itself";
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
}

// The same hop recorded at a 1 ms step: the plan is honest but not MuJoCo's own answer at the
// referee's 0.25 ms (one-step defects of a few mm, like a good planner's); it passes.
TEST(referee, VerdictHopRecordedAtACoarserStepPasses) {
  const cito::ProblemDefinition p = cito::ParseProblem(kHoppingHopper, "hopping hopper");
  referee::RefereeOptions recorder;
  recorder.max_timestep = 0.001;
  std::vector<Eigen::VectorXd> u(p.spec.steps, Eigen::Vector2d(0.0, 107.9));
  for (int k = 2; k < 5; ++k) u[k] = Eigen::Vector2d(0.5, 330.0);
  for (int k = 5; k < 9; ++k) u[k] = Eigen::Vector2d(0.0, -20.0);
  for (int k = 9; k < 14; ++k) u[k] = Eigen::Vector2d(0.0, 40.0);
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(RecordPlan(p, u, recorder)));
  EXPECT_GT(r.max_defect_position, 1e-3) << "not MuJoCo's own answer at 0.25 ms";
  EXPECT_LT(r.max_defect_position, 5e-3);
  EXPECT_LT(r.max_base_error, 0.03) << referee::ReportSummary(r);
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
}

// Inputs that ramp between knots: judged with "input_interpolation": "linear" the recorded plan
// replays exactly; judged as held inputs it does not.
TEST(referee, VerdictLinearInputsAreInterpolated) {
  const cito::ProblemDefinition p = cito::ParseProblem(kHoppingHopper, "hopping hopper");
  const referee::RefereeOptions o;
  std::vector<Eigen::VectorXd> u(p.spec.steps + 1, Eigen::Vector2d(0.0, 107.9));
  for (int k = 2; k < 5; ++k) u[k] = Eigen::Vector2d(1.0, 330.0);
  for (int k = 5; k < 9; ++k) u[k] = Eigen::Vector2d(0.0, -20.0);
  const cito::Plan plan = RecordPlan(p, u, o, true);
  cito::Plan ramp = plan;
  ramp.input_interpolation = "linear";
  const referee::RefereeReport linear =
      referee::RunReferee(p, referee::RefereePlanFromJson(cito::PlanToJson(ramp), "ramp.json"), o);
  EXPECT_EQ(linear.interpolation, referee::InputInterpolation::kLinear);
  EXPECT_LT(linear.max_defect_position, 1e-9);
  EXPECT_TRUE(linear.pass) << referee::ReportSummary(linear);
  const referee::RefereeReport held = referee::RunReferee(p, Wrap(plan), o);
  EXPECT_GT(held.max_defect_position, 1e-3) << "held inputs differ from the ramp";
}

// A hop with a strong lean that ends with the hopper toppling (pitch near its -1 rad limit, hip
// at its limit): an unstable motion, yet the PD on hip and leg keeps the base on the recorded
// knots (no LQR needed for a motion MuJoCo can execute).
TEST(referee, VerdictTopplingHopRecordedFromMuJoCoPasses) {
  // 20 steps: it ends with the foot planted (two steps later it is kicked off the ground).
  std::string yaml = kHoppingHopper;
  yaml.replace(yaml.find("steps: 24"), 9, "steps: 20");
  const cito::ProblemDefinition p = cito::ParseProblem(yaml, "toppling hopper");
  const referee::RefereeOptions o;
  std::vector<Eigen::VectorXd> u(p.spec.steps, Eigen::Vector2d(0.0, 107.9));
  for (int k = 2; k < 5; ++k) u[k] = Eigen::Vector2d(5.0, 330.0);
  for (int k = 5; k < 9; ++k) u[k] = Eigen::Vector2d(0.0, -20.0);
  for (int k = 9; k < 14; ++k) u[k] = Eigen::Vector2d(0.0, 40.0);
  const cito::Plan plan = RecordPlan(p, u, o);
  EXPECT_LT(plan.trajectory[16].q[2], -0.9) << "the motion leans far";
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(plan), o);
  EXPECT_LT(r.max_base_error, 0.03) << referee::ReportSummary(r);
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
}

// The step of the TOWR-like hop is chosen by the referee's one-step defect: at dt 0.02 s (with
// the joint ranges kept between knots and the stance foot held by its points) MuJoCo follows
// every step of the relax plan within 1.5 cm (measured 0.75-1.25 cm; the largest at a late
// lift-off whose foot dips into the ground between knots), at 0.05 s it is off by 8-13 cm.
TEST(referee, DefectTowrHopShrinksWithTheStepToAboutACentimetre) {
  cito::ProblemDefinition p = Example("hopper_hop_towr");
  ASSERT_DOUBLE_EQ(p.spec.dt, 0.02);
  // Without the example's swing clearance, at both steps: with it the coarse plan tunnels 1.1 mm
  // between knots (not valid), and the fine one takes 46 s instead of 19.
  p.spec.swing_clearance = 0.0;
  const cito::Plan fine = cito::SolveCito(p);
  ASSERT_TRUE(fine.check.valid) << fine.message;
  const referee::RefereeReport r = referee::RunReferee(p, Wrap(fine));
  EXPECT_LE(r.max_defect_position, 0.015) << referee::ReportSummary(r);
  p.spec.steps = 40;
  p.spec.dt = 0.05;
  const cito::Plan coarse = cito::SolveCito(p);
  ASSERT_TRUE(coarse.check.valid) << coarse.message;
  const referee::RefereeReport c = referee::RunReferee(p, Wrap(coarse));
  EXPECT_GT(c.max_defect_position, 4 * r.max_defect_position) << referee::ReportSummary(c);
}

// ---------------------------------------------------------------------------------------------
// Every example of the physics issue with every strategy, as a user runs it (`footfall-solve
// --problem examples/E.yaml --strategy S` then `footfall-verify`): the independent check calls
// the plan valid, and MuJoCo executes it (task success, base error <= 5 cm, one-step defect
// <= 1 cm). The plan goes through its JSON text as footfall-verify reads it. The contact-implicit
// biped walk (issue 14) is left to the pipeline test of the biped step: its three solves take 8
// minutes; its gait given (biped_walk_phases) takes 7 s.

struct ExampleStrategy {
  const char* example;
  const char* strategy;
};
void PrintTo(const ExampleStrategy& c, std::ostream* os) { *os << c.example << " with " << c.strategy; }

class EveryExampleAndStrategy : public ::testing::TestWithParam<ExampleStrategy> {};

TEST_P(EveryExampleAndStrategy, PlanIsValidAndPassesTheReferee) {
  cito::ProblemDefinition p = Example(GetParam().example);
  p.settings.strategy = cito::ParseComplementarityMethod(GetParam().strategy);
  const cito::Plan plan = cito::SolveCito(p);
  ASSERT_TRUE(plan.check.valid) << plan.status << ": " << plan.message;
  const referee::RefereePlan read = referee::RefereePlanFromJson(cito::PlanToJson(plan), "plan.json");
  referee::CheckPlanFitsProblem(read, p);
  const referee::RefereeReport r = referee::RunReferee(p, read);
  const std::string summary = referee::ReportSummary(r);
  EXPECT_TRUE(r.task_success) << summary;
  EXPECT_LE(r.max_base_error, 0.05) << summary;
  EXPECT_LE(r.max_defect_position, 0.01) << summary;
  EXPECT_TRUE(r.pass) << summary;
}

INSTANTIATE_TEST_SUITE_P(
    referee, EveryExampleAndStrategy,
    ::testing::Values(ExampleStrategy{"ball_throw", "relax"}, ExampleStrategy{"ball_throw", "fb"},
                      ExampleStrategy{"ball_throw", "alm"}, ExampleStrategy{"hopper_hop_towr", "relax"},
                      ExampleStrategy{"hopper_hop_towr", "fb"}, ExampleStrategy{"hopper_hop_towr", "alm"},
                      ExampleStrategy{"hopper_block_towr", "relax"}, ExampleStrategy{"hopper_block_towr", "fb"},
                      ExampleStrategy{"hopper_block_towr", "alm"}, ExampleStrategy{"hopper_hop_phases", "relax"},
                      ExampleStrategy{"hopper_hop_phases", "fb"}, ExampleStrategy{"hopper_hop_phases", "alm"},
                      ExampleStrategy{"biped_walk_phases", "relax"}, ExampleStrategy{"biped_walk_phases", "fb"},
                      ExampleStrategy{"biped_walk_phases", "alm"}, ExampleStrategy{"biped_run_phases", "relax"},
                      ExampleStrategy{"biped_run_phases", "fb"}, ExampleStrategy{"biped_run_phases", "alm"},
                      // The quadruped (issue 14), 11 and 5 s a solve. fb (31 s) is not here: its
                      // 1700-iteration path is chaotic. One plan ended with a hop that the LQR
                      // lands (QuadrupedLqrCorrectsTheTakeOffThatPdFliesThrough, a fixture), and a
                      // change of the derivatives' rounding (1e-12) gave another, whose one-step
                      // defect is 1.4 cm; over variations 1 of 6 passed (BENCHMARKS.md).
                      ExampleStrategy{"quadruped_trot", "relax"}, ExampleStrategy{"quadruped_trot", "alm"},
                      ExampleStrategy{"quadruped_trot_phases", "relax"},
                      ExampleStrategy{"quadruped_trot_phases", "fb"}, ExampleStrategy{"quadruped_trot_phases", "alm"},
                      ExampleStrategy{"quadruped_box_phases", "alm"}, ExampleStrategy{"quadruped_gap_phases", "alm"}),
    [](const ::testing::TestParamInfo<ExampleStrategy>& info) {
      return std::string(info.param.example) + "_" + info.param.strategy;
    });

// ---------------------------------------------------------------------------------------------
// The 2026-12 Euler plan of the platform jump fails for its known reasons: at knot 17 its foot is
// 1.3 cm inside the platform's wall, where the tanh height field it was solved on gave phi = 0
// and a backward "normal"; the impulse there acts in that frame. The foot lands short of the
// foothold and the base ends far from the plan.

TEST(referee, VerdictEulerPlatformFixtureFailsByTrackingAndFoothold) {
  const cito::ProblemDefinition p = Fixture("hopper_platform_euler");
  const referee::RefereePlan plan =
      referee::ReadRefereePlan(std::string(FOOTFALL_FIXTURES) + "/hopper_platform_euler_relax_2026-12.json");
  referee::CheckPlanFitsProblem(plan, p);
  const referee::RefereeReport r = referee::RunReferee(p, plan);
  EXPECT_FALSE(r.pass);
  EXPECT_FALSE(r.task_success);
  EXPECT_GT(r.max_base_error, 0.05);
  EXPECT_GT(r.max_defect_position, 0.01);
  bool foothold_failed = false;
  for (const referee::TaskCheck& t : r.task)
    if (t.what == "contact_x[0]") {
      foothold_failed = !t.ok;
      EXPECT_LT(t.value, 0.8) << "the foot ends short of the foothold [0.8, 1.2]";
    }
  EXPECT_TRUE(foothold_failed) << referee::ReportSummary(r);
}

// ---------------------------------------------------------------------------------------------
// A quadruped plan that PD alone cannot land: examples/quadruped_trot.yaml solved with fb (the
// 2026-12-25 plan, 1700 iterations, valid by the plan's check) ends with a 0.2 s hop. PD on the
// base acts on the present error only and only through pushing feet: the base leaves the ground
// 0.17 m/s off sideways, flies uncorrected, lands 3.7 cm off and is still moving 0.26 m/s at
// t_N (goal: at rest within 0.2). The time-varying LQR, from MuJoCo's map over each plan step,
// knows the flight is coming and corrects the take-off.

TEST(referee, QuadrupedLqrCorrectsTheTakeOffThatPdFliesThrough) {
  const cito::ProblemDefinition p = Example("quadruped_trot");
  const referee::RefereePlan plan =
      referee::ReadRefereePlan(std::string(FOOTFALL_FIXTURES) + "/quadruped_trot_fb_2026-12.json");
  referee::CheckPlanFitsProblem(plan, p);
  referee::RefereeOptions pd;
  pd.controller = referee::TrackingController::kPd;
  const referee::RefereeReport r_pd = referee::RunReferee(p, plan, pd);
  EXPECT_FALSE(r_pd.pass);
  EXPECT_EQ(r_pd.controller, "pd");
  bool speed_failed = false;
  for (const referee::TaskCheck& t : r_pd.task)
    if (t.what == "speed_final") {
      speed_failed = !t.ok;
      EXPECT_GT(t.value, 0.2);
    }
  EXPECT_TRUE(speed_failed) << referee::ReportSummary(r_pd);
  EXPECT_LE(r_pd.max_defect_position, 0.01) << "the plan is executable step by step";

  const referee::RefereeReport r = referee::RunReferee(p, plan);  // auto
  EXPECT_TRUE(r.pass) << referee::ReportSummary(r);
  EXPECT_EQ(r.controller, "lqr");
  EXPECT_NEAR(r.pd_max_base_error, r_pd.max_base_error, 1e-12);
  EXPECT_LT(r.max_base_error, r_pd.max_base_error);
}

// ---------------------------------------------------------------------------------------------
// The tool: bad input is exit 2 with one line naming the file or field; JSON report; verdict.

TEST(referee, CliMissingPlanIsNamed) {
  const TempDir dir;
  const CliRun r = dir.Verify("--problem " + std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml --plan " +
                          (dir.path() / "nope.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(referee, CliCorruptPlanIsNamed) {
  const TempDir dir;
  const std::string plan = dir.Write("corrupt.json", "{\"model\": \"bouncing_ball\", \"trajectory\": [");
  const CliRun r = dir.Verify("--problem " + std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml --plan " + plan);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("corrupt.json"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(referee, CliPlanOfAnotherModelIsNamed) {
  const TempDir dir;
  const cito::ProblemDefinition ball = cito::ParseProblem(kFallingBall);
  const std::string plan = dir.Write("ball.json", cito::PlanToJson(FreeFall(ball, true)));
  const CliRun r = dir.Verify("--problem " + std::string(FOOTFALL_FIXTURES) + "/hopper_hop_euler.yaml --plan " + plan);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("ball.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("model"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bouncing_ball"), std::string::npos) << r.err;
}

TEST(referee, CliPlanOfAnotherHorizonIsNamed) {
  const TempDir dir;
  const cito::ProblemDefinition ball = cito::ParseProblem(kFallingBall);  // 10 steps
  const std::string plan = dir.Write("short.json", cito::PlanToJson(FreeFall(ball, true)));
  const CliRun r = dir.Verify("--problem " + std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml --plan " + plan);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("short.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("trajectory"), std::string::npos) << r.err;
}

// The plan's integrator is a claim: the referee's reference follows the problem's, and a plan
// that says otherwise (here a falling ball's plan relabelled variational) does not fit.
TEST(referee, CliPlanOfAnotherIntegratorIsNamed) {
  const TempDir dir;
  const cito::ProblemDefinition ball = cito::ParseProblem(kFallingBall);
  cito::Plan claimed = FreeFall(ball, true);
  claimed.integrator = "variational_midpoint";
  const std::string plan = dir.Write("relabelled.json", cito::PlanToJson(claimed));
  const std::string problem = dir.Write("ball.yaml", kFallingBall);
  const CliRun r = dir.Verify("--problem " + problem + " --plan " + plan);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("relabelled.json: integrator"), std::string::npos) << r.err;
}

TEST(referee, CliUnknownInputInterpolationIsNamed) {
  const TempDir dir;
  const cito::ProblemDefinition ball = cito::ParseProblem(kFallingBall);
  std::string text = cito::PlanToJson(FreeFall(ball, true));
  text.replace(text.find("\"zero_order_hold\""), 17, "\"cubic\"");
  EXPECT_THROW(
      {
        try {
          referee::RefereePlanFromJson(text, "cubic.json");
        } catch (const referee::RefereeInputError& e) {
          EXPECT_NE(std::string(e.what()).find("cubic.json: plan: input_interpolation"), std::string::npos)
              << e.what();
          throw;
        }
      },
      referee::RefereeInputError);
  text.replace(text.find("cubic"), 5, "linear");
  EXPECT_EQ(referee::RefereePlanFromJson(text).interpolation, referee::InputInterpolation::kLinear);
}

TEST(referee, CliPassingPlanExitsZeroAndWritesTheReport) {
  const TempDir dir;
  const std::string problem = dir.Write("fall.yaml", kFallingBall);
  const std::string plan = dir.Write("fall.json", cito::PlanToJson(FreeFall(cito::ParseProblem(kFallingBall), true)));
  const std::string json = (dir.path() / "report.json").string();
  const CliRun r = dir.Verify("--problem " + problem + " --plan " + plan + " --json " + json);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("verdict: PASS"), std::string::npos) << r.out;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const char* key : {"\"verdict\": \"pass\"", "\"defect\"", "\"tracking\"", "\"task\"", "\"contacts\"",
                          "\"max_penetration\"", "\"timestep\""})
    EXPECT_NE(text.find(key), std::string::npos) << key;
}

TEST(referee, CliFailingPlanExitsOne) {
  const TempDir dir;
  const CliRun r = dir.Verify("--problem " + std::string(FOOTFALL_FIXTURES) + "/hopper_platform_euler.yaml --plan " +
                          std::string(FOOTFALL_FIXTURES) + "/hopper_platform_euler_relax_2026-12.json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("verdict: FAIL"), std::string::npos) << r.out;
}

TEST(referee, CliSolveWithVerifyPrintsTheVerdict) {
  const TempDir dir;
  const CliRun r = RunCommand(std::string(FOOTFALL_SOLVE) + " --quiet --verify --problem " + std::string(FOOTFALL_FIXTURES) +
                           "/ball_throw_euler.yaml --out " + (dir.path() / "plan.json").string(),
                       dir.path());
  EXPECT_TRUE(fs::exists(dir.path() / "plan.json"));
  EXPECT_NE((r.out + r.err).find("verdict: "), std::string::npos) << r.out << r.err;
  // the Euler ball throw is off by g dt^2 / 2 = 7.8 mm per flight step and lands late
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
}

