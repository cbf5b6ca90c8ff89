#include "footfall/referee/referee.h"

#include "footfall/cito/plan/quadruped_plan.h"
#include "footfall/referee/quadruped_referee.h"
#include "time_varying_lqr.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace footfall::referee {

const char* ToString(InputInterpolation interpolation) {
  return interpolation == InputInterpolation::kLinear ? "linear" : "zero_order_hold";
}

const char* ToString(TrackingController controller) {
  switch (controller) {
    case TrackingController::kFeedForward: return "feed-forward";
    case TrackingController::kPd: return "pd";
    case TrackingController::kLqr: return "lqr";
    case TrackingController::kPdLqr: return "pd+lqr";
    case TrackingController::kAuto: return "auto";
  }
  return "?";
}

const std::map<std::string, TrackingController>& TrackingControllerNames() {
  static const std::map<std::string, TrackingController> names{{"pd", TrackingController::kPd},
                                                               {"lqr", TrackingController::kLqr},
                                                               {"pd+lqr", TrackingController::kPdLqr},
                                                               {"auto", TrackingController::kAuto}};
  return names;
}

RefereePlan RefereePlanFromJson(const std::string& text, const std::string& source) {
  RefereePlan out;
  out.source = source;
  try {
    out.plan = cito::PlanFromJson(text);
  } catch (const std::exception& e) {
    throw RefereeInputError(source + ": " + e.what());
  }
  // The core's reader checks the field (zero_order_hold | linear).
  out.interpolation =
      out.plan.input_interpolation == "linear" ? InputInterpolation::kLinear : InputInterpolation::kZeroOrderHold;
  return out;
}

RefereePlan ReadRefereePlan(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RefereeInputError(path + ": cannot open the plan file");
  std::ostringstream s;
  s << in.rdbuf();
  if (!in.good() && !in.eof()) throw RefereeInputError(path + ": cannot read the plan file");
  return RefereePlanFromJson(s.str(), path);
}

void CheckPlanFitsProblem(const RefereePlan& rp, const cito::ProblemDefinition& problem) {
  const cito::Plan& p = rp.plan;
  const std::string& src = rp.source;
  if (problem.quadruped) {
    if (p.model != "quadruped")
      throw RefereeInputError(src + ": model: plan is for '" + p.model + "', the problem is 'quadruped'");
    if (static_cast<int>(p.trajectory.size()) != problem.quadruped->steps + 1)
      throw RefereeInputError(src + ": trajectory: " + std::to_string(p.trajectory.size()) + " knots, the problem has " +
                              std::to_string(problem.quadruped->steps + 1) + " (horizon.steps + 1)");
    if (std::abs(p.dt - problem.quadruped->dt) > 1e-9)
      throw RefereeInputError(src + ": dt: " + std::to_string(p.dt) + " s, the problem has " +
                              std::to_string(problem.quadruped->dt) + " s");
    if (p.integrator != "newton_euler_trapezoidal")
      throw RefereeInputError(src + ": integrator: plan has '" + p.integrator +
                              "', the quadruped's is 'newton_euler_trapezoidal'");
    try {
      cito::QuadrupedKnotsOf(p);
    } catch (const std::invalid_argument& e) {
      throw RefereeInputError(src + ": trajectory: " + e.what());
    }
    return;
  }
  const cito::ContactModel& m = *problem.model;
  if (p.model != m.name())
    throw RefereeInputError(src + ": model: plan is for '" + p.model + "', the problem is '" + m.name() + "'");
  const int knots = static_cast<int>(p.trajectory.size());
  if (knots != problem.spec.steps + 1)
    throw RefereeInputError(src + ": trajectory: " + std::to_string(knots) + " knots, the problem needs " +
                            std::to_string(problem.spec.steps + 1) + " (horizon.steps + 1)");
  if (!(std::abs(p.dt - problem.spec.dt) <= 1e-9 * std::max(1.0, problem.spec.dt)))
    throw RefereeInputError(src + ": dt: plan has " + std::to_string(p.dt) + " s, the problem " +
                            std::to_string(problem.spec.dt) + " s (horizon.dt)");
  // The tracking reference reads its slopes by the integrator: the problem's, not the plan's claim.
  if (p.integrator != cito::ToString(problem.spec.integrator))
    throw RefereeInputError(src + ": integrator: plan has '" + p.integrator + "', the problem '" +
                            cito::ToString(problem.spec.integrator) + "' (horizon.integrator)");
  const int N = knots - 1;
  for (int k = 0; k <= N; ++k) {
    const cito::Knot& kn = p.trajectory[k];
    const std::string at = src + ": trajectory[" + std::to_string(k) + "].";
    auto expect = [&](const Eigen::VectorXd& x, int n, const char* name, bool may_be_empty) {
      if (x.size() == n || (may_be_empty && x.size() == 0)) {
        if (!x.allFinite()) throw RefereeInputError(at + name + ": not finite");
        return;
      }
      throw RefereeInputError(at + name + ": has " + std::to_string(x.size()) + " entries, model " + m.name() +
                              " needs " + std::to_string(n));
    };
    expect(kn.q, m.nq(), "q", false);
    expect(kn.v, m.nq(), "v", false);
    expect(kn.u, m.nu(), "u", k == N || m.nu() == 0);
    expect(kn.lambda_n, m.num_contacts(), "lambda_n", k == N);
  }
}

