#include "footfall/referee/quadruped_referee.h"

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <cstdio>

#include "footfall/cito/models/so3.h"
#include "footfall/referee/mjcf.h"
#include "time_varying_lqr.h"

namespace footfall::referee {

namespace {

using cito::QuadrupedKnot;
using cito::QuadrupedSpec;
using cito::SingleRigidBodyQuadruped;
using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr int kFeet = SingleRigidBodyQuadruped::kFeet;
constexpr double kGravity = 9.81;
constexpr char kAxes[3] = {'x', 'y', 'z'};

std::string Num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}
std::string Vec(const Vector3d& v) { return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z()); }

double Radius(const QuadrupedSpec& spec, const QuadrupedRefereeOptions& o) {
  return spec.terrain.boxes().empty() ? o.flat_edge_radius : spec.terrain.edge_radius();
}

/// The plan's inertia minus the light feet at their nominal positions: the counterpart's composite
/// inertia at the nominal stance is the plan's (the feet are symmetric about the centre of mass).
Matrix3d BaseInertia(const SingleRigidBodyQuadruped& robot) {
  Matrix3d I = robot.inertia;
  for (const Vector3d& b : robot.nominal_feet)
    I -= robot.foot_mass * (b.squaredNorm() * Matrix3d::Identity() - b * b.transpose());
  return I;
}

/// The LQR's state: base position and rotation (in a chart), the 12 slides, and their rates.
constexpr int kChart = 2 * (6 + 3 * kFeet);
using Chart = Eigen::Matrix<double, kChart, 1>;
/// The LQR's input: a world force per foot, added to the planned one.
using FootForces = Eigen::Matrix<double, 3 * kFeet, 1>;

/// The MuJoCo model with its addresses.
class Counterpart {
 public:
  Counterpart(const QuadrupedSpec& spec, const QuadrupedRefereeOptions& options, double timestep) {
    QuadrupedRefereeOptions at_step = options;
    at_step.max_timestep = timestep;  // the step that divides the plan's dt
    m = LoadMjcf(BuildQuadrupedMjcf(spec, at_step));
    d = mj_makeData(m);
    base_body = mj_name2id(m, mjOBJ_BODY, "base");
    for (int i = 0; i < kFeet; ++i) {
      foot_body[i] = mj_name2id(m, mjOBJ_BODY, ("foot" + std::to_string(i)).c_str());
      foot_geom[i] = mj_name2id(m, mjOBJ_GEOM, ("contact" + std::to_string(i)).c_str());
      for (int j = 0; j < 3; ++j) {
        const std::string name = "foot" + std::to_string(i) + "_" + kAxes[j];
        const int joint = mj_name2id(m, mjOBJ_JOINT, name.c_str());
        slide_qpos[i][j] = m->jnt_qposadr[joint];
        slide_dof[i][j] = m->jnt_dofadr[joint];
        actuator[i][j] = mj_name2id(m, mjOBJ_ACTUATOR, name.c_str());
      }
    }
  }
  ~Counterpart() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Counterpart(const Counterpart&) = delete;
  Counterpart& operator=(const Counterpart&) = delete;

