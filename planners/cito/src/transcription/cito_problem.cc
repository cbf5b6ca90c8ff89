#include "footfall/cito/transcription/cito_problem.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "footfall/cito/nlp/variable_indices.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/terrain/contact_geometry.h"
#include "footfall/cito/transcription/cito_blocks.h"

namespace footfall::cito {

namespace {
constexpr double kGravity = 9.81;
constexpr double kContactGuessDistance = 0.02;  // m
constexpr double kUnlimitedCoordinate = 1e3;  // q bounds of +-1e3 and beyond: no joint limit (a base)

}  // namespace

CitoTranscription::CitoTranscription(std::shared_ptr<const ContactModel> model, CitoSpec spec)
    : model_(std::move(model)), spec_(std::move(spec)) {
  nq_ = model_->nq();
  nu_ = model_->nu();
  nc_ = model_->num_contacts();
  N_ = spec_.steps;
  if (N_ <= 0) throw std::invalid_argument("steps must be positive");
  if (!(spec_.dt > 0.0)) throw std::invalid_argument("dt must be positive");
  if (spec_.q_initial.size() != nq_ || spec_.v_initial.size() != nq_ || spec_.q_final.size() != nq_ ||
      spec_.v_final.size() != nq_)
    throw std::invalid_argument("boundary conditions must have nq entries");
  if (spec_.v_initial_bound.size() != nq_) spec_.v_initial_bound = Eigen::VectorXd::Constant(nq_, 10.0);
  if (!spec_.contact_schedule.empty()) {
    if (static_cast<int>(spec_.contact_schedule.size()) != nc_)
      throw std::invalid_argument("contact schedule has " + std::to_string(spec_.contact_schedule.size()) +
                                  " contacts; the model has " + std::to_string(nc_));
    for (const auto& row : spec_.contact_schedule)
      if (static_cast<int>(row.size()) != N_)
        throw std::invalid_argument("contact schedule has " + std::to_string(row.size()) + " steps; the horizon has " +
                                    std::to_string(N_));
  }
  AddVariables();
  AddDynamics();
  AddContacts();
  AddSweptNonPenetration();
  AddJointRangeBetweenKnots();
  AddPostImpulsePath();
  AddBoundaryConditions();
  AddCosts();
}

void CitoTranscription::AddVariables() {
  Problem& p = mpcc_.nlp();
  q_ = p.AddVariableSet("q", (N_ + 1) * nq_);
  v_ = p.AddVariableSet("v", (N_ + 1) * nq_);
  u_ = p.AddVariableSet("u", N_ * nu_);
  ln_ = p.AddVariableSet("lambda_n", N_ * nc_, 0.0, kInf);
  lt_ = p.AddVariableSet("lambda_t", N_ * nc_);
  const Eigen::VectorXd ql = model_->q_lower(), qu = model_->q_upper();
  const Eigen::VectorXd ul = model_->u_lower(), uu = model_->u_upper();
  for (int k = 0; k <= N_; ++k) {
    p.x_lower().segment(q_index(k), nq_) = ql;
    p.x_upper().segment(q_index(k), nq_) = qu;
  }
  for (int k = 0; k < N_; ++k) {
    p.x_lower().segment(u_index(k), nu_) = ul;
    p.x_upper().segment(u_index(k), nu_) = uu;
  }
}

int FinalHoldSteps(const CitoSpec& spec) {
  int m = std::max(1, static_cast<int>(std::ceil(spec.final_hold / spec.dt - 1e-9)));
  if (std::find(spec.final_standing.begin(), spec.final_standing.end(), true) != spec.final_standing.end())
    m = std::max(m, 2);
  return std::min(m, spec.steps);
}

const char* ToString(Integrator integrator) {
  return integrator == Integrator::kVariationalMidpoint ? "variational_midpoint" : "semi_implicit_euler";
}

void CitoTranscription::AddDynamics() {
  Problem& p = mpcc_.nlp();
  const Eigen::MatrixXd B = model_->InputMatrix();
  if (spec_.integrator == Integrator::kVariationalMidpoint) {
    bool jet_model = false;
    VisitJetModel(model_.get(), [&](const auto&) { jet_model = true; });
    if (!jet_model)
      throw std::invalid_argument("the variational integrator needs a model with compile-time terms; '" +
                                  model_->name() + "' has none");
    for (int k = 0; k < N_; ++k) {
      const std::string knot = "[" + std::to_string(k) + "]";
      const bool linear = spec_.linear_inputs && k + 1 < N_ && nu_ > 0;
      const std::vector<int> inputs = linear ? Range(u_index(k), 2 * nu_) : Range(u_index(k), nu_);
      p.AddConstraint(MakeAutoDiff("DiscreteEulerLagrange.start" + knot, nq_,
                                   Concat({Range(q_index(k), nq_), Range(v_index(k), nq_), Range(q_index(k + 1), nq_),
                                           inputs, Range(lambda_n_index(k), nc_), Range(lambda_t_index(k), nc_)}),
                                   DiscreteEulerLagrange{model_.get(), &spec_.terrain, B, spec_.dt, false, linear}),
                      0.0, 0.0);
      p.AddConstraint(MakeAutoDiff("DiscreteEulerLagrange.end" + knot, nq_,
                                   Concat({Range(q_index(k), nq_), Range(q_index(k + 1), nq_), Range(v_index(k + 1), nq_),
                                           inputs}),
                                   DiscreteEulerLagrange{model_.get(), &spec_.terrain, B, spec_.dt, true, linear}),
                      0.0, 0.0);
    }
    return;
  }
  for (int k = 0; k < N_; ++k) {
    const auto vars = Concat({Range(q_index(k), nq_), Range(v_index(k), nq_), Range(v_index(k + 1), nq_),
                              Range(u_index(k), nu_), Range(lambda_n_index(k), nc_),
                              Range(lambda_t_index(k), nc_), Range(q_index(k + 1), nq_)});
    p.AddConstraint(MakeAutoDiff("TimeSteppingDynamics[" + std::to_string(k) + "]", nq_, vars,
                                 TimeSteppingDynamics{model_.get(), &spec_.terrain, B, spec_.dt}),
                    0.0, 0.0);
    p.AddConstraint(
        MakeAutoDiff("SemiImplicitEuler[" + std::to_string(k) + "]", nq_,
                     Concat({Range(q_index(k), nq_), Range(q_index(k + 1), nq_), Range(v_index(k + 1), nq_)}),
                     SemiImplicitEuler{nq_, spec_.dt}),
        0.0, 0.0);
  }
}

void CitoTranscription::AddContacts() {
  Problem& p = mpcc_.nlp();
  const double mu = spec_.mu;
  const bool pyramid = spec_.friction == FrictionModel::kPyramid;
  const bool touchdown_limit = std::isfinite(spec_.max_touchdown_speed);
  // Friction multipliers: cone -> gamma (sliding speed); pyramid -> beta+, beta-, zeta.
  const int per_contact = pyramid ? 3 : 1;
  friction_ = p.AddVariableSet(pyramid ? "beta_zeta" : "gamma", N_ * nc_ * per_contact, 0.0, kInf);
  const int excess0 = touchdown_limit ? p.AddVariableSet("touchdown_excess", N_ * nc_, 0.0, kInf) : -1;
  const bool variational = spec_.integrator == Integrator::kVariationalMidpoint;
  // phi(q_k) per contact, as a lifted slack: the previous step's gap (phi(q_0) its own slack).
  std::vector<int> gap_at_start(nc_, -1);
  if (variational)
    for (int c = 0; c < nc_; ++c) {
      const std::string tag = "[start][" + std::to_string(c) + "]";
      gap_at_start[c] = mpcc_.AddLiftedSlack(
          "phi" + tag, MakeAutoDiff("phi" + tag, 1, Range(q_index(0), nq_), ContactDistance{model_.get(), &spec_.terrain, c}));
    }
  for (int k = 0; k < N_; ++k) {
    const std::string knot = "[" + std::to_string(k) + "]";
    const auto q0 = Range(q_index(k), nq_);
    const auto q1 = Range(q_index(k + 1), nq_);
    const auto v1 = Range(v_index(k + 1), nq_);
    for (int c = 0; c < nc_; ++c) {
      const int ln = lambda_n_index(k) + c, lt = lambda_t_index(k) + c;
      const int f0 = friction_ + (k * nc_ + c) * per_contact;
      const std::string tag = knot + "[" + std::to_string(c) + "]";
      // NonPenetration: 0 <= phi(q_{k+1}) ⊥ lambda_n >= 0 (59.2.1); the lifted slack's
      // bound is the non-penetration constraint itself.
      const int phi = mpcc_.AddLiftedSlack(
          "phi" + tag, MakeAutoDiff("phi" + tag, 1, q1, ContactDistance{model_.get(), &spec_.terrain, c}));
      // What must vanish while lambda_n > 0, as non-negative terms of one pair (each term is
      // then 0 where lambda_n > 0): the gap, and with the options the slip speed and the
      // touchdown excess max(0, phi(q_k) - h v_max) (a slack s >= phi(q_k) - h v_max; q_{k-1}
      // for the variational integrator).
      std::vector<int> in_contact{phi};
      // Variational integrator: the impulse of step k changes the momentum at its start (the
      // discrete Euler-Lagrange equation at q_k, 59.5), so it acts only where the contact is
      // closed at both ends of the step: phi(q_k) = 0 too. Without it the impulse acted in the
      // air: the variational ball_throw's fb plan stopped the ball sideways 11 cm above the ground
      // (knot 28) and MuJoCo, where it flew on 3.4 cm before landing, ended 3.2 cm off.
      if (variational) {
        in_contact.push_back(gap_at_start[c]);
        gap_at_start[c] = phi;  // the next step starts at q_{k+1}
      }
      const int speed = pyramid ? f0 + 2 : f0;  // gamma (cone) or zeta (pyramid): >= |v_t|
      if (spec_.no_slip) in_contact.push_back(speed);
      if (touchdown_limit) {
        const int excess = excess0 + k * nc_ + c;
        // The gap closed by the step that brings the contact to the impulse: step k with the
        // Euler rule (its impulse acts at q_{k+1}); with the variational one the impulse needs
        // phi(q_k) = 0 too (above), so it is step k-1 (the first step: none before it).
        const auto before = variational && k > 0 ? Range(q_index(k - 1), nq_) : q0;
        p.AddConstraint(MakeAutoDiff("TouchdownSpeed" + tag, 1, Concat({before, {excess}}),
                                     TouchdownGap{model_.get(), &spec_.terrain, c}),
                        -kInf, spec_.dt * spec_.max_touchdown_speed);
        in_contact.push_back(excess);
      }
      if (spec_.swing_clearance > 0)
        p.AddConstraint(MakeAutoDiff("SwingClearance" + tag, 1, Concat({q1, q0}),
                                     SwingClearance{model_.get(), &spec_.terrain, c, spec_.swing_clearance, spec_.dt}),
                        0.0, kInf);
      const int conditions =
          in_contact.size() == 1
              ? phi
              : mpcc_.AddLiftedSlack(
                    "ContactConditions" + tag,
                    MakeAutoDiff("ContactConditions" + tag, 1, in_contact,
                                 LinearForm{Eigen::VectorXd::Ones(static_cast<Eigen::Index>(in_contact.size()))}));
      // A schedule decides the pair (59.9): in stance the conditions hold (each term 0), in
      // swing there is no impulse. Each side is a variable >= 0, so a bound of 0 states it.
      // (The quadruped fixes each term at 0 instead, and the slip by an equality, which took its
      // trot from 23 to 17 median iterations; here the same change took hopper_hop_phases from
      // 47 to 165 iterations, biped_walk_phases 189 to 219, biped_run_phases 124 to 263.)
      const bool scheduled = !spec_.contact_schedule.empty();
      const bool stance = scheduled && spec_.contact_schedule[c][k];
      if (!scheduled) mpcc_.AddComplementarity("NonPenetration" + tag, conditions, ln);
      else if (stance) p.x_upper()[conditions] = 0.0;
      else p.x_upper()[ln] = 0.0;
      // In swing lambda_n = 0 and the cone leave lambda_t = 0, and every friction pair holds
      // whatever the slip: none is stated.
      const bool friction_pairs = !scheduled || stance;
      // The slip over the step: t . J(q_{k+1}) v_{k+1} (semi-implicit Euler, whose v_{k+1} is
      // the chord), the points' displacement for the variational integrator (SlipDisplacement).
      auto sliding = [&](int zeta, double sign, const std::string& name) {
        if (variational)
          return mpcc_.AddLiftedSlack(name, MakeAutoDiff(name, 1, Concat({q1, q0, {zeta}}),
                                                         SlipDisplacement{model_.get(), &spec_.terrain, c, sign,
                                                                          spec_.dt}));
        return mpcc_.AddLiftedSlack(
            name, MakeAutoDiff(name, 1, Concat({q1, v1, {zeta}}),
                               SlidingVelocity{model_.get(), &spec_.terrain, c, sign}));
      };
      if (spec_.no_slip) {
        // No slip: the cone bounds the impulse, the speed bounds the slip, and the contact pair
        // above stops the slip in contact; no maximum-dissipation pairs.
        const int bound_rows = pyramid ? 1 : 2;
        for (int j = 0; j < bound_rows; ++j) {
          const double sign = j == 0 ? 1.0 : -1.0;
          if (pyramid) {
            p.AddConstraint(MakeAutoDiff("PolyhedralFriction" + tag, 1, {lt, f0, f0 + 1},
                                         LinearForm{Eigen::Vector3d(1.0, -1.0, 1.0)}),
                            0.0, 0.0);
            p.AddConstraint(MakeAutoDiff("FrictionCone" + tag, 1, {ln, f0, f0 + 1},
                                         LinearForm{Eigen::Vector3d(mu, -1.0, -1.0)}),
                            0.0, kInf);
          } else {
            p.AddConstraint(MakeAutoDiff("FrictionCone" + std::string(sign > 0 ? "+" : "-") + tag, 1, {ln, lt},
                                         LinearForm{Eigen::Vector2d(mu, sign)}),
                            0.0, kInf);
          }
        }
        sliding(speed, 1.0, "SlipSpeed+" + tag);
        sliding(speed, -1.0, "SlipSpeed-" + tag);
      } else if (!pyramid) {
        // FrictionCone + MaximumDissipation, planar cone (exact, 59.2.4a): with
        // faces p± = mu lambda_n ± lambda_t and sliding speed gamma,
        //   0 <= p+ ⊥ gamma + v_t >= 0,   0 <= p- ⊥ gamma - v_t >= 0,
        // i.e. |lambda_t| <= mu lambda_n, and when sliding the force is on the
        // cone, opposite to v_t (gamma = |v_t|).
        const int gamma = f0;
        for (double sign : {1.0, -1.0}) {
          const std::string s = sign > 0 ? "+" : "-";
          Eigen::Vector2d coef(mu, sign);
          const int face = mpcc_.AddLiftedSlack(
              "FrictionCone" + s + tag, MakeAutoDiff("FrictionCone" + s + tag, 1, {ln, lt}, LinearForm{coef}));
          const int slide = sliding(gamma, sign, "MaximumDissipation" + s + tag);
          if (friction_pairs) mpcc_.AddComplementarity("MaximumDissipation" + s + tag, face, slide);
        }
      } else {
        // Stewart–Trinkle polyhedral cone, d = 2 directions ±t (59.2.4):
        //   lambda_t = beta+ - beta-,  0 <= beta± ⊥ zeta ± v_t >= 0,
        //   0 <= zeta ⊥ mu lambda_n - beta+ - beta- >= 0.
        const int bp = f0, bm = f0 + 1, zeta = f0 + 2;
        p.AddConstraint(MakeAutoDiff("PolyhedralFriction" + tag, 1, {lt, bp, bm},
                                     LinearForm{Eigen::Vector3d(1.0, -1.0, 1.0)}),
                        0.0, 0.0);
        const int slide_p = sliding(zeta, 1.0, "Sliding+" + tag), slide_m = sliding(zeta, -1.0, "Sliding-" + tag);
        const int slack = mpcc_.AddLiftedSlack(
            "FrictionCone" + tag,
            MakeAutoDiff("FrictionCone" + tag, 1, {ln, bp, bm}, LinearForm{Eigen::Vector3d(mu, -1.0, -1.0)}));
        if (friction_pairs) {
          mpcc_.AddComplementarity("MaximumDissipation+" + tag, bp, slide_p);
          mpcc_.AddComplementarity("MaximumDissipation-" + tag, bm, slide_m);
          mpcc_.AddComplementarity("FrictionCone" + tag, zeta, slack);
        }
      }
    }
  }
}

void CitoTranscription::AddSweptNonPenetration() {
  // No tunnelling (a foot or a leg through a corner between knots): the collision points stay
  // out of the terrain at every knot, and every contact and collision point at
  // spec.swept_samples configurations inside each step, interpolated linearly in q as the
  // position update does. Plain inequalities: no force acts there.
  Problem& p = mpcc_.nlp();
  const int ncol = model_->num_collision_points();
  for (int k = 0; k < N_; ++k) {
    const std::string knot = "[" + std::to_string(k) + "]";
    for (int i = 0; i < ncol; ++i)
      p.AddConstraint(MakeAutoDiff("CollisionDistance" + knot + "[" + std::to_string(i) + "]", 1,
                                   Range(q_index(k + 1), nq_),
                                   ContactDistance{model_.get(), &spec_.terrain, nc_ + i}),
                      0.0, kInf);
    for (int j = 1; j <= spec_.swept_samples; ++j) {
      const double s = static_cast<double>(j) / (spec_.swept_samples + 1);
      for (int c = 0; c < nc_ + ncol; ++c)
        p.AddConstraint(MakeAutoDiff("SweptDistance" + knot + "[" + std::to_string(c) + "]", 1,
                                     Concat({Range(q_index(k), nq_), Range(q_index(k + 1), nq_)}),
                                     PathDistance::Linear(model_.get(), &spec_.terrain, c, s)),
                        0.0, kInf);
    }
  }
}

void CitoTranscription::AddJointRangeBetweenKnots() {
  // A joint range holds at the knots as variable bounds. Between knots a joint that arrives at
  // its limit still moving towards it overshoots: hopper_hop_towr at dt 0.02 put the leg at
  // 0.75 m (its maximum) extending at 1.9 m/s and turned it round by force within the step;
  // MuJoCo's hard stop halted it instead, a one-step defect of 3.1 cm. So the cubic Hermite
  // curve through (q_k, v_k), (q_{k+1}, v_{k+1}) stays in range inside the step too, at
  // s = 1/4, 1/2, 3/4 (linear rows). The middle alone missed a peak early in the step: the
  // block's lift-off leg at 0.749 m extending at 2 m/s peaks near s = 1/4, at 0.7545 m.
  Problem& p = mpcc_.nlp();
  const Eigen::VectorXd ql = model_->q_lower(), qu = model_->q_upper();
  const double h = spec_.dt;
  for (int i = 0; i < nq_; ++i) {
    if (!(ql[i] > -kUnlimitedCoordinate || qu[i] < kUnlimitedCoordinate)) continue;
    for (int k = 0; k < N_; ++k)
      for (int j = 1; j <= 3; ++j) {
        const double t = 0.25 * j;
        const Eigen::Vector4d hermite(2 * t * t * t - 3 * t * t + 1, -2 * t * t * t + 3 * t * t,
                                      h * (t * t * t - 2 * t * t + t), h * (t * t * t - t * t));
        p.AddConstraint(MakeAutoDiff("JointRangeBetweenKnots[" + std::to_string(k) + "][" + std::to_string(i) + "][" +
                                         std::to_string(j) + "/4]",
                                     1, {q_index(k) + i, q_index(k + 1) + i, v_index(k) + i, v_index(k + 1) + i},
                                     LinearForm{hermite}),
                        ql[i], qu[i]);
      }
  }
}

void CitoTranscription::AddPostImpulsePath() {
  // The variational knots are joined by straight lines, but the motion they stand for leaves
  // q_k at the post-impulse velocity w_k under (about) constant forces. A lift-off foot on the
  // ground at q_k with no impulse and moving down (hopper_block_towr relax: 0.69 m/s, the leg
  // pulling it up with 42 N) then dips into the ground within the step, which the knots do not
  // see; MuJoCo stops it, a one-step defect of 1.1 cm. So w_k is a variable (PostImpulseVelocity)
  // and every contact stays out of the terrain along the quadratic path from (q_k, w_k) to
  // q_{k+1} (PathDistance::Quadratic) at post_impulse_samples points: no force acts there.
  if (spec_.integrator != Integrator::kVariationalMidpoint || spec_.post_impulse_samples <= 0 || nc_ == 0) return;
  Problem& p = mpcc_.nlp();
  w_ = p.AddVariableSet("w", N_ * nq_);
  for (int k = 0; k < N_; ++k) {
    const std::string knot = "[" + std::to_string(k) + "]";
    p.AddConstraint(MakeAutoDiff("PostImpulseVelocity" + knot, nq_,
                                 Concat({Range(q_index(k), nq_), Range(v_index(k), nq_), Range(w_index(k), nq_),
                                         Range(lambda_n_index(k), nc_), Range(lambda_t_index(k), nc_),
                                         Range(q_index(k + 1), nq_)}),
                                 PostImpulseVelocity{model_.get(), &spec_.terrain}),
                    0.0, 0.0);
    for (int j = 1; j <= spec_.post_impulse_samples; ++j) {
      const double s = static_cast<double>(j) / (spec_.post_impulse_samples + 1);
      for (int c = 0; c < nc_; ++c)
        p.AddConstraint(
            MakeAutoDiff("PostImpulsePath" + knot + "[" + std::to_string(c) + "]", 1,
                         Concat({Range(q_index(k), nq_), Range(q_index(k + 1), nq_), Range(w_index(k), nq_)}),
                         PathDistance::Quadratic(model_.get(), &spec_.terrain, c, s, spec_.dt)),
            0.0, kInf);
    }
  }
}

void CitoTranscription::FillPostImpulseVelocity(Eigen::VectorXd& x) const {
  // w_k from the guess's q, v and impulses: a start on the PostImpulseVelocity rows.
  if (w_ < 0) return;
  Knot a;
  for (int k = 0; k < N_; ++k) {
    a.q = x.segment(q_index(k), nq_);
    a.v = x.segment(v_index(k), nq_);
    a.lambda_n = x.segment(lambda_n_index(k), nc_);
    a.lambda_t = x.segment(lambda_t_index(k), nc_);
    x.segment(w_index(k), nq_) = VelocityAfterImpulse(a, x.segment(q_index(k + 1), nq_), *model_, spec_.terrain);
  }
}

void CitoTranscription::AddBoundaryConditions() {
  Problem& p = mpcc_.nlp();
  auto fix = [&](int index, double value, double tol) {
    p.x_lower()[index] = value - tol;
    p.x_upper()[index] = value + tol;
  };
  for (int i = 0; i < nq_; ++i) {
    if (std::isfinite(spec_.q_initial[i])) fix(q_index(0) + i, spec_.q_initial[i], 0.0);
    if (std::isfinite(spec_.v_initial[i]))
      fix(v_index(0) + i, spec_.v_initial[i], 0.0);
    else
      fix(v_index(0) + i, 0.0, spec_.v_initial_bound[i]);
    if (std::isfinite(spec_.q_final[i])) fix(q_index(N_) + i, spec_.q_final[i], spec_.final_tolerance);
  }
  // final.v, held by the step ending at knot k. The variational knot velocity is the one before
  // the knot's impulse (a body resting on the ground arrives at each knot with -g h/2 that the
  // impulse takes away), so there the goal is the step's motion: (q_k - q_{k-1}) / h = v_final.
  auto final_velocity = [&](int k, int i, const std::string& name) {
    if (spec_.integrator == Integrator::kVariationalMidpoint)
      p.AddConstraint(MakeAutoDiff(name, 1, {q_index(k - 1) + i, q_index(k) + i},
                                   LinearForm{Eigen::Vector2d(-1.0 / spec_.dt, 1.0 / spec_.dt)}),
                      spec_.v_final[i] - spec_.final_tolerance, spec_.v_final[i] + spec_.final_tolerance);
    else
      fix(v_index(k) + i, spec_.v_final[i], spec_.final_tolerance);
  };
  // Standing is an equilibrium, not a touch, and final.hold asks for a still end: the velocity
  // goal holds over the last FinalHoldSteps steps, so the last knots' equations balance gravity
  // by the contact and the inputs. With the last step alone, relax ended hopper_hop_towr at the
  // apex of a small last hop (z rising 0.375 -> 0.55 m, no impulse in the last 5 steps), the
  // foot grazing the ground at zero velocity; MuJoCo then let it fall (v_final.leg -3.6 m/s).
  // (Rows in this order: the last step's, the standing contacts', then the earlier steps'.)
  for (int i = 0; i < nq_; ++i)
    if (std::isfinite(spec_.v_final[i])) final_velocity(N_, i, "FinalVelocity[" + std::to_string(i) + "]");
  for (int c = 0; c < static_cast<int>(spec_.final_standing.size()) && c < nc_; ++c)
    if (spec_.final_standing[c])
      p.AddConstraint(MakeAutoDiff("FinalStanding[" + std::to_string(c) + "]", 1, Range(q_index(N_), nq_),
                                   ContactDistance{model_.get(), &spec_.terrain, c}),
                      0.0, 0.0);
  const int hold = FinalHoldSteps(spec_);
  for (int k = N_ - 1; k > N_ - hold; --k)
    for (int i = 0; i < nq_; ++i)
      if (std::isfinite(spec_.v_final[i]))
        final_velocity(k, i, "FinalEquilibrium[" + std::to_string(k) + "][" + std::to_string(i) + "]");
  for (int c = 0; c < static_cast<int>(spec_.final_contact_x.size()) && c < nc_; ++c) {
    const auto [lo, hi] = spec_.final_contact_x[c];
    if (!std::isfinite(lo) && !std::isfinite(hi)) continue;
    p.AddConstraint(MakeAutoDiff("FinalFoothold[" + std::to_string(c) + "]", 1, Range(q_index(N_), nq_),
                                 ContactAbscissa{model_.get(), c}),
                    std::isfinite(lo) ? lo : -kInf, std::isfinite(hi) ? hi : kInf);
  }
}

void CitoTranscription::AddCosts() {
  Problem& p = mpcc_.nlp();
  const CostWeights& w = spec_.weights;
  if (w.effort.size() == nu_ && nu_ > 0 && w.effort.maxCoeff() > 0.0) {
    for (int k = 0; k < N_; ++k)
      p.AddCost(MakeAutoDiff("Effort[" + std::to_string(k) + "]", 1, Range(u_index(k), nu_),
                             WeightedSquares{spec_.dt * w.effort, Eigen::VectorXd::Zero(nu_)}));
  }
  if (w.goal > 0.0 && w.q_goal.size() == nq_) {
    std::vector<int> vars;
    std::vector<double> ref;
    for (int i = 0; i < nq_; ++i)
      if (std::isfinite(w.q_goal[i])) {
        vars.push_back(q_index(N_) + i);
        ref.push_back(w.q_goal[i]);
      }
    if (!vars.empty())
      p.AddCost(MakeAutoDiff("GoalTracking", 1, vars,
                             WeightedSquares{Eigen::VectorXd::Constant(vars.size(), w.goal),
                                             Eigen::Map<Eigen::VectorXd>(ref.data(), ref.size())}));
  }
  if (w.launch > 0.0)
    p.AddCost(MakeAutoDiff("LaunchEffort", 1, Range(v_index(0), nq_),
                           WeightedSquares{Eigen::VectorXd::Constant(nq_, w.launch), Eigen::VectorXd::Zero(nq_)}));
  if (w.friction_multiplier > 0.0 && nc_ > 0) {
    const auto& set = p.variable_set(spec_.friction == FrictionModel::kPyramid ? "beta_zeta" : "gamma");
    const int per_knot = set.size / N_;
    for (int k = 0; k < N_; ++k)
      p.AddCost(MakeAutoDiff("FrictionMultiplierRegularization[" + std::to_string(k) + "]", 1,
                             Range(set.offset + k * per_knot, per_knot),
                             WeightedSquares{Eigen::VectorXd::Constant(per_knot, spec_.dt * w.friction_multiplier),
                                             Eigen::VectorXd::Zero(per_knot)}));
  }
  if (w.force_rate > 0.0 && nc_ > 0) {
    for (int k = 0; k + 1 < N_; ++k) {
      p.AddCost(MakeAutoDiff("ForceRateSmoothing.n[" + std::to_string(k) + "]", 1,
                             Concat({Range(lambda_n_index(k), nc_), Range(lambda_n_index(k + 1), nc_)}),
                             ImpulseRate{nc_, w.force_rate}));
      p.AddCost(MakeAutoDiff("ForceRateSmoothing.t[" + std::to_string(k) + "]", 1,
                             Concat({Range(lambda_t_index(k), nc_), Range(lambda_t_index(k + 1), nc_)}),
                             ImpulseRate{nc_, w.force_rate}));
    }
  }
}

Eigen::VectorXd CitoTranscription::InitialGuess() const {
  const Problem& p = mpcc_.nlp();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_variables());
  Eigen::VectorXd q0 = spec_.q_initial, q1 = spec_.q_final;
  for (int i = 0; i < nq_; ++i) {
    if (!std::isfinite(q0[i])) q0[i] = 0.5 * (p.x_lower()[q_index(0) + i] + p.x_upper()[q_index(0) + i]);
    if (!std::isfinite(q0[i])) q0[i] = 0.0;
    if (!std::isfinite(q1[i])) q1[i] = q0[i];
  }
  for (int k = 0; k <= N_; ++k) {
    const double s = static_cast<double>(k) / N_;
    x.segment(q_index(k), nq_) = (1.0 - s) * q0 + s * q1;
  }
  LiftAboveTerrain(x, kContactGuessDistance);
  if (spec_.initial_guess == InitialGuessShape::kFlight) ShapeAsFlight(x);
  if (spec_.initial_guess == InitialGuessShape::kFootholds) ShapeAsFootholds(x);
  for (int k = 1; k <= N_; ++k)
    x.segment(v_index(k), nq_) = (x.segment(q_index(k), nq_) - x.segment(q_index(k - 1), nq_)) / spec_.dt;
  for (int i = 0; i < nq_; ++i)
    x[v_index(0) + i] = std::isfinite(spec_.v_initial[i]) ? spec_.v_initial[i] : x[v_index(1) + i];
  if (nc_ > 0) {
    // Gravity-compensation prior (59 troubleshooting table): contacts that the
    // guess puts on the ground carry the weight; airborne ones carry nothing.
    // With a schedule the contacts in stance share it (TOWR's heuristic: m g / n each).
    const double weight = model_->total_mass() * kGravity * spec_.dt;
    for (int k = 0; k < N_; ++k) {
      int standing = 0;
      for (int c = 0; c < nc_ && !spec_.contact_schedule.empty(); ++c) standing += spec_.contact_schedule[c][k];
      for (int c = 0; c < nc_; ++c) {
        if (!spec_.contact_schedule.empty()) {
          x[lambda_n_index(k) + c] = spec_.contact_schedule[c][k] ? weight / standing : 0.0;
          continue;
        }
        const double phi = EvaluateContact(*model_, spec_.terrain, x.data() + q_index(k + 1), c).phi;
        x[lambda_n_index(k) + c] = phi < kContactGuessDistance ? weight / nc_ : 0.0;
      }
    }
  }
  x = x.cwiseMax(p.x_lower()).cwiseMin(p.x_upper());
  FillPostImpulseVelocity(x);
  mpcc_.InitializeSlacks(x);
  return x;
}

