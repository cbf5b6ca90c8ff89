#include "footfall/cito/transcription/problem_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

#include "footfall/cito/models/bouncing_ball.h"
#include "footfall/cito/models/planar_biped.h"
#include "footfall/cito/models/planar_hopper.h"
#include "footfall/cito/text.h"
#include "yaml_field.h"

namespace footfall::cito {

namespace {

using namespace problem_yaml;

std::shared_ptr<const ContactModel> BuildModel(const std::string& name, const Field& parameters) {
  if (name == "bouncing_ball") {
    BouncingBall::Parameters p;
    ApplyParameters(parameters, {{"mass", &p.mass}, {"radius", &p.radius}, {"gravity", &p.gravity}});
    RequirePositive(parameters, {{"mass", p.mass}, {"radius", p.radius}});
    if (!(p.gravity >= 0)) parameters["gravity"].fail("must be >= 0, got " + Number(p.gravity));
    return std::make_shared<BouncingBall>(p);
  }
  if (name == "planar_hopper") {
    PlanarHopper::Parameters p;
    ApplyParameters(parameters, {{"body_mass", &p.body_mass},
                                 {"body_inertia", &p.body_inertia},
                                 {"thigh_mass", &p.thigh_mass},
                                 {"thigh_com", &p.thigh_com},
                                 {"thigh_inertia", &p.thigh_inertia},
                                 {"foot_mass", &p.foot_mass},
                                 {"foot_inertia", &p.foot_inertia},
                                 {"leg_min", &p.leg_min},
                                 {"leg_max", &p.leg_max},
                                 {"hip_min", &p.hip_min},
                                 {"hip_max", &p.hip_max},
                                 {"pitch_min", &p.pitch_min},
                                 {"pitch_max", &p.pitch_max},
                                 {"hip_torque_max", &p.hip_torque_max},
                                 {"leg_force_max", &p.leg_force_max},
                                 {"gravity", &p.gravity}});
    // A zero or negative mass or inertia makes M(q) singular or indefinite: the solve would abort.
    RequirePositive(parameters, {{"body_mass", p.body_mass},
                                 {"body_inertia", p.body_inertia},
                                 {"thigh_mass", p.thigh_mass},
                                 {"thigh_inertia", p.thigh_inertia},
                                 {"foot_mass", p.foot_mass},
                                 {"foot_inertia", p.foot_inertia},
                                 {"hip_torque_max", p.hip_torque_max},
                                 {"leg_force_max", p.leg_force_max}});
    if (!(p.thigh_com >= 0)) parameters["thigh_com"].fail("must be >= 0 m below the hip, got " + Number(p.thigh_com));
    if (!(p.gravity >= 0)) parameters["gravity"].fail("must be >= 0, got " + Number(p.gravity));
    if (!(p.leg_min > 0)) parameters["leg_min"].fail("must be positive, got " + Number(p.leg_min));
    RequireOrdered(parameters, "leg_min", p.leg_min, "leg_max", p.leg_max);
    RequireOrdered(parameters, "hip_min", p.hip_min, "hip_max", p.hip_max);
    RequireOrdered(parameters, "pitch_min", p.pitch_min, "pitch_max", p.pitch_max);
    return std::make_shared<PlanarHopper>(p);
  }
  if (name == "planar_biped") {
    PlanarBiped::Parameters p;
    ApplyParameters(parameters, {{"torso_mass", &p.torso_mass},
                                 {"torso_inertia", &p.torso_inertia},
                                 {"torso_com", &p.torso_com},
                                 {"torso_length", &p.torso_length},
                                 {"thigh_mass", &p.thigh_mass},
                                 {"thigh_inertia", &p.thigh_inertia},
                                 {"thigh_com", &p.thigh_com},
                                 {"thigh_length", &p.thigh_length},
                                 {"shin_mass", &p.shin_mass},
                                 {"shin_inertia", &p.shin_inertia},
                                 {"shin_com", &p.shin_com},
                                 {"shin_length", &p.shin_length},
                                 {"hip_min", &p.hip_min},
                                 {"hip_max", &p.hip_max},
                                 {"knee_min", &p.knee_min},
                                 {"knee_max", &p.knee_max},
                                 {"pitch_min", &p.pitch_min},
                                 {"pitch_max", &p.pitch_max},
                                 {"hip_torque_max", &p.hip_torque_max},
                                 {"knee_torque_max", &p.knee_torque_max},
                                 {"gravity", &p.gravity}});
    RequirePositive(parameters, {{"torso_mass", p.torso_mass},
                                 {"torso_inertia", p.torso_inertia},
                                 {"torso_length", p.torso_length},
                                 {"thigh_mass", p.thigh_mass},
                                 {"thigh_inertia", p.thigh_inertia},
                                 {"thigh_length", p.thigh_length},
                                 {"shin_mass", p.shin_mass},
                                 {"shin_inertia", p.shin_inertia},
                                 {"shin_length", p.shin_length},
                                 {"hip_torque_max", p.hip_torque_max},
                                 {"knee_torque_max", p.knee_torque_max}});
    if (!(p.gravity >= 0)) parameters["gravity"].fail("must be >= 0, got " + Number(p.gravity));
    RequireOrdered(parameters, "hip_min", p.hip_min, "hip_max", p.hip_max);
    RequireOrdered(parameters, "knee_min", p.knee_min, "knee_max", p.knee_max);
    RequireOrdered(parameters, "pitch_min", p.pitch_min, "pitch_max", p.pitch_max);
    return std::make_shared<PlanarBiped>(p);
  }
  throw ProblemError("model", "unknown model '" + Excerpt(name) +
                                  "' (expected bouncing_ball, planar_hopper, planar_biped or quadruped)");
}

/// "initial.q[2] (pitch)".
std::string CoordinateField(const Field& q, const ContactModel& model, int i) {
  return q.at(static_cast<size_t>(i)).path + " (" + model.coordinate_names()[static_cast<size_t>(i)] + ")";
}

/// What the fields say together: the start within the joint limits and out of the terrain, the
/// goal within the limits and not inside the terrain. A contradiction would only show after a
/// full solve (or end "valid" with a leg at -1 m).
void CheckConsistency(const ProblemDefinition& def, const Field& init, const Field& fin) {
  const ContactModel& model = *def.model;
  const CitoSpec& s = def.spec;
  const Eigen::VectorXd lo = model.q_lower(), hi = model.q_upper();
  auto within_limits = [&](const Eigen::VectorXd& q, const Field& field) {
    for (int i = 0; i < model.nq(); ++i) {
      if (std::isnan(q[i])) continue;  // free in the goal
      if (q[i] < lo[i] || q[i] > hi[i])
        throw ProblemError(CoordinateField(field, model, i), Number(q[i]) + " is outside the model's limits [" +
                                                                 Number(lo[i]) + ", " + Number(hi[i]) + "]");
    }
  };
  within_limits(s.q_initial, init["q"]);
  // The start: every contact and collision point out of the terrain (its gap >= 0, 1 mm slack).
  constexpr double kSlack = 1e-3;
  const int points = model.num_contacts() + model.num_collision_points();
  for (int c = 0; c < points; ++c) {
    double p[2];
    model.ContactPoint(s.q_initial.data(), c, p);
    const double radius = c < model.num_contacts() ? model.contact_radius(c) : 0.0;
    const double gap = s.terrain.SignedDistance(p[0], p[1]) - radius;
    if (gap < -kSlack)
      init["q"].fail("the start puts the robot's " + std::string(c < model.num_contacts() ? "contact " : "point ") +
                     std::to_string(c) + " at (" + Number(p[0]) + ", " + Number(p[1]) + "), " + Number(-gap) +
                     " m inside the terrain");
  }
  if (!fin.has("q")) return;
  within_limits(s.q_final, fin["q"]);
  // The goal: a given base position (x, z) must not be inside the terrain; a fully given goal
  // must keep every point out of it, as the start.
  const auto names = model.coordinate_names();
  const auto x = std::find(names.begin(), names.end(), "x"), z = std::find(names.begin(), names.end(), "z");
  if (x != names.end() && z != names.end()) {
    const double gx = s.q_final[x - names.begin()], gz = s.q_final[z - names.begin()];
    if (!std::isnan(gx) && !std::isnan(gz) && s.terrain.SignedDistance(gx, gz) < 0)
      fin["q"].fail("the goal's (x, z) = (" + Number(gx) + ", " + Number(gz) + ") is inside the terrain");
  }
  // Standing on two or more contacts with every coordinate but z given over-determines the
  // pose: each standing contact fixes z (by its gap on the face under it), and unless they agree
  // the goal cannot hold. A biped's joint angles rounded to four digits left its feet 1e-5 m
  // apart in height, and the solve ran a minute to end infeasible.
  if (z != names.end() && !s.final_standing.empty()) {
    const int zi = static_cast<int>(z - names.begin());
    Eigen::VectorXd q = s.q_final;
    bool all_given = true;
    for (int i = 0; i < model.nq(); ++i) all_given = all_given && (i == zi || !std::isnan(q[i]));
    q[zi] = std::isnan(q[zi]) ? 0.0 : q[zi];
    std::vector<std::pair<int, double>> heights;  // (contact, the base z that puts it on the terrain)
    for (int c = 0; all_given && c < model.num_contacts() && c < static_cast<int>(s.final_standing.size()); ++c) {
      if (!s.final_standing[c]) continue;
      double p[2], nx = 0.0, nz = 0.0;
      model.ContactPoint(q.data(), c, p);
      const double gap = s.terrain.Distance(p[0], p[1], &nx, &nz) - model.contact_radius(c);
      if (std::abs(nz - 1.0) < 1e-9) heights.emplace_back(c, q[zi] - gap);  // on a face: the gap moves with z
    }
    for (size_t j = 1; j < heights.size(); ++j) {
      const double apart = std::abs(heights[j].second - heights[0].second);
      if (apart > 1e-6 + s.final_tolerance)
        fin["q"].fail("final.standing puts contacts " + std::to_string(heights[0].first) + " and " +
                      std::to_string(heights[j].first) + " on the terrain, but this pose needs the base at z = " +
                      Number(heights[0].second) + " and " + Number(heights[j].second) + " m for them (" +
                      Number(apart) + " m apart): give the joint angles to full precision, or leave one free");
    }
  }
  if (s.q_final.array().isNaN().any()) return;
  for (int c = 0; c < points; ++c) {
    double p[2];
    model.ContactPoint(s.q_final.data(), c, p);
    const double radius = c < model.num_contacts() ? model.contact_radius(c) : 0.0;
    if (s.terrain.SignedDistance(p[0], p[1]) - radius < -std::max(kSlack, s.final_tolerance))
      fin["q"].fail("the goal puts the robot's point " + std::to_string(c) + " at (" + Number(p[0]) + ", " +
                    Number(p[1]) + ") inside the terrain");
  }
}

}  // namespace

namespace problem_yaml {

void ReadSolveSettings(const Field& sv, SolveSettings& st) {
  if (sv.has("strategy")) {
    try {
      st.strategy = ParseComplementarityMethod(sv["strategy"].text());
    } catch (const std::invalid_argument& e) {
      sv["strategy"].fail(Excerpt(e.what(), 200));
    }
  }
  if (sv.has("backend")) {
    st.backend = sv["backend"].text();
    if (st.backend != "ipopt" && st.backend != "nlopt")
      sv["backend"].fail("expected ipopt or nlopt, got '" + Excerpt(st.backend) + "'");
  }
  if (sv.has("linear_solver")) {
    st.nlp.linear_solver = sv["linear_solver"].text();
    if (st.nlp.linear_solver != "ldl" && st.nlp.linear_solver != "mumps")
      sv["linear_solver"].fail("expected ldl or mumps, got '" + Excerpt(st.nlp.linear_solver) + "'");
  }
  if (sv.has("max_iterations")) {
    st.nlp.max_iterations = sv["max_iterations"].integer();
    if (st.nlp.max_iterations <= 0 || st.nlp.max_iterations > 1000000)
      sv["max_iterations"].fail("must be in 1..1000000");
  }
  if (sv.has("hessian")) {
    const std::string h = sv["hessian"].text();
    if (h != "exact" && h != "lbfgs") sv["hessian"].fail("expected exact or lbfgs, got '" + Excerpt(h) + "'");
    st.nlp.exact_hessian = h == "exact";
  }
  if (sv.has("time_limit")) {
    // The whole solve's wall time (every stage and the endgame), ContinuationOptions::time_limit_s.
    st.continuation.time_limit_s = sv["time_limit"].number();
    if (!(st.continuation.time_limit_s > 0)) sv["time_limit"].fail("must be positive");
    st.nlp.max_cpu_seconds = st.continuation.time_limit_s;
  }
  if (sv.has("tolerance")) {
    st.nlp.tolerance = sv["tolerance"].number();
    if (!(st.nlp.tolerance > 0 && st.nlp.tolerance < 1)) sv["tolerance"].fail("must be in (0, 1)");
  }
}

std::vector<std::vector<bool>> ReadContactPhases(const Field& ph, int rows, const std::string& per, int steps,
                                                double dt) {
  if (!ph.node.IsSequence() || static_cast<int>(ph.node.size()) != rows)
    ph.fail("expected one list of phase durations " + per);
  std::vector<std::vector<bool>> schedule;
  for (int i = 0; i < rows; ++i) {
    const Field row = ph.at(i);
    if (!row.node.IsSequence() || row.node.size() == 0 || static_cast<int>(row.node.size()) > steps)
      row.fail("expected a list of 1 to steps (" + std::to_string(steps) +
               ") durations in s, alternating stance, swing, stance, ... from t = 0");
    const Eigen::VectorXd d = row.vector(static_cast<int>(row.node.size()), false);
    try {
      schedule.push_back(ScheduleFromPhases({std::vector<double>(d.data(), d.data() + d.size())}, steps, dt)[0]);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      row.fail(what.substr(what.find(": ") + 2));
    }
  }
  return schedule;
}

}  // namespace problem_yaml

std::string WithContactPhases(const std::string& yaml_text, const std::vector<std::vector<double>>& phases) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ProblemError("problem", std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw ProblemError("problem", "expected a mapping at the top level");
  if (phases.empty()) {
    if (root["contact"] && root["contact"].IsMap()) root["contact"].remove("phases");
    // The footholds start needs a gait: without one the default cold start.
    if (root["solver"] && root["solver"].IsMap() && root["solver"]["initial_guess"] &&
        root["solver"]["initial_guess"].IsScalar() && root["solver"]["initial_guess"].Scalar() == "footholds")
      root["solver"].remove("initial_guess");
  } else {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& c : phases) {
      YAML::Node row(YAML::NodeType::Sequence);
      for (double d : c) row.push_back(d);
      row.SetStyle(YAML::EmitterStyle::Flow);
      list.push_back(row);
    }
    list.SetStyle(YAML::EmitterStyle::Flow);
    root["contact"]["phases"] = list;
  }
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  return std::string(out.c_str()) + "\n";
}