  Vector3d r() const { return Vector3d(d->qpos[0], d->qpos[1], d->qpos[2]); }
  Matrix3d R() const { return Eigen::Quaterniond(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]).toRotationMatrix(); }
  Vector3d v() const { return Vector3d(d->qvel[0], d->qvel[1], d->qvel[2]); }
  Vector3d w() const { return Vector3d(d->qvel[3], d->qvel[4], d->qvel[5]); }  // body frame (MuJoCo's free joint)
  Vector3d slide(int i) const {
    return Vector3d(d->qpos[slide_qpos[i][0]], d->qpos[slide_qpos[i][1]], d->qpos[slide_qpos[i][2]]);
  }
  Vector3d slide_rate(int i) const {
    return Vector3d(d->qvel[slide_dof[i][0]], d->qvel[slide_dof[i][1]], d->qvel[slide_dof[i][2]]);
  }

  /// The plan's knot as MuJoCo's state; the feet move with the plan's step velocity `foot_rate`.
  void Set(const QuadrupedKnot& k, const std::array<Vector3d, kFeet>& foot_rate, const SingleRigidBodyQuadruped& robot) {
    const Matrix3d Rk = cito::so3::Exp<double>(k.theta);
    SetChart(ChartOf(k.r, Rk, k.v, k.w, k.feet, foot_rate, robot, Rk), Rk);
  }

  /// The state in a chart about the base orientation Rc (the LQR's coordinates, kChart):
  ///   x = (r, Log(Rc^T R), slides, v, w (body), slide rates).
  static Chart ChartOf(const Vector3d& r, const Matrix3d& R, const Vector3d& v, const Vector3d& w,
                       const std::array<Vector3d, kFeet>& feet, const std::array<Vector3d, kFeet>& foot_rate,
                       const SingleRigidBodyQuadruped& robot, const Matrix3d& Rc) {
    Chart x;
    x.segment<3>(0) = r;
    x.segment<3>(3) = cito::so3::Log(Matrix3d(Rc.transpose() * R));
    x.segment<3>(kChart / 2) = v;
    x.segment<3>(kChart / 2 + 3) = w;
    for (int i = 0; i < kFeet; ++i) {
      const Vector3d b = R.transpose() * (feet[i] - r);
      x.segment<3>(6 + 3 * i) = b - robot.nominal_feet[i];
      x.segment<3>(kChart / 2 + 6 + 3 * i) = -w.cross(b) + R.transpose() * (foot_rate[i] - v);
    }
    return x;
  }
  Chart ChartNow(const Matrix3d& Rc) const {
    Chart x;
    x.segment<3>(0) = r();
    x.segment<3>(3) = cito::so3::Log(Matrix3d(Rc.transpose() * R()));
    x.segment<3>(kChart / 2) = v();
    x.segment<3>(kChart / 2 + 3) = w();
    for (int i = 0; i < kFeet; ++i) {
      x.segment<3>(6 + 3 * i) = slide(i);
      x.segment<3>(kChart / 2 + 6 + 3 * i) = slide_rate(i);
    }
    return x;
  }
  void SetChart(const Chart& x, const Matrix3d& Rc) {
    mj_resetData(m, d);
    const Eigen::Quaterniond q(Matrix3d(Rc * cito::so3::Exp<double>(Vector3d(x.segment<3>(3)))));
    for (int j = 0; j < 3; ++j) {
      d->qpos[j] = x[j];
      d->qvel[j] = x[kChart / 2 + j];
      d->qvel[3 + j] = x[kChart / 2 + 3 + j];
    }
    d->qpos[3] = q.w();
    d->qpos[4] = q.x();
    d->qpos[5] = q.y();
    d->qpos[6] = q.z();
    for (int i = 0; i < kFeet; ++i)
      for (int j = 0; j < 3; ++j) {
        d->qpos[slide_qpos[i][j]] = x[6 + 3 * i + j];
        d->qvel[slide_dof[i][j]] = x[kChart / 2 + 6 + 3 * i + j];
      }
    mj_forward(m, d);
  }

  mjModel* m = nullptr;
  mjData* d = nullptr;
  int base_body = -1;
  int foot_body[kFeet], foot_geom[kFeet], slide_qpos[kFeet][3], slide_dof[kFeet][3], actuator[kFeet][3];
};

struct Reference {
  Vector3d r, v, w;
  Matrix3d R;
  std::array<Vector3d, kFeet> feet, foot_rate, force;
  std::array<bool, kFeet> pushing;
};

/// The plan at t_k + s h, s in [0, 1), as the plan's own integrator moves between its knots under
/// forces held over the step (quadruped_blocks.h): velocities linear, the base position their
/// integral, the orientation R_k Exp(s h (w_k + w_{k+1}) / 2); feet linear, forces F_i / h.
Reference At(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& plan, int k, double s, double threshold) {
  const QuadrupedKnot &a = plan[k], &b = plan[k + 1];
  const double h = spec.dt;
  Reference ref;
  ref.v = a.v + s * (b.v - a.v);
  ref.r = a.r + h * (s * a.v + 0.5 * s * s * (b.v - a.v));
  ref.w = a.w + s * (b.w - a.w);
  ref.R = cito::so3::Exp<double>(a.theta) * cito::so3::Exp<double>(0.5 * s * h * (a.w + b.w));
  for (int i = 0; i < kFeet; ++i) {
    ref.feet[i] = a.feet[i] + s * (b.feet[i] - a.feet[i]);
    ref.foot_rate[i] = (b.feet[i] - a.feet[i]) / h;
    ref.force[i] = a.impulse[i] / h;
    Vector3d n;
    spec.terrain.Distance(b.feet[i].data(), n.data());
    ref.pushing[i] = n.dot(a.impulse[i]) > threshold;
  }
  return ref;
}