void CitoTranscription::LiftAboveTerrain(Eigen::VectorXd& x, double clearance) const {
  // A straight line from start to goal runs through a platform; inside it the exact distance
  // points to the nearest face (often a wall, backwards), so the NLP starts far from feasible
  // (hopper_platform's first relaxation stage hit 3000 iterations). Raise the base (q[1] of a
  // planar floating base) at each knot whose height is free until every contact clears the
  // terrain.
  const auto names = model_->coordinate_names();
  if (nq_ < 2 || names[1] != "z" || nc_ == 0) return;
  const Problem& p = mpcc_.nlp();
  for (int k = 0; k <= N_; ++k) {
    const int z = q_index(k) + 1;
    if (!(p.x_lower()[z] < p.x_upper()[z])) continue;
    double lowest = kInf;
    for (int c = 0; c < nc_; ++c)
      lowest = std::min(lowest, EvaluateContact(*model_, spec_.terrain, x.data() + q_index(k), c).phi);
    if (lowest < 0.0) x[z] = std::min(p.x_upper()[z], x[z] - lowest + clearance);
  }
}

void CitoTranscription::ShapeAsFlight(Eigen::VectorXd& x) const {
  // A stance foot that does not move while the base stands still, then one flight: the contact
  // modes of a hop, for the optimizer to move, split or drop (no schedule is imposed). The
  // parser admits kFlight only for a floating base (x, z) with actuators. A horizon of fewer
  // than 3 steps has no room for stance, flight and stance: the straight line stays.
  if (N_ < 3) return;
  const int flight = std::clamp(static_cast<int>(std::lround(spec_.guess_flight_time / spec_.dt)), 1, N_ - 2);
  const int k1 = (N_ - flight) / 2, k2 = k1 + flight;
  const Eigen::VectorXd qa = x.segment(q_index(0), nq_), qb = x.segment(q_index(N_), nq_);
  const double T = flight * spec_.dt;
  for (int k = 1; k < N_; ++k) {
    if (k <= k1) {
      x.segment(q_index(k), nq_) = qa;
    } else if (k >= k2) {
      x.segment(q_index(k), nq_) = qb;
    } else {
      const double s = static_cast<double>(k - k1) / flight, t = s * T;
      x.segment(q_index(k), nq_) = (1.0 - s) * qa + s * qb;
      x[q_index(k) + 1] += 0.5 * kGravity * t * (T - t);
    }
  }
}

