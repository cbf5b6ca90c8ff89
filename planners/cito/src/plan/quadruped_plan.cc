#include "footfall/cito/plan/quadruped_plan.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace footfall::cito {

namespace {

constexpr int kFeet = SingleRigidBodyQuadruped::kFeet;
constexpr double kGravity = 9.81;

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// Fills lambda_n, lambda_t, phi and the contact vectors of plan.trajectory from `knots`.
void FillContactFields(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& knots, Plan& plan) {
  const size_t N = knots.size() - 1;
  for (size_t k = 0; k <= N; ++k) {
    Knot& kn = plan.trajectory[k];
    kn.lambda_n = Eigen::VectorXd::Zero(kFeet);
    kn.lambda_t = Eigen::VectorXd::Zero(kFeet);
    kn.phi.resize(kFeet);
    kn.contact_point.clear();
    kn.contact_normal.clear();
    kn.contact_impulse.clear();
    for (int i = 0; i < kFeet; ++i) {
      kn.phi[i] = spec.terrain.Distance(knots[k].feet[i].data());
      if (k == N) continue;
      const Eigen::Vector3d& p = knots[k + 1].feet[i];
      Eigen::Vector3d n;
      spec.terrain.Distance(p.data(), n.data());
      const Eigen::Vector3d& F = knots[k].impulse[i];
      kn.lambda_n[i] = n.dot(F);
      kn.lambda_t[i] = (F - n * kn.lambda_n[i]).norm();
      kn.contact_point.push_back(p);
      kn.contact_normal.push_back(n);
      kn.contact_impulse.push_back(F);
    }
  }
}

}  // namespace

std::vector<std::string> QuadrupedCoordinateNames() {
  std::vector<std::string> names{"x", "y", "z", "theta_x", "theta_y", "theta_z"};
  for (const std::string& foot : SingleRigidBodyQuadruped().foot_names)
    for (const char* axis : {"_x", "_y", "_z"}) names.push_back(foot + axis);
  return names;
}

Plan ToPlan(const QuadrupedSpec& spec, const QuadrupedPlan& q) {
  Plan plan;
  plan.model = "quadruped";
  plan.status = q.status;
  plan.message = q.message;
  plan.strategy = q.strategy;
  plan.solver = "ipopt";
  plan.cost = q.cost;
  plan.dt = spec.dt;
  plan.integrator = "newton_euler_trapezoidal";
  plan.iterations = q.iterations;
  plan.solve_time_s = q.solve_time_s;
  plan.solver_complementarity = q.solver_complementarity;
  plan.check = ToPlanCheck(q.check);
  if (q.trajectory.empty()) return plan;
  plan.trajectory.resize(q.trajectory.size());
  for (size_t k = 0; k < q.trajectory.size(); ++k) {
    const QuadrupedKnot& a = q.trajectory[k];
    Knot& kn = plan.trajectory[k];
    kn.t = a.t;
    kn.q.resize(kQuadrupedCoordinates);
    kn.q << a.r, a.theta, a.feet[0], a.feet[1], a.feet[2], a.feet[3];
    kn.v.resize(kQuadrupedVelocities);
    kn.v << a.v, a.w;
    kn.u.resize(0);
  }
  FillContactFields(spec, q.trajectory, plan);
  return plan;
}

std::vector<QuadrupedKnot> QuadrupedKnotsOf(const Plan& plan) {
  if (plan.trajectory.size() < 2) throw std::invalid_argument("the plan has " + std::to_string(plan.trajectory.size()) + " knots");
  const size_t N = plan.trajectory.size() - 1;
  std::vector<QuadrupedKnot> out(N + 1);
  for (size_t k = 0; k <= N; ++k) {
    const Knot& kn = plan.trajectory[k];
    const std::string at = "knot " + std::to_string(k) + ": ";
    if (kn.q.size() != kQuadrupedCoordinates)
      throw std::invalid_argument(at + "q has " + std::to_string(kn.q.size()) + " entries, the quadruped's has 18");
    if (kn.v.size() != kQuadrupedVelocities)
      throw std::invalid_argument(at + "v has " + std::to_string(kn.v.size()) + " entries, the quadruped's has 6");
    if (!kn.q.allFinite() || !kn.v.allFinite() || !std::isfinite(kn.t))
      throw std::invalid_argument(at + "t, q or v is not finite");
    QuadrupedKnot& a = out[k];
    a.t = kn.t;
    a.r = kn.q.segment<3>(0);
    a.theta = kn.q.segment<3>(3);
    a.v = kn.v.segment<3>(0);
    a.w = kn.v.segment<3>(3);
    for (int i = 0; i < kFeet; ++i) {
      a.feet[i] = kn.q.segment<3>(6 + 3 * i);
      a.impulse[i].setZero();
    }
    if (k == N) continue;
    if (kn.contact_impulse.size() != kFeet)
      throw std::invalid_argument(at + "contact_impulse needs 4 vectors [x, y, z] (LF, RF, LH, RH), got " +
                                  std::to_string(kn.contact_impulse.size()));
    for (int i = 0; i < kFeet; ++i) {
      if (kn.contact_impulse[i].size() != 3 || !kn.contact_impulse[i].allFinite())
        throw std::invalid_argument(at + "contact_impulse[" + std::to_string(i) + "] must be 3 finite numbers");
      a.impulse[i] = kn.contact_impulse[i];
    }
  }
  return out;
}