/// Actuator forces for the reference: contact forces (plus the base feedback, if asked, and the
/// LQR's correction of the pushing feet's forces, if given) through massless legs, the feet's
/// weight, PD on the feet's world positions.
void Control(const Counterpart& c, const QuadrupedSpec& spec, const QuadrupedRefereeOptions& o, const Reference& ref,
             bool base_feedback, const FootForces* correction = nullptr) {
  const SingleRigidBodyQuadruped& robot = spec.robot;
  const Vector3d r = c.r(), v = c.v(), w = c.w();
  const Matrix3d R = c.R();
  std::array<Vector3d, kFeet> force = ref.force, feet, foot_velocity;
  for (int i = 0; i < kFeet; ++i) {
    const Vector3d b = robot.nominal_feet[i] + c.slide(i);
    feet[i] = r + R * b;
    foot_velocity[i] = v + R * (w.cross(b) + c.slide_rate(i));
  }
  std::array<Vector3d, kFeet> feedback;
  feedback.fill(Vector3d::Zero());
  if (base_feedback) {
    const Vector3d f = robot.mass * (o.kp_base * (ref.r - r) + o.kd_base * (ref.v - v));
    const Vector3d e = cito::so3::Log(R.transpose() * ref.R);
    const Vector3d tau = R * (robot.inertia * (o.kp_rotation * e + o.kd_rotation * (ref.w - w)));
    std::array<int, kFeet> stance;
    int pushing = 0;
    for (int i = 0; i < kFeet; ++i)
      if (ref.pushing[i]) stance[pushing++] = i;
    if (pushing > 0) {
      // The wrench shared among the pushing feet by weighted least squares,
      //   min |W (G df - (f, tau))|^2 + eps |df|^2,  G df = (sum df_i, sum (p_i - r) x df_i),
      // the torque weighted above the force: on two feet (G of rank 5) the rotation about their
      // line is corrected through the total force, as a balance controller trades position for
      // attitude, and the base does not topple about its support line.
      // Fixed capacity (at most four feet): no heap allocation in the 2 kHz control loop.
      using Grasp = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 3 * kFeet>;
      Grasp G(6, 3 * pushing);
      for (int s = 0; s < pushing; ++s) {
        G.block<3, 3>(0, 3 * s) = Matrix3d::Identity();
        G.block<3, 3>(3, 3 * s) = cito::so3::Hat<double>(feet[stance[s]] - r);
      }
      Eigen::Matrix<double, 6, 1> wrench, weight;
      wrench << f, tau;
      weight << 1, 1, 1, o.torque_priority, o.torque_priority, o.torque_priority;
      using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3 * kFeet, 3 * kFeet>;
      const Grasp WG = weight.asDiagonal() * G;
      const Square normal = WG.transpose() * WG + 1e-9 * Square::Identity(G.cols(), G.cols());
      const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3 * kFeet, 1> df =
          normal.ldlt().solve(WG.transpose() * (weight.asDiagonal() * wrench));
      for (int s = 0; s < pushing; ++s) feedback[stance[s]] = df.segment<3>(3 * s);
    }
  }
  if (correction)
    for (int i = 0; i < kFeet; ++i)
      if (ref.pushing[i]) feedback[i] += correction->segment<3>(3 * i);
  if (base_feedback || correction)
    for (int i = 0; i < kFeet; ++i) {
      if (!ref.pushing[i]) continue;
      Vector3d n;
      spec.terrain.Distance(feet[i].data(), n.data());
      force[i] += feedback[i];
      if (n.dot(force[i]) < 0) force[i].setZero();  // a foot cannot pull
    }
  for (int i = 0; i < kFeet; ++i) {
    const Vector3d leg = -force[i] + robot.foot_mass * kGravity * Vector3d::UnitZ() +
                         o.kp_foot * (ref.feet[i] - feet[i]) + o.kd_foot * (ref.foot_rate[i] - foot_velocity[i]);
    const Vector3d u = R.transpose() * leg;
    for (int j = 0; j < 3; ++j) c.d->ctrl[c.actuator[i][j]] = u[j];
  }
}

