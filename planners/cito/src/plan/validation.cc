#include "footfall/cito/plan/validation.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <stdexcept>
#include <vector>

#include "footfall/cito/terrain/contact_geometry.h"
#include "footfall/cito/transcription/cito_blocks.h"

namespace footfall::cito {

namespace {

constexpr int kSweptSubsteps = 10;     // configurations per step, knots included
constexpr int kPointsPerSegment = 16;  // samples along a link
constexpr double kClosedGap = 1e-4;      // m: a contact this close at both ends of a step stands
constexpr double kStanceImpulse = 1e-3;  // share of m g h: an impulse that holds a standing contact

// Deepest penetration of the contacts and the collision segments over the motion, linear in
// q between knots (as q_{k+1} = q_k + h v_{k+1} moves), against the exact terrain. For a
// variational plan the contacts are also followed along the motion the step stands for: the
// constant-acceleration path from q_k at the post-impulse velocity to q_{k+1} (a lift-off foot
// moving down at a knot dips into the ground within the step).
//
// A contact closed at both ends of a step (phi <= kClosedGap at q_k and q_{k+1}) is in stance
// over it: the contact, not the joint interpolation, holds its point. Linear in q, a foot
// pivoting about its point dips under the ground by about L dtheta^2 / 8 (0.9 mm for the hopper's
// leg turning 0.11 rad in a 0.02 s step), and so does the leg near it: no tunnelling. So in such a
// step the base (a planar floating base's x, z) is shifted at each sample to keep the stance
// contacts' centres on the chord between their two positions (the mean shift, for several): the
// robot turns about its standing foot. A foot that slides over a corner (from the ground onto a
// box top) still cuts through the box along its chord, and a leg that sweeps through a corner
// about a standing foot is still seen. The constant-acceleration path is skipped for a standing
// contact only where the step's impulse holds it (lambda_n > kStanceImpulse m g h): without one a
// contact moving into the ground at a knot does dip within the step.
double SweptPenetration(const Plan& plan, const ContactModel& model, const Terrain& terrain) {
  const int N = static_cast<int>(plan.trajectory.size()) - 1;
  const int nc = model.num_contacts();
  const bool variational = plan.integrator == ToString(Integrator::kVariationalMidpoint);
  const auto names = model.coordinate_names();
  const bool floating_base = model.nq() >= 2 && names[0] == "x" && names[1] == "z";
  const double stance_impulse = kStanceImpulse * model.total_mass() * 9.81 * plan.dt;
  double deepest = 0.0;
  Eigen::VectorXd q;
  std::vector<Eigen::Vector2d> from(nc), to(nc);
  std::vector<bool> stance(nc), held(nc);
  for (int k = 0; k < N; ++k) {
    const Knot &ka = plan.trajectory[k], &kb = plan.trajectory[k + 1];
    const Eigen::VectorXd& a = ka.q;
    const Eigen::VectorXd& b = kb.q;
    const Eigen::VectorXd hw = variational ? Eigen::VectorXd(plan.dt * VelocityAfterImpulse(ka, kb.q, model, terrain))
                                           : Eigen::VectorXd();
    int standing = 0;
    for (int c = 0; c < nc; ++c) {
      const ContactGeometry ga = EvaluateContact(model, terrain, a.data(), c);
      const ContactGeometry gb = EvaluateContact(model, terrain, b.data(), c);
      from[c] = ga.centre;
      to[c] = gb.centre;
      stance[c] = floating_base && ga.phi <= kClosedGap && gb.phi <= kClosedGap;
      held[c] = stance[c] && ka.lambda_n.size() == nc && ka.lambda_n[c] > stance_impulse;
      standing += stance[c];
    }
    for (int j = 0; j < kSweptSubsteps; ++j) {
      const double s = static_cast<double>(j) / kSweptSubsteps;
      q = a + s * (b - a);
      if (standing > 0) {
        Eigen::Vector2d shift = Eigen::Vector2d::Zero();
        double p[2];
        for (int c = 0; c < nc; ++c)
          if (stance[c]) {
            model.ContactPoint(q.data(), c, p);
            shift += from[c] + s * (to[c] - from[c]) - Eigen::Vector2d(p[0], p[1]);
          }
        shift /= standing;
        q[0] += shift.x();
        q[1] += shift.y();
      }
      for (int c = 0; c < nc; ++c) deepest = std::max(deepest, -EvaluateContact(model, terrain, q.data(), c).phi);
      for (const Segment& seg : model.CollisionSegments(q.data()))
        for (int i = 0; i <= kPointsPerSegment; ++i) {
          const Eigen::Vector2d p = seg.from + (static_cast<double>(i) / kPointsPerSegment) * (seg.to - seg.from);
          deepest = std::max(deepest, -terrain.Distance(p.x(), p.y()));
        }
      if (!variational) continue;
      q = a + s * hw + s * s * (b - a - hw);
      for (int c = 0; c < nc; ++c)
        if (!held[c]) deepest = std::max(deepest, -EvaluateContact(model, terrain, q.data(), c).phi);
    }
  }
  return std::isfinite(deepest) ? deepest : INFINITY;
}

// Largest residual of the discrete Euler–Lagrange equations (start and end) of step a -> b,
// evaluated at the plan's numbers (the same formula as the NLP's DiscreteEulerLagrange: there
// is one definition of the integrator; MuJoCo is the independent check of the physics).
double VariationalResidual(const ContactModel& model, const CitoSpec& spec, const Knot& a, const Knot& b, bool linear) {
  const Eigen::MatrixXd B = model.InputMatrix();
  std::vector<double> x, y(model.nq());
  auto append = [&](const Eigen::VectorXd& v) { x.insert(x.end(), v.data(), v.data() + v.size()); };
  double worst = 0.0;
  for (bool end : {false, true}) {
    x.clear();
    append(a.q);
    if (end) {
      append(b.q);
      append(b.v);
    } else {
      append(a.v);
      append(b.q);
    }
    append(a.u);
    if (linear) append(b.u);
    if (!end) {
      append(a.lambda_n);
      append(a.lambda_t);
    }
    DiscreteEulerLagrange{&model, &spec.terrain, B, spec.dt, end, linear}(x.data(), y.data());
    for (double e : y) worst = std::isfinite(e) ? std::max(worst, std::abs(e)) : INFINITY;
  }
  return worst;
}

}  // namespace

Eigen::VectorXd VelocityAfterImpulse(const Knot& a, const Eigen::VectorXd& q_next, const ContactModel& model,
                                     const Terrain& terrain) {
  Eigen::MatrixXd M;
  model.MassMatrix(a.q.data(), M);
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(model.nq());
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;
  for (int c = 0; c < model.num_contacts() && c < a.lambda_n.size() && c < a.lambda_t.size(); ++c) {
    const ContactGeometry g = EvaluateContact(model, terrain, q_next.data(), c);
    model.ContactJacobian(q_next.data(), c, J);
    impulse += J.transpose() * (g.normal * a.lambda_n[c] + g.tangent * a.lambda_t[c]);
  }
  return a.v + M.ldlt().solve(impulse);
}

double TrajectoryCost(const Plan& plan, const ContactModel& model, const CitoSpec& spec) {
  const int N = spec.steps, nq = model.nq(), nu = model.nu(), nc = model.num_contacts();
  if (static_cast<int>(plan.trajectory.size()) != N + 1)
    throw std::invalid_argument("the plan has " + std::to_string(plan.trajectory.size()) + " knots, the problem " +
                                std::to_string(N + 1));
  for (int k = 0; k <= N; ++k) {
    const Knot& kn = plan.trajectory[static_cast<size_t>(k)];
    if (kn.q.size() != nq || kn.v.size() != nq || (k < N && (kn.u.size() != nu || kn.lambda_n.size() != nc ||
                                                            kn.lambda_t.size() != nc)))
      throw std::invalid_argument("knot " + std::to_string(k) + " has the wrong sizes");
  }
  const CostWeights& w = spec.weights;
  double cost = 0.0;
  if (w.effort.size() == nu && nu > 0)
    for (int k = 0; k < N; ++k)
      cost += spec.dt * (w.effort.array() * plan.trajectory[static_cast<size_t>(k)].u.array().square()).sum();
  if (w.goal > 0.0 && w.q_goal.size() == nq)
    for (int i = 0; i < nq; ++i)
      if (std::isfinite(w.q_goal[i])) cost += w.goal * std::pow(plan.trajectory.back().q[i] - w.q_goal[i], 2);
  if (w.launch > 0.0) cost += w.launch * plan.trajectory.front().v.squaredNorm();
  if (w.force_rate > 0.0 && nc > 0)
    for (int k = 0; k + 1 < N; ++k) {
      const Knot &a = plan.trajectory[static_cast<size_t>(k)], &b = plan.trajectory[static_cast<size_t>(k) + 1];
      cost += w.force_rate * ((b.lambda_n - a.lambda_n).squaredNorm() + (b.lambda_t - a.lambda_t).squaredNorm());
    }
  return cost;
}

TaskCheck CheckPlanMeetsTask(const Plan& plan, const ContactModel& model, const CitoSpec& spec, double tolerance) {
  TaskCheck out;
  auto fail = [&](std::string what) { out.failures.push_back(std::move(what)); };
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  if (plan.model != model.name()) fail("model: the plan is for '" + plan.model + "', the request's is '" + model.name() + "'");
  try {
    out.cost = TrajectoryCost(plan, model, spec);
  } catch (const std::invalid_argument& e) {
    fail(std::string("knots: ") + e.what());
    return out;  // nothing below can be read
  }
  const int N = spec.steps, nq = model.nq(), nu = model.nu();
  const auto names = model.coordinate_names(), inputs = model.input_names();
  auto coordinate = [&](const std::string& field, int i) { return field + "[" + std::to_string(i) + "] (" + names[i] + ")"; };
  // The horizon: t_k = k h_s (a plan stretched in time has the right knots at the wrong times).
  if (std::abs(plan.dt - spec.dt) > tolerance * spec.dt) fail("dt: the plan's " + num(plan.dt) + " s, the request's " + num(spec.dt) + " s");
  for (int k = 0; k <= N; ++k) {
    const double t = plan.trajectory[static_cast<size_t>(k)].t;
    if (!(std::abs(t - k * spec.dt) <= tolerance * std::max(1.0, k * spec.dt))) {
      fail("t[" + std::to_string(k) + "]: " + num(t) + " s, the horizon has " + num(k * spec.dt) + " s");
      break;
    }
  }
  const Knot &first = plan.trajectory.front(), &last = plan.trajectory.back();
  const int hold = N >= 1 ? FinalHoldSteps(spec) : 1;
  for (int i = 0; i < nq; ++i) {
    if (!(std::abs(first.q[i] - spec.q_initial[i]) <= tolerance))
      fail(coordinate("initial.q", i) + ": the plan starts at " + num(first.q[i]) + ", the request at " + num(spec.q_initial[i]));
    if (std::isfinite(spec.v_initial[i]) && !(std::abs(first.v[i] - spec.v_initial[i]) <= tolerance))
      fail(coordinate("initial.v", i) + ": " + num(first.v[i]) + ", the request's " + num(spec.v_initial[i]));
    if (!std::isfinite(spec.v_initial[i]) && spec.v_initial_bound.size() == nq &&
        !(std::abs(first.v[i]) <= spec.v_initial_bound[i] + tolerance))
      fail(coordinate("initial.v", i) + ": |" + num(first.v[i]) + "| over v_bound " + num(spec.v_initial_bound[i]));
    const double goal_tol = spec.final_tolerance + tolerance;
    if (std::isfinite(spec.q_final[i]) && !(std::abs(last.q[i] - spec.q_final[i]) <= goal_tol))
      fail(coordinate("final.q", i) + ": the plan ends at " + num(last.q[i]) + ", the goal is " + num(spec.q_final[i]));
    // The variational knot velocity precedes the knot's impulse (a body resting on the ground
    // arrives with -g h/2): final.v is the last step's motion there, as the transcription has it.
    auto velocity_at = [&](int k) {
      return spec.integrator == Integrator::kVariationalMidpoint && k >= 1
                 ? (plan.trajectory[static_cast<size_t>(k)].q[i] - plan.trajectory[static_cast<size_t>(k - 1)].q[i]) /
                       spec.dt
                 : plan.trajectory[static_cast<size_t>(k)].v[i];
    };
    const double v_end = velocity_at(N);
    if (std::isfinite(spec.v_final[i]) && !(std::abs(v_end - spec.v_final[i]) <= goal_tol))
      fail(coordinate("final.v", i) + ": " + num(v_end) + ", the goal's " + num(spec.v_final[i]));
    // Standing is an equilibrium, and final.hold a still end: the goal velocity holds over the
    // last FinalHoldSteps steps (the transcription's FinalEquilibrium), so the last knot is not
    // the apex of a hop that grazes the ground, nor a landing in the final pose.
    for (int j = 2; j <= hold && std::isfinite(spec.v_final[i]); ++j) {
      const double v = velocity_at(N - j + 1);
      if (!(std::abs(v - spec.v_final[i]) <= goal_tol)) {
        fail(coordinate("final.v", i) + ": the plan must end still for " + std::to_string(hold) +
             " steps (final.standing, final.hold), but the step ending at knot " + std::to_string(N - j + 1) +
             " moves at " + num(v) + ", the goal's " + num(spec.v_final[i]));
        break;
      }
    }
  }
  for (size_t c = 0; c < spec.final_contact_x.size(); ++c) {
    double p[2];
    model.ContactPoint(last.q.data(), static_cast<int>(c), p);
    const auto [lo, hi] = spec.final_contact_x[c];
    if ((std::isfinite(lo) && p[0] < lo - tolerance) || (std::isfinite(hi) && p[0] > hi + tolerance))
      fail("final.contact_x[" + std::to_string(c) + "]: the contact ends at x = " + num(p[0]));
  }
  for (size_t c = 0; c < spec.final_standing.size(); ++c) {
    if (!spec.final_standing[c]) continue;
    const double phi = EvaluateContact(model, spec.terrain, last.q.data(), static_cast<int>(c)).phi;
    if (!(std::abs(phi) <= tolerance))
      fail("final.standing[" + std::to_string(c) + "]: the contact ends " + num(phi) + " m from the terrain");
  }
  const Eigen::VectorXd qlo = model.q_lower(), qhi = model.q_upper(), ulo = model.u_lower(), uhi = model.u_upper();
  for (int k = 0; k <= N && out.failures.size() < 20; ++k) {
    const Knot& kn = plan.trajectory[static_cast<size_t>(k)];
    for (int i = 0; i < nq; ++i)
      if (!(kn.q[i] >= qlo[i] - tolerance && kn.q[i] <= qhi[i] + tolerance)) {
        fail(coordinate("q[" + std::to_string(k) + "]", i) + ": " + num(kn.q[i]) + " outside the joint limits [" +
             num(qlo[i]) + ", " + num(qhi[i]) + "]");
        break;
      }
    if (k == N) break;
    for (int a = 0; a < nu; ++a)
      if (!(kn.u[a] >= ulo[a] - tolerance * std::max(1.0, std::abs(ulo[a])) &&
            kn.u[a] <= uhi[a] + tolerance * std::max(1.0, std::abs(uhi[a])))) {
        fail("u[" + std::to_string(k) + "][" + std::to_string(a) + "] (" + inputs[a] + "): " + num(kn.u[a]) +
             " outside the actuator limits [" + num(ulo[a]) + ", " + num(uhi[a]) + "]");
        break;
      }
  }
  // The solver's objective is this cost plus a regularization >= 0: a claim below it is forged.
  if (!(plan.cost >= out.cost - tolerance * std::max(1.0, std::abs(out.cost))))
    fail("cost: the plan claims " + num(plan.cost) + ", its trajectory costs " + num(out.cost));
  return out;
}

PlanCheck CheckPlan(const Plan& plan, const ContactModel& model, const CitoSpec& spec,
                    const PlanTolerances& tol) {
  const int nq = model.nq(), nu = model.nu(), nc = model.num_contacts();
  const int N = static_cast<int>(plan.trajectory.size()) - 1;
  if (N < 1) throw std::invalid_argument("plan has fewer than two knots");
  if (N != spec.steps) throw std::invalid_argument("plan has " + std::to_string(N) + " steps, problem " +
                                                   std::to_string(spec.steps));
  for (int k = 0; k <= N; ++k) {
    const Knot& kn = plan.trajectory[k];
    if (kn.q.size() != nq || kn.v.size() != nq || (k < N && (kn.u.size() != nu || kn.lambda_n.size() != nc ||
                                                             kn.lambda_t.size() != nc)))
      throw std::invalid_argument("plan knot " + std::to_string(k) + " has sizes that do not match model " +
                                  model.name());
  }
  const double h = spec.dt;
  const Eigen::MatrixXd B = model.InputMatrix();
  PlanCheck out;
  auto worse = [](double& slot, double value) { slot = std::isfinite(value) ? std::max(slot, value) : INFINITY; };

  Eigen::MatrixXd M;
  Eigen::VectorXd bias;
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;
  for (int k = 0; k <= N; ++k)
    for (int c = 0; c < nc; ++c)
      worse(out.penetration, -EvaluateContact(model, spec.terrain, plan.trajectory[k].q.data(), c).phi);
  for (int k = 0; k < N; ++k) {
    const Knot& a = plan.trajectory[k];
    const Knot& b = plan.trajectory[k + 1];
    model.MassMatrix(a.q.data(), M);
    model.Bias(a.q.data(), a.v.data(), bias);
    // Stewart–Trinkle residual, velocity and position levels (59.2.2), with the impulse in
    // the contact frame at q_{k+1} (59.4.1), where phi and the complementarity are evaluated.
    Eigen::VectorXd r = M * (b.v - a.v) - h * (B * a.u - bias);
    for (int c = 0; c < nc; ++c) {
      const ContactGeometry g = EvaluateContact(model, spec.terrain, b.q.data(), c);
      model.ContactJacobian(b.q.data(), c, J);
      const double ln = a.lambda_n[c], lt = a.lambda_t[c];
      r -= J.transpose() * (g.normal * ln + g.tangent * lt);
      const double vt = SlipVelocity(plan, model, spec.terrain, k, c);
      worse(out.negative_normal_impulse, -ln);
      worse(out.complementarity_violation, std::abs(g.phi * ln));
      worse(out.complementarity_residual, std::abs(std::min(g.phi, ln)));
      if (spec.integrator == Integrator::kVariationalMidpoint) {
        // The variational impulse changes the momentum at q_k: it acts only where the contact is
        // closed there too (CitoTranscription::AddContacts).
        const double phi_start = EvaluateContact(model, spec.terrain, a.q.data(), c).phi;
        worse(out.complementarity_violation, std::abs(phi_start * ln));
        worse(out.complementarity_residual, std::abs(std::min(phi_start, ln)));
      }
      // Coulomb cone and maximum dissipation (59.2.4): |lambda_t| <= mu lambda_n,
      // friction never pushes along the slip, and slipping puts it on the cone.
      worse(out.friction_violation, std::abs(lt) - spec.mu * ln);
      worse(out.friction_violation, lt * vt);
      worse(out.complementarity_violation, std::abs(vt) * std::max(0.0, spec.mu * ln - std::abs(lt)));
      // min(|v_t|, mu lambda_n - |lambda_t|): slip only on the cone's boundary (the cone's own
      // violation, |lambda_t| > mu lambda_n, is friction_violation).
      worse(out.complementarity_residual, std::abs(std::min(std::abs(vt), std::max(0.0, spec.mu * ln - std::abs(lt)))));
      // slip: none (TOWR's stance): a contact that pushes does not slide.
      if (spec.no_slip) {
        worse(out.complementarity_violation, std::abs(vt) * std::max(0.0, ln));
        worse(out.complementarity_residual, std::min(std::abs(vt), std::max(0.0, ln)));
      }
    }
    if (spec.integrator == Integrator::kVariationalMidpoint) {
      worse(out.dynamics_residual,
            VariationalResidual(model, spec, a, b, spec.linear_inputs && k + 1 < N && model.nu() > 0));
    } else {
      worse(out.dynamics_residual, r.cwiseAbs().maxCoeff());
      worse(out.dynamics_residual, (b.q - a.q - h * b.v).cwiseAbs().maxCoeff());
    }
  }
  out.swept_penetration = SweptPenetration(plan, model, spec.terrain);
  out.valid = out.dynamics_residual <= tol.dynamics && out.complementarity_residual <= tol.complementarity &&
              out.penetration <= tol.penetration && out.friction_violation <= tol.friction &&
              out.negative_normal_impulse <= tol.penetration && out.swept_penetration <= tol.swept;
  return out;
}

double SlipVelocity(const Plan& plan, const ContactModel& model, const Terrain& terrain, int k, int c) {
  const Knot &a = plan.trajectory[k], &b = plan.trajectory[k + 1];
  const ContactGeometry g = EvaluateContact(model, terrain, b.q.data(), c);
  if (plan.integrator == ToString(Integrator::kVariationalMidpoint)) {
    double p0[2];
    model.ContactPoint(a.q.data(), c, p0);
    return g.tangent.dot(g.centre - Eigen::Vector2d(p0[0], p0[1])) / plan.dt;
  }
  Eigen::Matrix<double, 2, Eigen::Dynamic> J;
  model.ContactJacobian(b.q.data(), c, J);
  return g.tangent.dot(J * b.v);
}

void RecomputeContactFields(Plan& plan, const ContactModel& model, const Terrain& terrain) {
  const int N = static_cast<int>(plan.trajectory.size()) - 1;
  const int nc = model.num_contacts();
  for (int k = 0; k <= N; ++k) {
    Knot& kn = plan.trajectory[k];
    kn.contact_point.clear();
    kn.contact_normal.clear();
    kn.contact_impulse.clear();
    if (k == N || kn.lambda_n.size() != nc || kn.lambda_t.size() != nc) continue;
    for (int c = 0; c < nc; ++c) {
      const ContactGeometry g = EvaluateContact(model, terrain, plan.trajectory[k + 1].q.data(), c);
      kn.contact_point.push_back(g.point);
      kn.contact_normal.push_back(g.normal);
      kn.contact_impulse.push_back(g.normal * kn.lambda_n[c] + g.tangent * kn.lambda_t[c]);
    }
  }
}

std::vector<FlightEnergy> FlightEnergyBalance(const Plan& plan, const ContactModel& model, double contact_impulse) {
  std::vector<FlightEnergy> out;
  const auto& T = plan.trajectory;
  const int N = static_cast<int>(T.size()) - 1;
  if (N < 1 || !std::isfinite(model.Energy(T[0].q.data(), T[0].v.data()))) return out;
  const Eigen::MatrixXd B = model.InputMatrix();
  auto airborne = [&](int k) { return T[k].lambda_n.size() == 0 || T[k].lambda_n.maxCoeff() <= contact_impulse; };
  for (int k = 0; k < N;) {
    if (!airborne(k)) {
      ++k;
      continue;
    }
    const int first = k;
    double work = 0.0;
    for (; k < N && airborne(k); ++k)
      if (T[k].u.size() == B.cols()) work += T[k].u.dot(B.transpose() * (T[k + 1].q - T[k].q));
    FlightEnergy f;
    f.t_start = T[first].t;
    f.t_end = T[k].t;
    f.error = model.Energy(T[k].q.data(), T[k].v.data()) - model.Energy(T[first].q.data(), T[first].v.data()) - work;
    out.push_back(f);
  }
  return out;
}

}  // namespace footfall::cito