bool HasContactPhases(const std::string& yaml_text) {
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    return root.IsMap() && root["contact"] && root["contact"].IsMap() && root["contact"]["phases"];
  } catch (const YAML::Exception&) {
    return false;
  }
}

std::shared_ptr<const ContactModel> MakeModel(const std::string& name, const std::string& parameters_yaml) {
  return BuildModel(name, Field{parameters_yaml.empty() ? YAML::Node() : LoadYaml(parameters_yaml, "parameters"),
                                "parameters"});
}

ProblemDefinition ParseProblem(const std::string& yaml_text, const std::string& source) {
  const Field root{LoadYaml(yaml_text, source), ""};
  if (!root.node.IsMap()) throw ProblemError(source, "expected a YAML mapping at the top level");
  try {
    root.expect_map(
        {"model", "parameters", "horizon", "terrain", "friction", "contact", "initial", "final", "costs", "solver"});
    ProblemDefinition def;
    if (!root.has("model")) root["model"].fail("missing required field");
    if (root["model"].text() == "quadruped") return ParseQuadrupedProblem(root);
    def.model = BuildModel(root["model"].text(), root["parameters"]);
    const int nq = def.model->nq(), nu = def.model->nu(), nc = def.model->num_contacts();
    CitoSpec& s = def.spec;
    s.model = def.model->name();

    const Field horizon = root["horizon"];
    horizon.expect_map({"steps", "dt", "swept_samples", "post_impulse_samples", "integrator", "inputs"});
    s.steps = horizon["steps"].integer();
    if (s.steps <= 0) horizon["steps"].fail("must be a positive integer, got " + std::to_string(s.steps));
    if (s.steps > kMaxSteps)
      horizon["steps"].fail("at most " + std::to_string(kMaxSteps) + ", got " + std::to_string(s.steps));
    s.dt = horizon["dt"].number();
    if (!(s.dt > 0.0 && s.dt <= 1.0)) horizon["dt"].fail("must be in (0, 1] s");
    if (horizon.has("integrator")) {
      s.integrator = horizon["integrator"].choice({"semi_implicit_euler", "variational_midpoint"}) == 0
                         ? Integrator::kSemiImplicitEuler
                         : Integrator::kVariationalMidpoint;
    }
    if (horizon.has("inputs")) {
      s.linear_inputs = horizon["inputs"].choice({"zero_order_hold", "linear"}) == 1;
      if (s.linear_inputs && s.integrator != Integrator::kVariationalMidpoint)
        horizon["inputs"].fail("linear inputs need integrator: variational_midpoint");
    }
    if (horizon.has("post_impulse_samples")) {
      s.post_impulse_samples = horizon["post_impulse_samples"].integer();
      if (s.post_impulse_samples < 0 || s.post_impulse_samples > 8)
        horizon["post_impulse_samples"].fail("must be an integer in [0, 8], got " +
                                             std::to_string(s.post_impulse_samples));
    }
    if (horizon.has("swept_samples")) {
      s.swept_samples = horizon["swept_samples"].integer();
      if (s.swept_samples < 0 || s.swept_samples > 8)
        horizon["swept_samples"].fail("must be an integer in [0, 8], got " + std::to_string(s.swept_samples));
    }

    if (root.has("terrain")) {
      std::vector<TerrainBox> boxes;
      const auto [ground, r] =
          ReadTerrainSection(root["terrain"], {"x_min", "x_max", "height"}, [&](const Field& e, double radius) {
            const TerrainBox box{e["x_min"].number(), e["x_max"].number(), e["height"].number()};
            if (!(box.x_max - box.x_min >= 2.0 * radius))
              e["x_max"].fail("the box must be at least 2 edge_radius wide (x_max - x_min >= " + Number(2.0 * radius) +
                              " m), got x_min " + Number(box.x_min) + ", x_max " + Number(box.x_max));
            boxes.push_back(box);
          });
      s.terrain = Terrain(boxes, r, ground);
    }

    if (root.has("contact")) {
      const Field c = root["contact"];
      c.expect_map({"slip", "max_touchdown_speed", "swing_clearance", "phases"});
      if (c.has("phases")) {
        // The phase-based variant (59.9): per contact, durations alternating stance, swing, ...
        s.contact_schedule =
            ReadContactPhases(c["phases"], nc, "per contact (" + std::to_string(nc) + ")", s.steps, s.dt);
      }
      if (c.has("swing_clearance")) {
        s.swing_clearance = c["swing_clearance"].number();
        if (!(s.swing_clearance >= 0.0 && s.swing_clearance <= 0.5))
          c["swing_clearance"].fail("must be in [0, 0.5] m, got " + Number(s.swing_clearance));
      }
      if (c.has("slip")) {
        s.no_slip = c["slip"].choice({"free", "none"}) == 1;
      }
      if (c.has("max_touchdown_speed")) {
        s.max_touchdown_speed = c["max_touchdown_speed"].number();
        if (!(s.max_touchdown_speed > 0.0 && s.max_touchdown_speed <= 100.0))
          c["max_touchdown_speed"].fail("must be in (0, 100] m/s, got " + Number(s.max_touchdown_speed));
      }
    }
    if (root.has("friction")) {
      const Field f = root["friction"];
      f.expect_map({"mu", "model"});
      s.mu = f["mu"].number_or(s.mu);
      if (!(s.mu >= 0.0)) f["mu"].fail("must be >= 0, got " + std::to_string(s.mu));
      if (s.mu > 10.0) f["mu"].fail("must be at most 10");
      if (f.has("model")) {
        s.friction = f["model"].choice({"cone", "pyramid"}) == 0 ? FrictionModel::kCone : FrictionModel::kPyramid;
      }
    }

    const Field init = root["initial"];
    init.expect_map({"q", "v", "v_bound"});
    s.q_initial = init["q"].vector(nq, false);
    s.v_initial = init.has("v") ? init["v"].vector(nq, true) : Eigen::VectorXd::Zero(nq);
    s.v_initial_bound = init.has("v_bound") ? init["v_bound"].vector(nq, false) : Eigen::VectorXd::Constant(nq, 10.0);
    if (s.v_initial_bound.minCoeff() < 0) init["v_bound"].fail("must be >= 0");

    s.q_final = Eigen::VectorXd::Constant(nq, NAN);
    s.v_final = Eigen::VectorXd::Constant(nq, NAN);
    if (root.has("final")) {
      const Field fin = root["final"];
      fin.expect_map({"q", "v", "tolerance", "contact_x", "standing", "hold"});
      if (fin.has("q")) s.q_final = fin["q"].vector(nq, true);
      if (fin.has("v")) s.v_final = fin["v"].vector(nq, true);
      s.final_tolerance = fin["tolerance"].number_or(0.0);
      if (s.final_tolerance < 0) fin["tolerance"].fail("must be >= 0");
      if (fin.has("contact_x")) {
        const Field cx = fin["contact_x"];
        if (!cx.node.IsSequence() || static_cast<int>(cx.node.size()) != nc)
          cx.fail("expected one [x_min, x_max] per contact (" + std::to_string(nc) + ")");
        for (int c = 0; c < nc; ++c) {
          const Eigen::VectorXd r = cx.at(c).vector(2, true);
          if (r[0] > r[1]) cx.at(c).fail("x_min exceeds x_max");
          s.final_contact_x.emplace_back(r[0], r[1]);
        }
      }
      if (fin.has("standing")) {
        const Field st = fin["standing"];
        if (!st.node.IsSequence() || static_cast<int>(st.node.size()) != nc)
          st.fail("expected one true or false per contact (" + std::to_string(nc) + ")");
        for (int c = 0; c < nc; ++c) {
          s.final_standing.push_back(st.at(c).boolean());
        }
      }
      if (fin.has("hold")) {
        s.final_hold = fin["hold"].number();
        if (!(s.final_hold >= 0.0 && s.final_hold <= s.steps * s.dt))
          fin["hold"].fail("must be in [0, steps * dt] s, got " + Number(s.final_hold));
        if (s.final_hold > 0.0 && !fin.has("v")) fin["hold"].fail("needs final.v: the velocity the plan ends still at");
      }
    }

    for (int c = 0; c < static_cast<int>(s.contact_schedule.size()) && c < static_cast<int>(s.final_standing.size()); ++c)
      if (s.final_standing[c] && !s.contact_schedule[c].back())
        root["contact"]["phases"].at(c).fail("final.standing puts contact " + std::to_string(c) +
                                             " on the terrain at the end, but its last phase is a swing");
    if (root.has("costs")) {
      const Field c = root["costs"];
      c.expect_map({"effort", "goal", "q_goal", "force_rate", "launch", "friction_multiplier"});
      if (c.has("effort")) s.weights.effort = c["effort"].vector(nu, false);
      s.weights.goal = c["goal"].number_or(0.0);
      if (c.has("q_goal")) s.weights.q_goal = c["q_goal"].vector(nq, true);
      s.weights.force_rate = c["force_rate"].number_or(0.0);
      s.weights.launch = c["launch"].number_or(0.0);
      s.weights.friction_multiplier = c["friction_multiplier"].number_or(s.weights.friction_multiplier);
      for (const char* k : {"goal", "force_rate", "launch", "friction_multiplier"})
        if (c.has(k) && c[k].number() < 0) c[k].fail("must be >= 0");
      if (s.weights.effort.size() && s.weights.effort.minCoeff() < 0) c["effort"].fail("must be >= 0");
    }

    SolveSettings& st = def.settings;
    if (root.has("solver")) {
      const Field sv = root["solver"];
      sv.expect_map({"strategy", "backend", "linear_solver", "max_iterations", "hessian", "time_limit", "tolerance",
                     "initial_guess", "flight_time"});
      if (sv.has("initial_guess")) {
        s.initial_guess = static_cast<InitialGuessShape>(sv["initial_guess"].choice({"straight_line", "flight", "footholds"}));
        const std::string why = InitialGuessShapeError(*def.model, s.initial_guess);
        if (!why.empty()) sv["initial_guess"].fail(why);
        if (s.initial_guess == InitialGuessShape::kFootholds && s.contact_schedule.empty())
          sv["initial_guess"].fail("footholds needs a gait: contact.phases");
      }
      if (sv.has("flight_time")) {
        if (s.initial_guess != InitialGuessShape::kFlight) sv["flight_time"].fail("only with initial_guess: flight");
        s.guess_flight_time = sv["flight_time"].number();
        const double longest = (s.steps - 2) * s.dt;
        if (!(s.guess_flight_time >= s.dt && s.guess_flight_time <= longest))
          sv["flight_time"].fail("must be in [dt, (steps - 2) dt] = [" + std::to_string(s.dt) + ", " +
                                 std::to_string(longest) + "] s");
      }
      ReadSolveSettings(sv, st);
    }
    // Reject absurd sizes before building anything large.
    const long long vars = static_cast<long long>(s.steps) * (2 * nq + nu + 12 * nc);
    if (vars > kMaxDecisionVariables)
      horizon["steps"].fail("the problem would have about " + std::to_string(vars) + " variables (limit " +
                            std::to_string(kMaxDecisionVariables) + ")");
    CheckConsistency(def, init, root["final"]);
    return def;
  } catch (const YAML::Exception& e) {
    throw ProblemError(source, std::string("malformed YAML: ") + e.what());
  }
}

std::string InitialGuessShapeError(const ContactModel& model, InitialGuessShape shape) {
  if (shape == InitialGuessShape::kStraightLine) return {};
  const auto names = model.coordinate_names();
  const bool flight = shape == InitialGuessShape::kFlight;
  // footholds moves the joints after a planar floating base (x, z, pitch) by inverse kinematics.
  if (model.nu() > 0 && model.num_contacts() > 0 && names.size() >= 2 && names[0] == "x" && names[1] == "z" &&
      (flight || (names.size() >= 4 && names[2] == "pitch")))
    return {};
  return std::string(flight ? "flight needs a floating base (x, z)" : "footholds needs a floating base (x, z, pitch) and joints") +
         " with actuators and contacts; model '" + model.name() + "' has not";
}

ProblemDefinition LoadProblemFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ProblemError(path, "cannot open problem file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ProblemError(path, "cannot read problem file");
  return ParseProblem(ss.str(), path);
}

}  // namespace footfall::cito