/// Which feet MuJoCo has in contact now (distance <= max), and the deepest contact.
void Contacts(const Counterpart& c, double max_distance, std::array<bool, kFeet>& touching, double& deepest) {
  for (int k = 0; k < c.d->ncon; ++k) {
    const mjContact& con = c.d->contact[k];
    deepest = std::max(deepest, -con.dist);
    for (int i = 0; i < kFeet; ++i)
      if ((con.geom1 == c.foot_geom[i] || con.geom2 == c.foot_geom[i]) && con.dist <= max_distance) touching[i] = true;
  }
}

std::array<Vector3d, kFeet> FootRates(const std::vector<QuadrupedKnot>& plan, int k, double h) {
  std::array<Vector3d, kFeet> out;
  const int a = std::min(k, static_cast<int>(plan.size()) - 2);
  for (int i = 0; i < kFeet; ++i) out[i] = (plan[a + 1].feet[i] - plan[a].feet[i]) / h;
  return out;
}

/// The reference's state in the chart about its own orientation (its rotation coordinates 0).
Chart ReferenceChart(const QuadrupedSpec& spec, const Reference& ref) {
  return Counterpart::ChartOf(ref.r, ref.R, ref.v, ref.w, ref.feet, ref.foot_rate, spec.robot, ref.R);
}

/// One tracking run over the horizon and its judgements.
struct TrackingRun {
  TrackingController controller = TrackingController::kPd;
  std::vector<double> base_error, angle_error;
  double max_base_error = 0.0, time_of_max_base_error = 0.0, max_angle_error = 0.0, final_base_error = 0.0;
  double final_speed = 0.0, goal_distance = 0.0, goal_angle = 0.0;
  bool feet_on_terrain_at_end = false, task_success = false;
  std::vector<std::vector<bool>> planned_contact, simulated_contact;
  int contact_mismatches = 0;
  double max_penetration = 0.0;
};

}  // namespace