void RecomputeQuadrupedFields(const QuadrupedSpec& spec, Plan& plan) {
  FillContactFields(spec, QuadrupedKnotsOf(plan), plan);
}

PlanCheck ToPlanCheck(const QuadrupedCheck& c) {
  PlanCheck p;
  p.dynamics_residual = c.dynamics_residual;
  p.complementarity_residual = c.complementarity_residual;
  p.penetration = c.penetration;
  p.swept_penetration = std::max(c.penetration, c.swept_penetration);
  p.friction_violation = c.friction_violation;
  p.kinematic_violation = c.kinematic_violation;
  p.stance_slip = c.max_stance_slip;
  p.valid = c.valid;
  return p;
}

double QuadrupedTrajectoryCost(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& t) {
  const auto& w = spec.weights;
  const double h = spec.dt, weight = spec.robot.mass * kGravity * h;
  const int N = static_cast<int>(t.size()) - 1;
  double cost = 0.0;
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < kFeet; ++i) {
      cost += w.force / (weight * weight) * t[k].impulse[i].squaredNorm();
      if (k + 1 < N) cost += w.force_rate / (weight * weight) * (t[k + 1].impulse[i] - t[k].impulse[i]).squaredNorm();
      cost += w.foot_speed / h * (t[k + 1].feet[i] - t[k].feet[i]).squaredNorm();
    }
  for (int k = 1; k < N; ++k) cost += w.angular_velocity * h * t[k].w.squaredNorm();
  return cost;
}

TaskCheck CheckQuadrupedTask(const QuadrupedSpec& spec, const Plan& plan, double tol) {
  TaskCheck out;
  auto fail = [&](std::string what) { out.failures.push_back(std::move(what)); };
  if (plan.model != "quadruped") fail("model: the plan is for '" + plan.model + "', the request's is 'quadruped'");
  std::vector<QuadrupedKnot> t;
  try {
    t = QuadrupedKnotsOf(plan);
  } catch (const std::invalid_argument& e) {
    fail(std::string("knots: ") + e.what());
    return out;
  }
  const int N = spec.steps;
  if (static_cast<int>(t.size()) != N + 1) {
    fail("knots: the plan has " + std::to_string(t.size()) + ", the horizon " + std::to_string(N + 1));
    return out;
  }
  out.cost = QuadrupedTrajectoryCost(spec, t);
  if (std::abs(plan.dt - spec.dt) > tol * spec.dt) fail("dt: the plan's " + Num(plan.dt) + " s, the request's " + Num(spec.dt) + " s");
  for (int k = 0; k <= N; ++k)
    if (!(std::abs(t[k].t - k * spec.dt) <= tol * std::max(1.0, k * spec.dt))) {
      fail("t[" + std::to_string(k) + "]: " + Num(t[k].t) + " s, the horizon has " + Num(k * spec.dt) + " s");
      break;
    }
  const char* axis[3] = {"x", "y", "z"};
  auto expect = [&](const std::string& field, const Eigen::Vector3d& got, const Eigen::Vector3d& want) {
    for (int j = 0; j < 3; ++j)
      if (std::isfinite(want[j]) && !(std::abs(got[j] - want[j]) <= tol))
        fail(field + "[" + std::to_string(j) + "] (" + axis[j] + "): the plan has " + Num(got[j]) + ", the request " +
             Num(want[j]));
  };
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  expect("initial.base", t[0].r, spec.base_initial);
  expect("initial.rotation", t[0].theta, spec.theta_initial);
  expect("initial velocity", t[0].v, zero);
  expect("initial angular velocity", t[0].w, zero);
  const auto feet = InitialFootholds(spec);
  for (int i = 0; i < kFeet; ++i) expect("initial.feet[" + std::to_string(i) + "]", t[0].feet[i], feet[i]);
  expect("final.base", t[N].r, spec.base_final);
  expect("final.rotation", t[N].theta, spec.theta_final);
  // At rest over the last step (the transcription's boundary: the feet carry m g h there).
  for (int k : {N - 1, N}) {
    expect("final velocity at knot " + std::to_string(k), t[k].v, zero);
    expect("final angular velocity at knot " + std::to_string(k), t[k].w, zero);
  }
  for (int i = 0; i < kFeet; ++i) {
    const double phi = spec.terrain.Distance(t[N].feet[i].data());
    if (!(std::abs(phi) <= tol))
      fail("final feet: foot " + spec.robot.foot_names[i] + " ends " + Num(phi) + " m from the terrain");
  }
  const double step = spec.max_foot_speed * spec.dt;
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < kFeet; ++i)
      if ((t[k + 1].feet[i] - t[k].feet[i]).cwiseAbs().maxCoeff() > step + tol) {
        fail("contact.max_foot_speed: foot " + spec.robot.foot_names[i] + " moves faster than " +
             Num(spec.max_foot_speed) + " m/s over step " + std::to_string(k));
        k = N;
        break;
      }
  if (plan.cost < out.cost - tol * std::max(1.0, std::abs(out.cost)))
    fail("cost: the plan claims " + Num(plan.cost) + ", its trajectory costs " + Num(out.cost));
  return out;
}

}  // namespace footfall::cito