void CitoTranscription::ShapeAsFootholds(Eigen::VectorXd& x) const {
  // Footholds: the start's and the goal's feet for a phase that begins at t = 0 or ends at T,
  // else under the base (the hip) at mid-stance, on the terrain: TOWR's nominal stance. The
  // coordinates after x, z, pitch are the joints.
  const int joints = nq_ - 3;
  if (spec_.contact_schedule.empty() || joints <= 0 || N_ < 2) return;
  const Problem& p = mpcc_.nlp();
  const auto foot = [&](const double* q, int c) {
    Eigen::Vector2d pt;
    model_->ContactPoint(q, c, pt.data());
    return pt;
  };
  const Eigen::VectorXd qa = x.segment(q_index(0), nq_), qb = x.segment(q_index(N_), nq_);
  // Flights (every contact in swing): the base rises g t (T - t) / 2, as in ShapeAsFlight.
  const auto airborne = [&](int step) {
    for (int c = 0; c < nc_; ++c)
      if (spec_.contact_schedule[c][step]) return false;
    return true;
  };
  std::vector<double> rise(N_ + 1, 0.0);
  for (int k = 0; k < N_;) {
    if (!airborne(k)) {
      ++k;
      continue;
    }
    int end = k;
    while (end + 1 < N_ && airborne(end + 1)) ++end;
    const double T = (end - k + 1) * spec_.dt;
    for (int j = k + 1; j <= end; ++j) rise[j] = 0.5 * kGravity * (j - k) * spec_.dt * (T - (j - k) * spec_.dt);
    k = end + 1;
  }
  for (int k = 1; k < N_; ++k) x[q_index(k) + 1] += rise[k];
  std::vector<std::vector<Eigen::Vector2d>> target(N_ + 1, std::vector<Eigen::Vector2d>(nc_));
  for (int c = 0; c < nc_; ++c) {
    const std::vector<bool>& row = spec_.contact_schedule[c];
    const Eigen::Vector2d pa = foot(qa.data(), c), pb = foot(qb.data(), c);
    std::vector<std::pair<int, int>> stance;  // [first step, last step] of each stance phase
    for (int k = 0; k < N_; ++k)
      if (row[k] && (k == 0 || !row[k - 1])) stance.emplace_back(k, k);
      else if (row[k]) stance.back().second = k;
    std::vector<Eigen::Vector2d> hold;
    for (const auto& [a, b] : stance) {
      if (a == 0) {
        hold.push_back(pa);
      } else if (b == N_ - 1) {
        hold.push_back(pb);
      } else {
        const double fx = x[q_index((a + b + 1) / 2)];
        hold.emplace_back(fx, spec_.terrain.Height(fx) + model_->contact_radius(c));
      }
    }
    const double lift = std::max(spec_.swing_clearance, 0.05);
    for (int k = 0; k <= N_; ++k) {
      size_t next = 0;  // the first stance phase that ends at or after knot k - 1
      while (next < stance.size() && stance[next].second + 1 < k) ++next;
      if (next < stance.size() && stance[next].first <= k) {  // knots a..b+1 stand at the foothold
        target[k][c] = hold[next];
        continue;
      }
      const bool before = next > 0, after = next < stance.size();
      const int k0 = before ? stance[next - 1].second + 1 : 0, k1 = after ? stance[next].first : N_;
      const Eigen::Vector2d from = before ? hold[next - 1] : pa, to = after ? hold[next] : pb;
      const double s = k1 > k0 ? static_cast<double>(k - k0) / (k1 - k0) : 1.0;
      target[k][c] = (1.0 - s) * from + s * to;
      target[k][c].y() += lift * std::sin(M_PI * s) + rise[k];
    }
  }
  // Inverse kinematics of the joints at each inner knot, the base held: damped Gauss-Newton on
  // sum_c |p_c(q) - target_c|^2 within the joint limits.
  Eigen::Matrix<double, 2, Eigen::Dynamic> Jc(2, nq_);
  Eigen::MatrixXd J(2 * nc_, joints);
  Eigen::VectorXd e(2 * nc_);
  for (int k = 1; k < N_; ++k) {
    double* q = x.data() + q_index(k);
    for (int it = 0; it < 200; ++it) {
      for (int c = 0; c < nc_; ++c) {
        e.segment<2>(2 * c) = foot(q, c) - target[k][c];
        model_->ContactJacobian(q, c, Jc);
        J.middleRows<2>(2 * c) = Jc.rightCols(joints);
      }
      if (e.norm() < 1e-9) break;
      const Eigen::MatrixXd H = J.transpose() * J + 1e-6 * Eigen::MatrixXd::Identity(joints, joints);
      const Eigen::VectorXd step = H.ldlt().solve(-J.transpose() * e);
      for (int j = 0; j < joints; ++j) {
        const int i = q_index(k) + 3 + j;
        q[3 + j] = std::clamp(q[3 + j] + step[j], p.x_lower()[i], p.x_upper()[i]);
      }
    }
  }
}