std::string BuildQuadrupedMjcf(const QuadrupedSpec& spec, const QuadrupedRefereeOptions& o) {
  const double r = Radius(spec, o);
  if (!(r > 0)) throw std::invalid_argument("referee: the terrain's edge radius must be positive");
  const SingleRigidBodyQuadruped& robot = spec.robot;
  const Matrix3d I = BaseInertia(robot);
  if (I.ldlt().vectorD().minCoeff() <= 0)
    throw std::invalid_argument("referee: the feet's masses leave the base no positive inertia");
  std::ostringstream x;
  x << "<mujoco model=\"footfall_quadruped\">\n";
  x << " <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\"/>\n";
  x << " <option timestep=\"" << Num(o.max_timestep) << "\" gravity=\"0 0 " << Num(-kGravity)
    << "\" cone=\"elliptic\" integrator=\"Euler\"/>\n";
  x << " <default>\n";
  x << "  <geom contype=\"1\" conaffinity=\"0\" condim=\"3\" friction=\"" << Num(spec.mu) << " 0 0\" solref=\"" << o.solref
    << "\" solimp=\"" << o.solimp << "\" margin=\"" << Num(o.contact_distance) << "\" gap=\"" << Num(o.contact_distance)
    << "\"/>\n";
  x << "  <joint damping=\"0\" armature=\"0\" frictionloss=\"0\" solreflimit=\"" << o.solref << "\" solimplimit=\""
    << o.solimp << "\"/>\n";
  x << " </default>\n <worldbody>\n";
  if (spec.terrain.has_ground())
    x << "  <geom name=\"ground\" type=\"plane\" pos=\"0 0 " << Num(-r) << "\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\"/>\n";
  for (size_t i = 0; i < spec.terrain.boxes().size(); ++i) {
    const cito::TerrainBox3d& b = spec.terrain.boxes()[i];
    const Vector3d lo(b.x_min + r, b.y_min + r, std::min(-1.0, b.height - 1.0) - r), hi(b.x_max - r, b.y_max - r, b.height - r);
    if (!((hi - lo).minCoeff() > 0))
      throw std::invalid_argument("referee: terrain box " + std::to_string(i) + " is narrower than its rounding");
    x << "  <geom name=\"box" << i << "\" type=\"box\" pos=\"" << Vec((lo + hi) / 2) << "\" size=\"" << Vec((hi - lo) / 2)
      << "\" contype=\"0\" conaffinity=\"1\"/>\n";
  }
  x << "  <body name=\"base\" pos=\"" << Vec(spec.base_initial) << "\">\n   <freejoint name=\"base\"/>\n";
  x << "   <inertial pos=\"0 0 0\" mass=\"" << Num(robot.mass - kFeet * robot.foot_mass) << "\" fullinertia=\""
    << Num(I(0, 0)) << " " << Num(I(1, 1)) << " " << Num(I(2, 2)) << " " << Num(I(0, 1)) << " " << Num(I(0, 2)) << " "
    << Num(I(1, 2)) << "\"/>\n";
  for (int i = 0; i < kFeet; ++i) {
    x << "   <body name=\"foot" << i << "\" pos=\"" << Vec(robot.nominal_feet[i]) << "\">\n";
    for (int j = 0; j < 3; ++j)
      x << "    <joint name=\"foot" << i << "_" << kAxes[j] << "\" type=\"slide\" axis=\"" << Vec(Vector3d::Unit(j))
        << "\" range=\"" << Num(-robot.max_deviation[j] - o.leg_range_margin) << " "
        << Num(robot.max_deviation[j] + o.leg_range_margin) << "\"/>\n";
    const double sphere = 0.4 * robot.foot_mass * r * r;
    x << "    <inertial pos=\"0 0 0\" mass=\"" << Num(robot.foot_mass) << "\" diaginertia=\"" << Vec(Vector3d::Constant(sphere))
      << "\"/>\n";
    x << "    <geom name=\"contact" << i << "\" type=\"sphere\" size=\"" << Num(r) << "\"/>\n   </body>\n";
  }
  x << "  </body>\n </worldbody>\n <actuator>\n";
  for (int i = 0; i < kFeet; ++i)
    for (int j = 0; j < 3; ++j)
      x << "  <motor name=\"foot" << i << "_" << kAxes[j] << "\" joint=\"foot" << i << "_" << kAxes[j] << "\"/>\n";
  x << " </actuator>\n</mujoco>\n";
  return x.str();
}

