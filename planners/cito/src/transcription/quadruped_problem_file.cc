// Problem files of the single-rigid-body quadruped (model: quadruped; docs/quadruped.md): the
// same top-level sections as the planar models' (docs/problem_file.md), with 3-D terrain boxes,
// the base pose and footholds instead of q, and the quadruped's own costs. Every error names its
// field.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "footfall/cito/models/so3.h"
#include "yaml_field.h"

namespace footfall::cito::problem_yaml {

namespace {

constexpr int kFeet = SingleRigidBodyQuadruped::kFeet;

Eigen::Vector3d Vector3(const Field& f, bool allow_null = false) { return f.vector(3, allow_null); }

void ReadRobot(const Field& f, SingleRigidBodyQuadruped& robot) {
  if (!f.node || f.node.IsNull()) return;
  f.expect_map({"mass", "inertia", "nominal_feet", "max_deviation", "foot_mass"});
  robot.mass = f["mass"].number_or(robot.mass);
  if (!(robot.mass > 0.0)) f["mass"].fail("must be positive, got " + Number(robot.mass));
  if (f.has("inertia")) {
    // [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass, in the base frame (kg m^2).
    const Eigen::VectorXd i = f["inertia"].vector(6, false);
    robot.inertia << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(robot.inertia).eigenvalues().minCoeff();
    if (!(smallest > 0.0))
      f["inertia"].fail("must be positive definite ([Ixx, Iyy, Izz, Ixy, Ixz, Iyz]), its smallest eigenvalue is " +
                        Number(smallest));
  }
  if (f.has("nominal_feet")) {
    const Field n = f["nominal_feet"];
    if (!n.node.IsSequence() || n.node.size() != kFeet)
      n.fail("expected 4 points [x, y, z] in the base frame (LF, RF, LH, RH)");
    for (int i = 0; i < kFeet; ++i) robot.nominal_feet[i] = Vector3(n.at(i));
  }
  if (f.has("max_deviation")) {
    robot.max_deviation = Vector3(f["max_deviation"]);
    if (!(robot.max_deviation.minCoeff() > 0.0)) f["max_deviation"].fail("every half-width must be positive");
  }
  robot.foot_mass = f["foot_mass"].number_or(robot.foot_mass);
  // The MuJoCo counterpart's feet come out of the body's mass (quadruped_referee.h).
  if (!(robot.foot_mass > 0.0 && kFeet * robot.foot_mass < robot.mass))
    f["foot_mass"].fail("must be positive and the four feet lighter than the robot, got " + Number(robot.foot_mass));
}

Terrain3d ReadTerrain(const Field& t) {
  if (!t.node) return Terrain3d({}, 0.01, true);
  std::vector<TerrainBox3d> boxes;
  const auto [ground, r] = ReadTerrainSection(
      t, {"x_min", "x_max", "y_min", "y_max", "height"}, [&](const Field& e, double radius) {
        const TerrainBox3d box{e["x_min"].number(), e["x_max"].number(), e["y_min"].number(), e["y_max"].number(),
                               e["height"].number()};
        if (!(box.x_max - box.x_min >= 2.0 * radius))
          e["x_max"].fail("the box must be at least 2 edge_radius long (x_max - x_min >= " + Number(2.0 * radius) + " m)");
        if (!(box.y_max - box.y_min >= 2.0 * radius))
          e["y_max"].fail("the box must be at least 2 edge_radius wide (y_max - y_min >= " + Number(2.0 * radius) + " m)");
        boxes.push_back(box);
      });
  return Terrain3d(boxes, r, ground);
}

/// A foot's offset from its nominal position in the base frame at pose (r, theta), per axis.
Eigen::Vector3d BoxOffset(const SingleRigidBodyQuadruped& robot, const Eigen::Vector3d& r, const Eigen::Vector3d& theta,
                          const Eigen::Vector3d& foot, int i) {
  return cito::so3::Exp<double>(theta).transpose() * (foot - r) - robot.nominal_feet[i];
}

}  // namespace

ProblemDefinition ParseQuadrupedProblem(const Field& root) {
  ProblemDefinition def;
  auto q = std::make_shared<QuadrupedSpec>();
  QuadrupedSpec& s = *q;
  ReadRobot(root["parameters"], s.robot);

  const Field horizon = root["horizon"];
  horizon.expect_map({"steps", "dt"});
  s.steps = horizon["steps"].integer();
  if (s.steps < 3) horizon["steps"].fail("must be at least 3 (the last two knots are at rest), got " + std::to_string(s.steps));
  if (s.steps > kMaxSteps) horizon["steps"].fail("at most " + std::to_string(kMaxSteps) + ", got " + std::to_string(s.steps));
  s.dt = horizon["dt"].number();
  if (!(s.dt > 0.0 && s.dt <= 1.0)) horizon["dt"].fail("must be in (0, 1] s");
  // About 77 variables and 60 constraints a step (quadruped_problem.h).
  const long long vars = 77LL * s.steps;
  if (vars > kMaxDecisionVariables)
    horizon["steps"].fail("the problem would have about " + std::to_string(vars) + " variables (limit " +
                          std::to_string(kMaxDecisionVariables) + ")");

  s.terrain = ReadTerrain(root["terrain"]);
  if (root.has("friction")) {
    const Field f = root["friction"];
    f.expect_map({"mu", "model"});
    s.mu = f["mu"].number_or(s.mu);
    // mu = 0 would leave the friction direction u of F_t = lambda_n u without room (|u| <= mu).
    if (!(s.mu > 0.0 && s.mu <= 10.0)) f["mu"].fail("must be in (0, 10], got " + Number(s.mu));
    if (f.has("model"))
      s.friction = f["model"].choice({"cone", "pyramid"}) == 0 ? FrictionModel::kCone : FrictionModel::kPyramid;
  }
  if (root.has("contact")) {
    const Field c = root["contact"];
    c.expect_map({"max_touchdown_speed", "swing_clearance", "max_foot_speed", "phases", "chord_points",
                  "foothold_margin"});
    if (c.has("chord_points")) {
      s.chord_points = c["chord_points"].integer();
      if (s.chord_points < 0 || s.chord_points > 9)
        c["chord_points"].fail("must be an integer in [0, 9], got " + std::to_string(s.chord_points));
    }
    if (c.has("foothold_margin")) {
      s.foothold_margin = c["foothold_margin"].number();
      if (!(s.foothold_margin >= 0.0 && s.foothold_margin <= 0.5))
        c["foothold_margin"].fail("must be in [0, 0.5] m, got " + Number(s.foothold_margin));
    }
    if (c.has("phases")) {
      // The phase-based variant (59.9): per foot (LF, RF, LH, RH), durations alternating stance,
      // swing, ... from t = 0, as the planar models' contact.phases.
      const Field ph = c["phases"];
      s.contact_schedule = ReadContactPhases(ph, kFeet, "per foot (4: LF, RF, LH, RH)", s.steps, s.dt);
      // At rest over the last step, the feet carry m g h there.
      bool carried = false;
      for (const auto& row : s.contact_schedule) carried = carried || row.back();
      if (!carried) ph.fail("no foot is in stance over the last step, but the robot ends standing still");
    }
    s.max_touchdown_speed = c["max_touchdown_speed"].number_or(s.max_touchdown_speed);
    if (!(s.max_touchdown_speed > 0.0 && s.max_touchdown_speed <= 100.0))
      c["max_touchdown_speed"].fail("must be in (0, 100] m/s, got " + Number(s.max_touchdown_speed));
    s.swing_clearance = c["swing_clearance"].number_or(s.swing_clearance);
    if (!(s.swing_clearance >= 0.0 && s.swing_clearance <= 0.5))
      c["swing_clearance"].fail("must be in [0, 0.5] m, got " + Number(s.swing_clearance));
    s.max_foot_speed = c["max_foot_speed"].number_or(s.max_foot_speed);
    if (!(s.max_foot_speed > 0.0 && s.max_foot_speed <= 100.0))
      c["max_foot_speed"].fail("must be in (0, 100] m/s, got " + Number(s.max_foot_speed));
  }

  // The rotation vector's bounds (quadruped_problem.cc base_rotation): |theta_j| <= 2.5 rad.
  auto rotation = [](const Field& f) {
    const Eigen::Vector3d theta = Vector3(f);
    if (theta.cwiseAbs().maxCoeff() > 2.5) f.fail("each entry must be within +-2.5 rad (a rotation vector)");
    return theta;
  };
  const Field init = root["initial"];
  init.expect_map({"base", "rotation", "feet"});
  s.base_initial = Vector3(init["base"]);
  if (init.has("rotation")) s.theta_initial = rotation(init["rotation"]);
  if (init.has("feet")) {
    const Field f = init["feet"];
    if (!f.node.IsSequence() || f.node.size() != kFeet) f.fail("expected 4 footholds [x, y, z] (LF, RF, LH, RH)");
    for (int i = 0; i < kFeet; ++i) s.feet_initial.push_back(Vector3(f.at(i)));
  }
  const Field fin = root["final"];
  fin.expect_map({"base", "rotation"});
  s.base_final = Vector3(fin["base"], true);
  if (!std::isfinite(s.base_final.x()) || !std::isfinite(s.base_final.y()))
    fin["base"].fail("x and y must be given (only z may be null: free)");
  s.theta_final = fin.has("rotation") ? rotation(fin["rotation"]) : Eigen::Vector3d::Zero();

  if (root.has("costs")) {
    const Field c = root["costs"];
    c.expect_map({"force", "force_rate", "foot_speed", "angular_velocity", "contact_multipliers"});
    auto& w = s.weights;
    for (auto [key, slot] : {std::pair<const char*, double*>{"force", &w.force}, {"force_rate", &w.force_rate},
                             {"foot_speed", &w.foot_speed}, {"angular_velocity", &w.angular_velocity},
                             {"contact_multipliers", &w.contact_multipliers}}) {
      *slot = c[key].number_or(*slot);
      if (*slot < 0.0) c[key].fail("must be >= 0");
    }
  }

  // The start must be a standing robot the transcription can hold: every foot on the terrain
  // and inside its kinematic box (otherwise the NLP is infeasible and says so only as "infeasible").
  {
    const auto feet = InitialFootholds(s);
    const Field where = init.has("feet") ? init["feet"] : init["base"];
    for (int i = 0; i < kFeet; ++i) {
      const Field foot = init.has("feet") ? where.at(i) : where;
      const std::string name = s.robot.foot_names[i];
      const double phi = s.terrain.Distance(feet[i].data());
      if (std::abs(phi) > 1e-6)
        foot.fail("foot " + name + " at (" + Number(feet[i].x()) + ", " + Number(feet[i].y()) + ", " +
                  Number(feet[i].z()) + ") is " + Number(phi) + " m from the terrain; the start stands on it" +
                  (init.has("feet") ? "" : " (give initial.feet where there is no terrain under a nominal foothold)"));
      const Eigen::Vector3d off = BoxOffset(s.robot, s.base_initial, s.theta_initial, feet[i], i);
      if ((off.cwiseAbs() - s.robot.max_deviation).maxCoeff() > 1e-9)
        foot.fail("foot " + name + " is outside its kinematic box at the start (offset from nominal " +
                  Number(off.x()) + ", " + Number(off.y()) + ", " + Number(off.z()) + " m, half-widths " +
                  Number(s.robot.max_deviation.x()) + ", " + Number(s.robot.max_deviation.y()) + ", " +
                  Number(s.robot.max_deviation.z()) + ")");
    }
  }

  SolveSettings& st = def.settings;
  // The quadruped's costs are all smooth and its NLP is sparse: Ipopt with the LDL^T solver
  // (docs/linear_solver.md); NLopt's dense methods are not offered for it.
  st.strategy = ComplementarityMethod::kAugmentedLagrangian;
  if (root.has("solver")) {
    const Field sv = root["solver"];
    sv.expect_map({"strategy", "backend", "linear_solver", "max_iterations", "hessian", "time_limit", "tolerance"});
    ReadSolveSettings(sv, st);
    if (st.backend != "ipopt") sv["backend"].fail("the quadruped solves with ipopt only, got '" + st.backend + "'");
  }
  def.spec.model = "quadruped";
  def.spec.steps = s.steps;
  def.spec.dt = s.dt;
  def.spec.mu = s.mu;
  def.spec.friction = s.friction;
  def.spec.contact_schedule = s.contact_schedule;  // what the gateway reads of any problem's gait
  def.quadruped = std::move(q);
  return def;
}

}  // namespace footfall::cito::problem_yaml