Eigen::VectorXd CitoTranscription::GuessFromPlan(const Plan& plan) const {
  if (static_cast<int>(plan.trajectory.size()) != N_ + 1)
    throw std::invalid_argument("warm start has " + std::to_string(plan.trajectory.size()) +
                                " knots, the problem has " + std::to_string(N_ + 1));
  if (!plan.model.empty() && plan.model != model_->name())
    throw std::invalid_argument("warm start is for model '" + plan.model + "', the problem is '" +
                                model_->name() + "'");
  Eigen::VectorXd x = InitialGuess();
  for (int k = 0; k <= N_; ++k) {
    const Knot& kn = plan.trajectory[k];
    if (kn.q.size() != nq_ || kn.v.size() != nq_)
      throw std::invalid_argument("warm start knot " + std::to_string(k) + " has the wrong state size");
    x.segment(q_index(k), nq_) = kn.q;
    x.segment(v_index(k), nq_) = kn.v;
    if (k < N_) {
      if (kn.u.size() == nu_) x.segment(u_index(k), nu_) = kn.u;
      if (kn.lambda_n.size() == nc_) x.segment(lambda_n_index(k), nc_) = kn.lambda_n;
      if (kn.lambda_t.size() == nc_) x.segment(lambda_t_index(k), nc_) = kn.lambda_t;
    }
  }
  const Problem& p = mpcc_.nlp();
  x = x.cwiseMax(p.x_lower()).cwiseMin(p.x_upper());
  FillPostImpulseVelocity(x);
  mpcc_.InitializeSlacks(x);
  return x;
}