QuadrupedRefereeReport RunQuadrupedReferee(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& plan,
                                           const QuadrupedRefereeOptions& o) {
  const int N = spec.steps;
  if (static_cast<int>(plan.size()) != N + 1)
    throw std::invalid_argument("referee: the plan has " + std::to_string(plan.size()) + " knots, the problem " +
                                std::to_string(N + 1));
  QuadrupedRefereeReport rep;
  const double h = spec.dt;
  rep.substeps = static_cast<int>(std::ceil(h / o.max_timestep - 1e-9));
  rep.timestep = h / rep.substeps;
  const double threshold = o.contact_impulse * spec.robot.mass * kGravity * h;
  Counterpart c(spec, o, rep.timestep);
  // (a) one step from every knot: feed-forward forces and foot PD, no base feedback.
  for (int k = 0; k < N; ++k) {
    c.Set(plan[k], FootRates(plan, k, h), spec.robot);
    for (int s = 0; s < rep.substeps; ++s) {
      Control(c, spec, o, At(spec, plan, k, static_cast<double>(s) / rep.substeps, threshold), false);
      mj_step(c.m, c.d);
    }
    rep.defect_position.push_back((c.r() - plan[k + 1].r).norm());
    rep.max_defect_position = std::max(rep.max_defect_position, rep.defect_position.back());
  }
  // (b) tracking over the horizon, with (c) the contact timeline and the task at t_N.
  Vector3d goal = spec.base_final;
  if (!std::isfinite(goal.z())) goal.z() = plan[N].r.z();
  const Matrix3d R_goal = cito::so3::Exp<double>(spec.theta_final);
  std::vector<Matrix3d> R_plan;
  for (const QuadrupedKnot& k : plan) R_plan.push_back(cito::so3::Exp<double>(k.theta));
  auto track = [&](TrackingController controller, const std::vector<Eigen::MatrixXd>& gains) {
    TrackingRun run;
    run.controller = controller;
    const bool base_feedback = controller == TrackingController::kPd || controller == TrackingController::kPdLqr;
    c.Set(plan[0], FootRates(plan, 0, h), spec.robot);
    run.planned_contact.assign(N, std::vector<bool>(kFeet, false));
    run.simulated_contact.assign(N, std::vector<bool>(kFeet, false));
    for (int k = 0; k < N; ++k) {
      std::array<bool, kFeet> touching{};
      for (int s = 0; s < rep.substeps; ++s) {
        const Reference ref = At(spec, plan, k, static_cast<double>(s) / rep.substeps, threshold);
        if (s == 0)
          for (int i = 0; i < kFeet; ++i) run.planned_contact[k][i] = ref.pushing[i];
        if (gains.empty()) {
          Control(c, spec, o, ref, base_feedback);
        } else {
          const Chart error = ReferenceChart(spec, ref) - c.ChartNow(ref.R);
          const FootForces correction = gains[k] * error;
          Control(c, spec, o, ref, base_feedback, &correction);
        }
        mj_step(c.m, c.d);
        Contacts(c, o.contact_distance, touching, run.max_penetration);
      }
      for (int i = 0; i < kFeet; ++i) {
        run.simulated_contact[k][i] = touching[i];
        run.contact_mismatches += touching[i] != run.planned_contact[k][i];
      }
      const double error = (c.r() - plan[k + 1].r).norm();
      run.base_error.push_back(error);
      if (error > run.max_base_error) {
        run.max_base_error = error;
        run.time_of_max_base_error = (k + 1) * h;
      }
      const Vector3d angle_error = cito::so3::Log(Matrix3d(R_plan[k + 1].transpose() * c.R()));
      run.angle_error.push_back(angle_error.norm());
      run.max_angle_error = std::max(run.max_angle_error, angle_error.norm());
    }
    run.final_base_error = (c.r() - plan[N].r).norm();
    run.final_speed = c.v().norm();
    mj_forward(c.m, c.d);
    std::array<bool, kFeet> touching{};
    double ignored = 0.0;
    Contacts(c, o.contact_distance, touching, ignored);
    run.feet_on_terrain_at_end = std::all_of(touching.begin(), touching.end(), [](bool t) { return t; });
    run.goal_distance = (c.r() - goal).norm();
    run.goal_angle = cito::so3::Log(Matrix3d(R_goal.transpose() * c.R())).norm();
    run.task_success = run.goal_distance <= o.position_tolerance && run.goal_angle <= o.angle_tolerance &&
                       run.final_speed <= o.velocity_tolerance && run.feet_on_terrain_at_end;
    return run;
  };
  // Time-varying LQR gains on MuJoCo's own map over one plan step (time_varying_lqr.h), the
  // state in a chart about the planned orientation at either end, the input a force per foot
  // (applied to the feet the plan has pushing), with the base wrench inside for PD + LQR.
  auto lqr_gains = [&](bool inner_pd) {
    auto step_map = [&](int k, const Eigen::VectorXd& x, const Eigen::VectorXd& du) {
      c.SetChart(x, R_plan[k]);
      const FootForces correction = du;
      for (int s = 0; s < rep.substeps; ++s) {
        Control(c, spec, o, At(spec, plan, k, static_cast<double>(s) / rep.substeps, threshold), inner_pd, &correction);
        mj_step(c.m, c.d);
      }
      return Eigen::VectorXd(c.ChartNow(R_plan[k + 1]));
    };
    std::vector<Eigen::VectorXd> knots;
    for (int k = 0; k <= N; ++k) {
      const QuadrupedKnot& a = plan[k];
      knots.push_back(Counterpart::ChartOf(a.r, R_plan[k], a.v, a.w, a.feet, FootRates(plan, k, h), spec.robot, R_plan[k]));
    }
    Eigen::VectorXd state_scale(kChart), input_scale(3 * kFeet);
    state_scale.head<3>().setConstant(o.lqr_length);
    state_scale.segment<3>(3).setConstant(o.lqr_angle);
    state_scale.segment<3 * kFeet>(6).setConstant(o.lqr_length);
    state_scale.segment<3>(kChart / 2).setConstant(o.lqr_velocity);
    state_scale.segment<3>(kChart / 2 + 3).setConstant(o.lqr_angular_velocity);
    state_scale.tail<3 * kFeet>().setConstant(o.lqr_velocity);
    input_scale.setConstant(o.lqr_force_share * spec.robot.mass * kGravity);
    return TimeVaryingLqr(step_map, knots, 3 * kFeet, state_scale, input_scale, o.lqr_terminal);
  };
  auto run_with = [&](TrackingController controller) {
    const bool lqr = controller == TrackingController::kLqr || controller == TrackingController::kPdLqr;
    return track(controller, lqr ? lqr_gains(controller == TrackingController::kPdLqr) : std::vector<Eigen::MatrixXd>{});
  };
  auto tracks = [&](const TrackingRun& run) { return run.max_base_error <= o.max_base_error && run.task_success; };
  TrackingRun run;
  if (o.controller != TrackingController::kAuto) {
    run = run_with(o.controller);
  } else {
    // PD first. Where it does not track or reach the goal at rest, the LQR alone and on top of
    // the base wrench, and the best run counts (one that tracks and succeeds, else the smallest
    // base error). The base wrench is feedback on the present error only: a velocity error at
    // lift-off flies through a flight phase uncorrected (examples/quadruped_trot.yaml fb: 0.17
    // m/s sideways at take-off, 3.7 cm off at touchdown, 0.26 m/s at t_N), where the LQR knows
    // the flight is coming.
    run = run_with(TrackingController::kPd);
    if (!tracks(run)) {
      rep.pd_max_base_error = run.max_base_error;
      for (TrackingController other_controller : {TrackingController::kLqr, TrackingController::kPdLqr}) {
        TrackingRun other = run_with(other_controller);
        if ((tracks(other) && !tracks(run)) || (tracks(other) == tracks(run) && other.max_base_error < run.max_base_error))
          run = std::move(other);
        if (tracks(run)) break;
      }
    }
  }
  rep.controller = run.controller;
  rep.base_error = run.base_error;
  rep.angle_error = run.angle_error;
  rep.max_base_error = run.max_base_error;
  rep.time_of_max_base_error = run.time_of_max_base_error;
  rep.max_angle_error = run.max_angle_error;
  rep.final_base_error = run.final_base_error;
  rep.final_speed = run.final_speed;
  rep.goal_distance = run.goal_distance;
  rep.goal_angle = run.goal_angle;
  rep.feet_on_terrain_at_end = run.feet_on_terrain_at_end;
  rep.task_success = run.task_success;
  rep.planned_contact = run.planned_contact;
  rep.simulated_contact = run.simulated_contact;
  rep.contact_mismatches = run.contact_mismatches;
  rep.max_penetration = run.max_penetration;
  const double angle = rep.goal_angle;
  char line[200];
  if (!rep.task_success) {
    std::snprintf(line, sizeof line, "task: base %.3f m from the goal, %.3f rad, %.2f m/s, feet on terrain: %s",
                  rep.goal_distance, angle, rep.final_speed, rep.feet_on_terrain_at_end ? "yes" : "no");
    rep.reasons.push_back(line);
  }
  if (rep.max_base_error > o.max_base_error) {
    std::snprintf(line, sizeof line, "base error %.3f m at t = %.2f s (bound %.3f m)", rep.max_base_error,
                  rep.time_of_max_base_error, o.max_base_error);
    rep.reasons.push_back(line);
  }
  if (rep.max_defect_position > o.max_position_defect) {
    std::snprintf(line, sizeof line, "one-step defect %.4f m (bound %.3f m)", rep.max_defect_position, o.max_position_defect);
    rep.reasons.push_back(line);
  }
  rep.pass = rep.reasons.empty();
  return rep;
}