namespace {

/// Planned state and input at time t. Between knots q follows the cubic Hermite curve through
/// (q_k, s_k) and (q_{k+1}, s_{k+1}): exact for a constant acceleration (free flight), and the
/// plan's own positions at the knots whatever its integrator. The slope s_k is the plan's v_k,
/// or for a variational plan the central difference (q_{k+1} - q_{k-1}) / 2 dt: its knot
/// velocity is the momentum before the knot's impulse, not a rate of the motion (a foot
/// standing under a 180 N push reads 3.4 m/s, and PD's damping pushed with 270 N on it).
struct Reference {
  Reference(const cito::Plan& p, InputInterpolation i, int nu_, double dt_, int N_)
      : plan(p), interpolation(i), nu(nu_), dt(dt_), N(N_) {
    for (int k = 0; k <= N; ++k) slope.push_back(plan.trajectory[k].v);
    if (plan.integrator == "variational_midpoint")
      for (int k = 1; k < N; ++k)
        slope[k] = (plan.trajectory[k + 1].q - plan.trajectory[k - 1].q) / (2.0 * dt);
  }
  const cito::Plan& plan;
  InputInterpolation interpolation;
  int nu;
  double dt;
  int N;
  std::vector<Eigen::VectorXd> slope;

  void Locate(double t, int& k, double& s) const {
    k = std::clamp(static_cast<int>(std::floor(t / dt + 1e-9)), 0, N - 1);
    s = std::clamp(t / dt - k, 0.0, 1.0);
  }
  Eigen::VectorXd q(double t) const {
    int k;
    double s;
    Locate(t, k, s);
    const cito::Knot &a = plan.trajectory[k], &b = plan.trajectory[k + 1];
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
    const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
    return h00 * a.q + h10 * dt * slope[k] + h01 * b.q + h11 * dt * slope[k + 1];
  }
  /// dq/dt of the Hermite curve.
  Eigen::VectorXd v(double t) const {
    int k;
    double s;
    Locate(t, k, s);
    const cito::Knot &a = plan.trajectory[k], &b = plan.trajectory[k + 1];
    const double d00 = 6 * s * s - 6 * s, d10 = 3 * s * s - 4 * s + 1, d01 = -6 * s * s + 6 * s, d11 = 3 * s * s - 2 * s;
    return (d00 * a.q + d01 * b.q) / dt + d10 * slope[k] + d11 * slope[k + 1];
  }
  Eigen::VectorXd KnotInput(int k) const {
    const Eigen::VectorXd& u = plan.trajectory[k].u;
    return u.size() == nu ? u : Eigen::VectorXd::Zero(nu);
  }
  /// Input at time t inside step k (t is clamped into [t_k, t_{k+1}]).
  Eigen::VectorXd u(int k, double t) const {
    if (interpolation == InputInterpolation::kZeroOrderHold) return KnotInput(k);
    const double s = std::clamp(t / dt - k, 0.0, 1.0);
    return (1 - s) * KnotInput(k) + s * KnotInput(k + 1);
  }
};

/// One tracking run of the plan in MuJoCo.
struct TrackingRun {
  TrackingController controller = TrackingController::kPd;
  double max_base_error = 0.0, time_of_max_base_error = 0.0, final_base_error = 0.0, max_angle_error = 0.0;
  bool saturated = false;
  std::vector<std::vector<bool>> simulated_contact;
  double max_penetration = 0.0;
  Eigen::VectorXd q_end, v_end;
  std::vector<Eigen::VectorXd> q_knots;
  std::vector<bool> end_contact;  ///< per contact, MuJoCo's contact at t_N
};

/// Actuator a drives coordinate joint_of[a] (B's columns are unit vectors, mjcf.cc checks).
std::vector<int> ActuatedCoordinates(const cito::ContactModel& m) {
  const Eigen::MatrixXd B = m.InputMatrix();
  std::vector<int> out;
  for (int a = 0; a < B.cols(); ++a) {
    int j = 0;
    B.col(a).cwiseAbs().maxCoeff(&j);
    out.push_back(j);
  }
  return out;
}

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

RefereeReport JudgePlan(const cito::ProblemDefinition& problem, const cito::Plan& plan, const std::string& plan_json,
                        const RefereeOptions& options, const std::string& source) {
  RefereePlan rp;
  if (plan_json.find("\"input_interpolation\"") != std::string::npos) rp = RefereePlanFromJson(plan_json, source);
  rp.plan = plan;  // the caller's parse (and check) of the same text
  rp.source = source;
  CheckPlanFitsProblem(rp, problem);
  return RunReferee(problem, rp, options);
}

RefereeReport RunReferee(const cito::ProblemDefinition& problem, const RefereePlan& rp, const RefereeOptions& o) {
  if (problem.quadruped) {
    const QuadrupedRefereeOptions qo = QuadrupedOptionsOf(o);
    return RefereeReportOf(RunQuadrupedReferee(*problem.quadruped, cito::QuadrupedKnotsOf(rp.plan), qo),
                           *problem.quadruped, qo);
  }
  const cito::ContactModel& model = *problem.model;
  const cito::CitoSpec& spec = problem.spec;
  const cito::Plan& plan = rp.plan;
  const int N = spec.steps, nq = model.nq(), nu = model.nu(), nc = model.num_contacts();
  const double dt = spec.dt;

  RefereeReport r;
  r.model = model.name();
  r.steps = N;
  r.dt = dt;
  r.interpolation = rp.interpolation;
  r.substeps = std::max(1, static_cast<int>(std::ceil(dt / o.max_timestep - 1e-9)));
  r.timestep = dt / r.substeps;

  MjcfOptions mo = o.mjcf;
  mo.timestep = r.timestep;
  mo.detection_distance = std::max(mo.detection_distance, o.contact_distance);
  MujocoTwin twin(model, spec, mo);
  mjModel* m = twin.model();
  mjData* d = twin.data();
  const Reference ref(plan, rp.interpolation, nu, dt, N);
  const Eigen::VectorXd ul = model.u_lower(), uu = model.u_upper();
  const std::vector<int> actuated = ActuatedCoordinates(model);
  const double h = r.timestep;
  // The input over one MuJoCo step [t, t + h): held inputs at t; linear ones at the midpoint.
  auto input_at = [&](int k, double t) {
    return ref.u(k, rp.interpolation == InputInterpolation::kLinear ? t + 0.5 * h : t);
  };
  // Inputs beyond the actuator limits are clamped (a robot cannot exceed them); `saturated` tells.
  auto clamp_and_set = [&](const Eigen::VectorXd& u, bool& saturated) {
    for (int a = 0; a < nu; ++a) {
      if (u[a] < ul[a] || u[a] > uu[a]) saturated = true;
      d->ctrl[a] = std::clamp(u[a], ul[a], uu[a]);
    }
  };

  // (a) One-step defects.
  r.defect_position.assign(N, 0.0);
  r.defect_angle.assign(N, 0.0);
  for (int k = 0; k < N; ++k) {
    mj_resetData(m, d);
    twin.SetState(plan.trajectory[k].q, plan.trajectory[k].v);
    for (int j = 0; j < r.substeps; ++j) {
      clamp_and_set(input_at(k, k * dt + j * h), r.inputs_clamped);
      mj_step(m, d);
    }
    const Eigen::VectorXd gap = twin.q() - plan.trajectory[k + 1].q;
    for (int i = 0; i < nq; ++i) {
      double& slot = twin.is_angle(i) ? r.defect_angle[k] : r.defect_position[k];
      slot = std::max(slot, std::abs(gap[i]));
    }
    if (r.worst_defect_knot < 0 || r.defect_position[k] > r.max_defect_position) {
      r.max_defect_position = r.defect_position[k];
      r.worst_defect_knot = k;
    }
    r.max_defect_angle = std::max(r.max_defect_angle, r.defect_angle[k]);
  }

  // (b) Tracking from the initial state, (c) contacts on the way.
  const double weight_impulse = model.total_mass() * m->opt.gravity[2] * -1.0 * dt;
  r.planned_contact.assign(N, std::vector<bool>(nc, false));
  for (int k = 0; k < N; ++k)
    for (int c = 0; c < nc; ++c)
      r.planned_contact[k][c] = plan.trajectory[k].lambda_n[c] > o.contact_impulse * weight_impulse;
  // PD on each actuated joint towards the reference at t.
  auto pd_feedback = [&](double t) {
    Eigen::VectorXd u = Eigen::VectorXd::Zero(nu);
    const Eigen::VectorXd q = twin.q(), v = twin.v(), qr = ref.q(t), vr = ref.v(t);
    for (int a = 0; a < nu; ++a) {
      const int i = actuated[a];
      const bool angle = twin.is_angle(i);
      u[a] = (angle ? o.kp_angle : o.kp_length) * (qr[i] - q[i]) + (angle ? o.kd_angle : o.kd_length) * (vr[i] - v[i]);
    }
    return u;
  };
  // Time-varying LQR gains (TimeVaryingLqr), computed only when the LQR runs.
  std::vector<Eigen::MatrixXd> gains;
  auto lqr_gains = [&](bool inner_pd) {
    // MuJoCo's own map over one plan step, x_{k+1} = f_k(x_k, u_k + du), with the PD loop
    // inside for PD + LQR; inputs unclamped (a derivative, not a motion).
    auto step_map = [&](int k, const Eigen::VectorXd& x, const Eigen::VectorXd& du) {
      mj_resetData(m, d);
      twin.SetState(x.head(nq), x.tail(nq));
      for (int j = 0; j < r.substeps; ++j) {
        Eigen::VectorXd u = input_at(k, k * dt + j * h) + du;
        if (inner_pd) u += pd_feedback(k * dt + j * h);
        for (int a = 0; a < nu; ++a) d->ctrl[a] = u[a];
        mj_step(m, d);
      }
      Eigen::VectorXd y(2 * nq);
      y << twin.q(), twin.v();
      return y;
    };
    std::vector<Eigen::VectorXd> knots;
    for (int k = 0; k <= N; ++k) {
      Eigen::VectorXd x(2 * nq);
      x << plan.trajectory[k].q, ref.slope[k];
      knots.push_back(x);
    }
    Eigen::VectorXd state_scale(2 * nq), input_scale(nu);
    for (int i = 0; i < nq; ++i) {
      state_scale[i] = twin.is_angle(i) ? o.lqr_angle : o.lqr_length;
      state_scale[nq + i] = twin.is_angle(i) ? o.lqr_angular_velocity : o.lqr_velocity;
    }
    for (int a = 0; a < nu; ++a) input_scale[a] = o.lqr_input_share * (uu[a] - ul[a]);
    return TimeVaryingLqr(step_map, knots, nu, state_scale, input_scale, o.lqr_terminal);
  };
  // One tracking run from (q_0, v_0), at every MuJoCo step: the plan's feed-forward input plus
  // the controller's feedback towards the reference, clamped to the actuator limits.
  auto track = [&](TrackingController controller) {
    TrackingRun run;
    run.controller = controller;
    run.simulated_contact.assign(N, std::vector<bool>(nc, false));
    double deepest = 0.0;
    auto observe = [&](int interval) {  // after collision detection at a state of (t_interval, t_interval+1]
      deepest = std::min(deepest, twin.MinContactDistance());  // contacts in the gap are > 0
      if (interval >= 0 && interval < N)
        for (int c = 0; c < nc; ++c)
          if (twin.InContact(c, o.contact_distance)) run.simulated_contact[interval][c] = true;
    };
    // Errors are taken at the knots: the plan's own data (between knots it says nothing exact).
    auto track_error = [&](int k) {
      const Eigen::VectorXd q = twin.q(), qr = plan.trajectory[k].q;
      run.q_knots.push_back(q);
      const double e = std::hypot(q[0] - qr[0], q[1] - qr[1]);
      if (e > run.max_base_error) {
        run.max_base_error = e;
        run.time_of_max_base_error = k * dt;
      }
      for (int i = 0; i < nq; ++i)
        if (twin.is_angle(i)) run.max_angle_error = std::max(run.max_angle_error, std::abs(q[i] - qr[i]));
      return e;
    };
    mj_resetData(m, d);
    twin.SetState(plan.trajectory[0].q, plan.trajectory[0].v);
    track_error(0);
    for (int k = 0; k < N; ++k) {
      for (int j = 0; j < r.substeps; ++j) {
        const double t = k * dt + j * h;
        Eigen::VectorXd u = input_at(k, t);
        if (controller == TrackingController::kLqr || controller == TrackingController::kPdLqr) {
          Eigen::VectorXd e(2 * nq);
          e << ref.q(t) - twin.q(), ref.v(t) - twin.v();
          u += gains[k] * e;
        }
        if (controller == TrackingController::kPd || controller == TrackingController::kPdLqr) u += pd_feedback(t);
        clamp_and_set(u, run.saturated);
        mj_step(m, d);  // its contacts are those of the state at t
        observe(j == 0 ? k - 1 : k);
      }
      if (k + 1 < N) track_error(k + 1);
    }
    mj_forward(m, d);  // contacts of the final state
    observe(N - 1);
    run.final_base_error = track_error(N);
    run.max_penetration = -deepest;
    run.q_end = twin.q();
    run.v_end = twin.v();
    for (int c = 0; c < nc; ++c) run.end_contact.push_back(twin.InContact(c, o.contact_distance));
    return run;
  };
  // PD first (auto). Where it does not keep the base within bounds, the LQR alone and on top
  // of PD (its gains from the step map with the PD loop inside), and the best run counts. PD on
  // the joints does not balance the unactuated pitch of a hopper in stance (a standing hopper
  // tilted by 0.03 rad drifts 4.4 cm in 1 s under PD, 3.8 mm under the LQR); the LQR alone
  // lets the fast joint modes ring between knots where PD holds them (hopper_block_towr relax:
  // LQR 0.49 m, PD + LQR 0.06 m; hopper_hop_towr fb: 0.12 and 0.16 m).
  auto run_with = [&](TrackingController c) {
    if (c == TrackingController::kLqr || c == TrackingController::kPdLqr)
      gains = lqr_gains(c == TrackingController::kPdLqr);
    return track(c);
  };
  TrackingRun run;
  if (!o.feedback || nu == 0) {
    run = run_with(TrackingController::kFeedForward);
  } else if (o.controller != TrackingController::kAuto) {
    run = run_with(o.controller);
  } else {
    run = run_with(TrackingController::kPd);
    if (run.max_base_error > o.max_base_error) {
      r.pd_max_base_error = run.max_base_error;
      for (TrackingController c : {TrackingController::kLqr, TrackingController::kPdLqr}) {
        if (run.max_base_error <= o.max_base_error) break;
        TrackingRun other = run_with(c);
        if (other.max_base_error < run.max_base_error) run = std::move(other);
      }
    }
  }
  r.controller = ToString(run.controller);
  r.max_base_error = run.max_base_error;
  r.time_of_max_base_error = run.time_of_max_base_error;
  r.final_base_error = run.final_base_error;
  r.max_angle_error = run.max_angle_error;
  r.q_tracked = run.q_knots;
  r.saturated = run.saturated;
  r.simulated_contact = run.simulated_contact;
  r.max_penetration = run.max_penetration;
  r.q_end = run.q_end;
  r.v_end = run.v_end;
  for (int k = 0; k < N; ++k)
    for (int c = 0; c < nc; ++c)
      if (r.planned_contact[k][c] != r.simulated_contact[k][c]) ++r.contact_mismatches;

  // (c) The task.
  const std::vector<std::string> names = model.coordinate_names();
  for (int i = 0; i < nq; ++i) {
    if (spec.q_final.size() == nq && !std::isnan(spec.q_final[i])) {
      const double tol = std::max(spec.final_tolerance, twin.is_angle(i) ? o.angle_tolerance : o.position_tolerance);
      r.task.push_back({"q_final." + names[i], r.q_end[i], spec.q_final[i], tol,
                        std::abs(r.q_end[i] - spec.q_final[i]) <= tol});
    }
  }
  for (int i = 0; i < nq; ++i) {
    if (spec.v_final.size() == nq && !std::isnan(spec.v_final[i]))
      r.task.push_back({"v_final." + names[i], r.v_end[i], spec.v_final[i], o.velocity_tolerance,
                        std::abs(r.v_end[i] - spec.v_final[i]) <= o.velocity_tolerance});
  }
  for (int c = 0; c < nc && c < static_cast<int>(spec.final_contact_x.size()); ++c) {
    const auto [lo, hi] = spec.final_contact_x[c];
    if (std::isnan(lo) || std::isnan(hi)) continue;
    double p[2];
    model.ContactPoint(r.q_end.data(), c, p);
    const double tol = (hi - lo) / 2 + o.foothold_tolerance;
    r.task.push_back({"contact_x[" + std::to_string(c) + "]", p[0], (lo + hi) / 2, tol,
                      std::abs(p[0] - (lo + hi) / 2) <= tol});
  }
  for (int c = 0; c < nc; ++c) {
    // The plan ends standing on contact c if it pushes over the last step and its own phi at
    // q_N is (about) zero, as its complementarity phi(q_N) lambda_{N-1} = 0 says; or the task
    // demands it (final.standing).
    double foot[2];
    model.ContactPoint(plan.trajectory[N].q.data(), c, foot);
    const double phi_end = spec.terrain.SignedDistance(foot[0], foot[1]) - model.contact_radius(c);
    const bool required = c < static_cast<int>(spec.final_standing.size()) && spec.final_standing[c];
    if (!required && (!r.planned_contact[N - 1][c] || phi_end > o.contact_distance)) continue;
    const bool standing = run.end_contact[c];
    r.task.push_back({"standing[" + std::to_string(c) + "]", standing ? 1.0 : 0.0, 1.0, 0.0, standing});
  }
  r.task_success = std::all_of(r.task.begin(), r.task.end(), [](const TaskCheck& t) { return t.ok; });

  // Verdict.
  for (const TaskCheck& t : r.task)
    if (!t.ok)
      r.reasons.push_back("task: " + t.what + Fmt(" = %.4g, goal %.4g +- %.3g", t.value, t.target, t.tolerance));
  if (r.max_base_error > o.max_base_error)
    r.reasons.push_back(Fmt("tracking: base error %.4g m > %.4g m (at t = %.3f s)", r.max_base_error, o.max_base_error,
                            r.time_of_max_base_error));
  if (r.max_defect_position > o.max_position_defect)
    r.reasons.push_back(Fmt("defect: one-step position defect %.4g m > %.4g m (step %.0f)", r.max_defect_position,
                            o.max_position_defect, r.worst_defect_knot));
  r.pass = r.reasons.empty();
  return r;
}

std::string ReportToJson(const RefereeReport& r, const RefereeOptions& o) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["verdict"] = r.pass ? "pass" : "fail";
  j["reasons"] = r.reasons;
  j["model"] = r.model;
  j["steps"] = r.steps;
  j["dt"] = r.dt;
  j["input_interpolation"] = ToString(r.interpolation);
  j["mujoco"] = {{"version", mj_versionString()},
                 {"timestep", r.timestep},
                 {"substeps", r.substeps},
                 {"integrator", "Euler"},
                 {"cone", "elliptic"},
                 {"solref", o.mjcf.solref},
                 {"solimp", o.mjcf.solimp}};
  j["thresholds"] = {{"max_position_defect", o.max_position_defect}, {"max_base_error", o.max_base_error},
                     {"position_tolerance", o.position_tolerance}, {"angle_tolerance", o.angle_tolerance},
                     {"velocity_tolerance", o.velocity_tolerance}, {"foothold_tolerance", o.foothold_tolerance},
                     {"contact_impulse", o.contact_impulse}, {"contact_distance", o.contact_distance}};
  ordered_json per = ordered_json::array();
  for (int k = 0; k < r.steps; ++k) per.push_back({{"k", k}, {"position", r.defect_position[k]}, {"angle", r.defect_angle[k]}});
  j["defect"] = {{"max_position", r.max_defect_position}, {"max_angle", r.max_defect_angle},
                 {"worst_knot", r.worst_defect_knot}, {"inputs_clamped", r.inputs_clamped}, {"per_step", per}};
  ordered_json q_per_knot = ordered_json::array();
  for (const Eigen::VectorXd& q : r.q_tracked) q_per_knot.push_back(std::vector<double>(q.data(), q.data() + q.size()));
  j["tracking"] = {{"controller", r.controller},
                   {"pd_max_base_error", r.pd_max_base_error >= 0 ? ordered_json(r.pd_max_base_error) : ordered_json()},
                   {"max_base_error", r.max_base_error},
                   {"time_of_max_base_error", r.time_of_max_base_error},
                   {"final_base_error", r.final_base_error},
                   {"max_angle_error", r.max_angle_error},
                   {"saturated", r.saturated},
                   {"q_end", std::vector<double>(r.q_end.data(), r.q_end.data() + r.q_end.size())},
                   {"q_per_knot", q_per_knot},
                   {"v_end", std::vector<double>(r.v_end.data(), r.v_end.data() + r.v_end.size())}};
  ordered_json checks = ordered_json::array();
  for (const TaskCheck& t : r.task)
    checks.push_back({{"what", t.what}, {"value", t.value}, {"target", t.target}, {"tolerance", t.tolerance}, {"ok", t.ok}});
  j["task"] = {{"success", r.task_success}, {"checks", checks}};
  auto timeline = [](const std::vector<std::vector<bool>>& x) {
    std::vector<std::string> out;
    for (size_t c = 0; !x.empty() && c < x[0].size(); ++c) {
      std::string s;
      for (const auto& k : x) s += k[c] ? '#' : '.';
      out.push_back(s);
    }
    return out;
  };
  j["contacts"] = {{"planned", timeline(r.planned_contact)},
                   {"simulated", timeline(r.simulated_contact)},
                   {"mismatches", r.contact_mismatches}};
  j["max_penetration"] = r.max_penetration;
  return j.dump(1) + "\n";
}