Eigen::VectorXd CitoTranscription::PerturbGuess(const Eigen::VectorXd& guess, unsigned seed,
                                                double amplitude) const {
  const Problem& p = mpcc_.nlp();
  Eigen::VectorXd x = guess;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (int k = 1; k < N_; ++k)
    for (int i = 0; i < nq_; ++i) x[q_index(k) + i] += u(rng);
  x = x.cwiseMax(p.x_lower()).cwiseMin(p.x_upper());
  for (int k = 1; k <= N_; ++k)
    for (int i = 0; i < nq_; ++i)
      if (p.x_lower()[v_index(k) + i] < p.x_upper()[v_index(k) + i])
        x[v_index(k) + i] = (x[q_index(k) + i] - x[q_index(k - 1) + i]) / spec_.dt;
  x = x.cwiseMax(p.x_lower()).cwiseMin(p.x_upper());
  FillPostImpulseVelocity(x);
  mpcc_.InitializeSlacks(x);
  return x;
}

Plan CitoTranscription::ExtractPlan(const Eigen::VectorXd& x) const {
  Plan plan;
  plan.model = model_->name();
  plan.dt = spec_.dt;
  plan.integrator = ToString(spec_.integrator);
  plan.input_interpolation = spec_.linear_inputs ? "linear" : "zero_order_hold";
  plan.trajectory.resize(N_ + 1);
  for (int k = 0; k <= N_; ++k) {
    Knot& kn = plan.trajectory[k];
    kn.t = k * spec_.dt;
    kn.q = x.segment(q_index(k), nq_);
    kn.v = x.segment(v_index(k), nq_);
    kn.u = k < N_ ? Eigen::VectorXd(x.segment(u_index(k), nu_)) : Eigen::VectorXd::Zero(nu_);
    kn.lambda_n = k < N_ ? Eigen::VectorXd(x.segment(lambda_n_index(k), nc_)) : Eigen::VectorXd::Zero(nc_);
    kn.lambda_t = k < N_ ? Eigen::VectorXd(x.segment(lambda_t_index(k), nc_)) : Eigen::VectorXd::Zero(nc_);
    kn.phi.resize(nc_);
    for (int c = 0; c < nc_; ++c) kn.phi[c] = EvaluateContact(*model_, spec_.terrain, kn.q.data(), c).phi;
  }
  RecomputeContactFields(plan, *model_, spec_.terrain);
  return plan;
}