std::string QuadrupedReportSummary(const QuadrupedRefereeReport& r) {
  char text[600];
  std::snprintf(text, sizeof text,
                "verdict: %s\none-step defect: max %.4f m\ntracking: base error max %.4f m (t = %.2f s), final %.4f m, "
                "angle error max %.4f rad\ntask: %s\ncontacts: %d mismatched step(s); deepest penetration %.4f m\n",
                r.pass ? "pass" : "FAIL", r.max_defect_position, r.max_base_error, r.time_of_max_base_error,
                r.final_base_error, r.max_angle_error, r.task_success ? "success" : "failed", r.contact_mismatches,
                r.max_penetration);
  std::string out = text;
  for (const auto& reason : r.reasons) out += "  " + reason + "\n";
  return out;
}

QuadrupedRefereeOptions QuadrupedOptionsOf(const RefereeOptions& o) {
  QuadrupedRefereeOptions q;
  q.max_timestep = o.max_timestep;
  q.max_position_defect = o.max_position_defect;
  q.max_base_error = o.max_base_error;
  q.position_tolerance = o.position_tolerance;
  q.angle_tolerance = o.angle_tolerance;
  q.velocity_tolerance = o.velocity_tolerance;
  q.contact_distance = o.contact_distance;
  q.contact_impulse = o.contact_impulse;
  q.solref = o.mjcf.solref;
  q.solimp = o.mjcf.solimp;
  q.controller = o.feedback ? o.controller : TrackingController::kFeedForward;
  q.lqr_length = o.lqr_length;
  q.lqr_angle = o.lqr_angle;
  q.lqr_velocity = o.lqr_velocity;
  q.lqr_angular_velocity = o.lqr_angular_velocity;
  q.lqr_force_share = o.lqr_input_share;
  q.lqr_terminal = o.lqr_terminal;
  return q;
}