std::string ReportSummary(const RefereeReport& r) {
  std::ostringstream s;
  s << "verdict: " << (r.pass ? "PASS" : "FAIL") << "  (" << r.model << ", " << r.steps << " steps of " << r.dt
    << " s; MuJoCo " << mj_versionString() << " at " << r.timestep * 1e3 << " ms, " << ToString(r.interpolation)
    << " inputs)\n";
  s << Fmt("  one-step defect: max %.3g m (step %.0f), %.3g rad\n", r.max_defect_position, r.worst_defect_knot,
           r.max_defect_angle);
  s << "  tracking (" << r.controller << "): "
    << Fmt("base error max %.3g m at t = %.3f s, final %.3g m", r.max_base_error, r.time_of_max_base_error,
           r.final_base_error)
    << Fmt(", angle error max %.3f rad", r.max_angle_error) << (r.saturated ? ", inputs saturated" : "")
    << (r.pd_max_base_error >= 0 ? Fmt(" (PD alone: %.3g m)", r.pd_max_base_error) : "") << "\n";
  s << "  task: " << (r.task_success ? "success" : "FAILED");
  for (const TaskCheck& t : r.task)
    if (!t.ok) s << "; " << t.what << Fmt(" = %.4g (goal %.4g +- %.3g)", t.value, t.target, t.tolerance);
  s << "\n";
  for (size_t c = 0; !r.planned_contact.empty() && c < r.planned_contact[0].size(); ++c) {
    std::string p, q;
    for (size_t k = 0; k < r.planned_contact.size(); ++k) {
      p += r.planned_contact[k][c] ? '#' : '.';
      q += r.simulated_contact[k][c] ? '#' : '.';
    }
    s << "  contact " << c << " planned   " << p << "\n  contact " << c << " simulated " << q << "\n";
  }
  s << "  contact mismatches: " << r.contact_mismatches << Fmt(", deepest penetration %.2e m\n", r.max_penetration);
  for (const std::string& why : r.reasons) s << "  why: " << why << "\n";
  return s.str();
}

}  // namespace footfall::referee