std::vector<std::vector<bool>> ScheduleFromPhases(const std::vector<std::vector<double>>& phases, int steps,
                                                   double dt) {
  std::vector<std::vector<bool>> schedule;
  for (size_t c = 0; c < phases.size(); ++c) {
    const std::string which = "contact " + std::to_string(c);
    double total = 0.0;
    for (double d : phases[c]) {
      if (!std::isfinite(d) || d < 0.0) throw std::invalid_argument(which + ": a phase duration must be >= 0 s");
      total += d;
    }
    if (phases[c].empty() || std::abs(total - steps * dt) > 0.5 * dt)
      throw std::invalid_argument(which + ": the phases add up to " + std::to_string(total) + " s; the horizon is " +
                                  std::to_string(steps * dt) + " s");
    std::vector<bool> row(steps);
    size_t phase = 0;
    double end = phases[c][0];
    for (int k = 0; k < steps; ++k) {
      const double t = (k + 0.5) * dt;
      while (t > end && phase + 1 < phases[c].size()) end += phases[c][++phase];
      row[k] = phase % 2 == 0;  // even phases are stance
    }
    schedule.push_back(std::move(row));
  }
  return schedule;
}

std::vector<std::vector<bool>> ScheduleFromPlan(const Plan& plan, double threshold) {
  const int steps = static_cast<int>(plan.trajectory.size()) - 1;
  const int nc = steps > 0 ? static_cast<int>(plan.trajectory[0].lambda_n.size()) : 0;
  std::vector<std::vector<bool>> schedule(nc, std::vector<bool>(std::max(steps, 0)));
  for (int k = 0; k < steps; ++k)
    for (int c = 0; c < nc; ++c) schedule[c][k] = plan.trajectory[k].lambda_n[c] > threshold;
  return schedule;
}

double DiscoveredContactImpulse(const ContactModel& model, const CitoSpec& spec) {
  return 1e-3 * model.total_mass() * kGravity * spec.dt;
}

std::vector<std::vector<double>> PhasesOfSchedule(const std::vector<std::vector<bool>>& schedule, double dt) {
  std::vector<std::vector<double>> phases;
  for (const auto& row : schedule) {
    std::vector<int> steps{0};  // counted, then scaled: sums of dt would read 0.19999999999999998
    bool stance = true;
    for (bool s : row) {
      if (s != stance) {
        steps.push_back(0);
        stance = s;
      }
      ++steps.back();
    }
    std::vector<double> p;
    for (int n : steps) p.push_back(n * dt);
    phases.push_back(std::move(p));
  }
  return phases;
}

}  // namespace footfall::cito