RefereeReport RefereeReportOf(const QuadrupedRefereeReport& q, const cito::QuadrupedSpec& spec,
                              const QuadrupedRefereeOptions& o) {
  RefereeReport r;
  r.model = "quadruped";
  r.steps = spec.steps;
  r.dt = spec.dt;
  r.timestep = q.timestep;
  r.substeps = q.substeps;
  r.controller = ToString(q.controller);
  r.pd_max_base_error = q.pd_max_base_error;
  r.defect_position = q.defect_position;
  r.defect_angle.assign(q.defect_position.size(), 0.0);
  r.max_defect_position = q.max_defect_position;
  r.worst_defect_knot = static_cast<int>(std::max_element(q.defect_position.begin(), q.defect_position.end()) -
                                         q.defect_position.begin());
  if (q.defect_position.empty()) r.worst_defect_knot = -1;
  r.max_base_error = q.max_base_error;
  r.time_of_max_base_error = q.time_of_max_base_error;
  r.final_base_error = q.final_base_error;
  r.max_angle_error = q.max_angle_error;
  r.task = {{"base_final", q.goal_distance, 0.0, o.position_tolerance, q.goal_distance <= o.position_tolerance},
            {"rotation_final", q.goal_angle, 0.0, o.angle_tolerance, q.goal_angle <= o.angle_tolerance},
            {"speed_final", q.final_speed, 0.0, o.velocity_tolerance, q.final_speed <= o.velocity_tolerance},
            {"feet_on_terrain", q.feet_on_terrain_at_end ? 1.0 : 0.0, 1.0, 0.0, q.feet_on_terrain_at_end}};
  r.task_success = q.task_success;
  r.planned_contact = q.planned_contact;
  r.simulated_contact = q.simulated_contact;
  r.contact_mismatches = q.contact_mismatches;
  r.max_penetration = q.max_penetration;
  r.pass = q.pass;
  r.reasons = q.reasons;
  return r;
}

}  // namespace footfall::referee
