#include "footfall/cito/transcription/quadruped_problem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "footfall/cito/models/so3.h"
#include "footfall/cito/nlp/variable_indices.h"
#include "footfall/cito/transcription/cito_blocks.h"
#include "footfall/cito/transcription/quadruped_blocks.h"

namespace footfall::cito {

namespace {

using quadruped::kGravity;

std::string Tag(int k, int i = -1) {
  return "[" + std::to_string(k) + "]" + (i >= 0 ? "[" + std::to_string(i) + "]" : "");
}

}  // namespace

QuadrupedTranscription::QuadrupedTranscription(QuadrupedSpec spec) : spec_(std::move(spec)), N_(spec_.steps) {
  if (N_ < 2) throw std::invalid_argument("quadruped: steps must be at least 2");
  if (!(spec_.dt > 0.0)) throw std::invalid_argument("quadruped: dt must be positive");
  if (!(spec_.mu > 0.0)) throw std::invalid_argument("quadruped: mu must be positive");
  if (!spec_.contact_schedule.empty()) {
    if (static_cast<int>(spec_.contact_schedule.size()) != kFeet)
      throw std::invalid_argument("quadruped: the contact schedule has " + std::to_string(spec_.contact_schedule.size()) +
                                  " rows, one per foot (4) needed");
    for (const auto& row : spec_.contact_schedule)
      if (static_cast<int>(row.size()) != N_)
        throw std::invalid_argument("quadruped: a contact schedule row has " + std::to_string(row.size()) +
                                    " steps, the horizon " + std::to_string(N_));
  }
  if (!spec_.feet_initial.empty() && spec_.feet_initial.size() != kFeet)
    throw std::invalid_argument("quadruped: feet_initial needs 4 footholds");
  Problem& p = mpcc_.nlp();
  const int knots = N_ + 1;
  const double m = spec_.robot.mass, h = spec_.dt;
  // Bounds that only keep the iterates physical: |theta| < pi per axis (Exp is one-to-one there)
  // and impulses of at most 5 m g per foot.
  r_ = p.AddVariableSet("base_position", 3 * knots);
  theta_ = p.AddVariableSet("base_rotation", 3 * knots, -2.5, 2.5);
  v_ = p.AddVariableSet("base_velocity", 3 * knots, -10.0, 10.0);
  w_ = p.AddVariableSet("base_angular_velocity", 3 * knots, -10.0, 10.0);
  feet_ = p.AddVariableSet("feet", 3 * kFeet * knots);
  const double impulse_bound = 5.0 * m * kGravity * h;
  impulse_ = p.AddVariableSet("impulse", 3 * kFeet * N_, -impulse_bound, impulse_bound);
  torque_ = p.AddVariableSet("torque_impulse", 3 * N_);
  // The friction direction u (FrictionCone3d): in the disc |u| <= mu (a row), or in the pyramid's
  // square |u_j| <= mu / sqrt(2) (its bounds).
  const double u_bound = spec_.friction == FrictionModel::kPyramid ? spec_.mu / std::sqrt(2.0) : spec_.mu;
  friction_ = p.AddVariableSet("friction_direction", 2 * kFeet * N_, -u_bound, u_bound);
  gamma_ = p.AddVariableSet("slip_speed", kFeet * N_, 0.0, 10.0);
  if (spec_.max_touchdown_speed > 0) excess_ = p.AddVariableSet("touchdown_excess", kFeet * N_, 0.0, kInf);
  if (spec_.foothold_margin >= 0) foothold_distance_ = p.AddVariableSet("foothold_distance", kFeet * N_, 0.0, 10.0);
  AddDynamics();
  AddFeet();
  AddBoundary();
  AddCosts();
  p.x_initial() = InitialGuess();
  p.Finalize();
}

void QuadrupedTranscription::AddDynamics() {
  Problem& p = mpcc_.nlp();
  const double m = spec_.robot.mass, h = spec_.dt;
  for (int k = 0; k < N_; ++k) {
    const std::string tag = Tag(k);
    std::vector<int> impulses, feet1;
    for (int i = 0; i < kFeet; ++i) {
      const auto f = Range(impulse_index(k, i), 3), pf = Range(foot_index(k + 1, i), 3);
      impulses.insert(impulses.end(), f.begin(), f.end());
      feet1.insert(feet1.end(), pf.begin(), pf.end());
    }
    p.AddConstraint(MakeAutoDiff("LinearMomentum" + tag, 3, Concat({Range(v_index(k), 3), Range(v_index(k + 1), 3), impulses}),
                                 quadruped::LinearMomentum{m}),
                    Eigen::Vector3d(0.0, 0.0, -m * kGravity * h), Eigen::Vector3d(0.0, 0.0, -m * kGravity * h));
    p.AddConstraint(MakeAutoDiff("ContactTorque" + tag, 3,
                                 Concat({Range(torque_index(k), 3), Range(r_index(k + 1), 3), feet1, impulses}),
                                 quadruped::ContactTorque{}),
                    0.0, 0.0);
    p.AddConstraint(MakeAutoDiff("AngularMomentum" + tag, 3,
                                 Concat({Range(w_index(k), 3), Range(w_index(k + 1), 3), Range(theta_index(k + 1), 3),
                                         Range(torque_index(k), 3)}),
                                 quadruped::AngularMomentum{spec_.robot.inertia, h}),
                    0.0, 0.0);
    p.AddConstraint(MakeAutoDiff("PositionStep" + tag, 3,
                                 Concat({Range(r_index(k), 3), Range(r_index(k + 1), 3), Range(v_index(k), 3), Range(v_index(k + 1), 3)}),
                                 quadruped::PositionStep{h}),
                    0.0, 0.0);
    p.AddConstraint(MakeAutoDiff("OrientationStep" + tag, 3,
                                 Concat({Range(theta_index(k), 3), Range(theta_index(k + 1), 3), Range(w_index(k), 3),
                                         Range(w_index(k + 1), 3)}),
                                 quadruped::OrientationStep{h}),
                    0.0, 0.0);
  }
}

void QuadrupedTranscription::AddFeet() {
  Problem& p = mpcc_.nlp();
  const SingleRigidBodyQuadruped& robot = spec_.robot;
  const double h = spec_.dt, mu = spec_.mu;
  const Terrain3d* terrain = &spec_.terrain;
  for (int k = 0; k <= N_; ++k)
    for (int i = 0; i < kFeet; ++i) {
      const Eigen::Vector3d lo = robot.nominal_feet[i] - robot.max_deviation;
      const Eigen::Vector3d hi = robot.nominal_feet[i] + robot.max_deviation;
      p.AddConstraint(MakeAutoDiff("KinematicBox" + Tag(k, i), 3,
                                   Concat({Range(theta_index(k), 3), Range(r_index(k), 3), Range(foot_index(k, i), 3)}),
                                   quadruped::KinematicBox{}),
                      lo, hi);
    }
  final_gap_.assign(kFeet, -1);
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < kFeet; ++i) {
      const std::string tag = Tag(k, i);
      const auto p0 = Range(foot_index(k, i), 3), p1 = Range(foot_index(k + 1, i), 3);
      const auto F = Range(impulse_index(k, i), 3);
      const double step = spec_.max_foot_speed * h;
      p.AddConstraint(MakeAutoDiff("FootStep" + tag, 3, Concat({p0, p1}), quadruped::FootStep{}), -step, step);
      // NonPenetration (59.2.1 in 3-D): the lifted gap's bound is non-penetration itself.
      const int phi = mpcc_.AddLiftedSlack("phi" + tag, MakeAutoDiff("phi" + tag, 1, p1, quadruped::FootGap{terrain}));
      if (k == N_ - 1) final_gap_[i] = phi;
      const int lambda_n = mpcc_.AddLiftedSlack(
          "lambda_n" + tag, MakeAutoDiff("lambda_n" + tag, 1, Concat({p1, F}), quadruped::NormalImpulse{terrain}));
      const int u = friction_ + 2 * (kFeet * k + i);
      p.AddConstraint(MakeAutoDiff("FrictionCone" + tag, 2, Concat({p1, F, {u, u + 1}}), quadruped::FrictionCone3d{terrain}),
                      0.0, 0.0);
      if (spec_.friction == FrictionModel::kCone)
        p.AddConstraint(MakeAutoDiff("FrictionDisc" + tag, 1, {u, u + 1}, quadruped::FrictionDisc{mu}), 0.0, kInf);
      const int gamma = gamma_ + kFeet * k + i;
      // A given stance (59.9) states each condition by itself: no gap, no slip (two equality rows),
      // no touchdown excess, no foothold distance, each term fixed at 0. Bounding their sum by 0
      // with every term >= 0 left the interior point method no interior (MFCQ fails: the terms'
      // only feasible point is 0), and the two rows +-slip >= 0 the same; on rough terrain Ipopt
      // stalled near the solution with growing multipliers (the box step-up from some starts).
      const bool given_stance = !spec_.contact_schedule.empty() && spec_.contact_schedule[i][k];
      auto fix_zero = [&](int j) { p.x_lower()[j] = p.x_upper()[j] = 0.0; };
      if (given_stance) {
        fix_zero(phi);
        fix_zero(gamma);
        p.AddConstraint(MakeAutoDiff("StanceSlip" + tag, 2, Concat({p0, p1}), quadruped::StanceSlip{terrain}), 0.0, 0.0);
      } else {
        p.AddConstraint(MakeAutoDiff("SlipSpeed" + tag, 4, Concat({p0, p1, {gamma}}), quadruped::SlipSpeed{terrain, h}),
                        0.0, kInf);
      }
      // What must vanish while the foot pushes, as non-negative terms of one pair: its gap, its
      // slip and its touchdown excess (cito_problem.cc ContactConditions, the planar rule).
      std::vector<int> in_contact{phi, gamma};
      if (spec_.max_touchdown_speed > 0) {
        const int e = excess_ + kFeet * k + i;
        p.AddConstraint(MakeAutoDiff("TouchdownSpeed" + tag, 1, Concat({p0, {e}}), quadruped::TouchdownGap3d{terrain}),
                        -h * spec_.max_touchdown_speed, kInf);
        in_contact.push_back(e);
        if (given_stance) fix_zero(e);
      }
      if (spec_.swing_clearance > 0)
        p.AddConstraint(MakeAutoDiff("SwingClearance" + tag, 1, Concat({p0, p1}),
                                     quadruped::SwingClearance3d{terrain, spec_.swing_clearance, h}),
                        0.0, kInf);
      if (!terrain->boxes().empty())
        for (int c = 1; c <= spec_.chord_points; ++c) {
          const double s = static_cast<double>(c) / (spec_.chord_points + 1);
          p.AddConstraint(MakeAutoDiff("ChordGap" + tag + "[" + std::to_string(c) + "]", 1, Concat({p0, p1}),
                                       quadruped::ChordGap3d{terrain, s}),
                          0.0, kInf);
        }
      if (foothold_distance_ >= 0 && !terrain->boxes().empty()) {
        const int eta = foothold_distance_ + kFeet * k + i;
        p.AddConstraint(MakeAutoDiff("FootholdDistance" + tag, 1, Concat({p1, {eta}}),
                                     quadruped::FootholdDistance{terrain, FootholdMargin()}),
                        0.0, kInf);
        in_contact.push_back(eta);
        if (given_stance) fix_zero(eta);
      }
      if (given_stance) continue;
      const int conditions = mpcc_.AddLiftedSlack(
          "ContactConditions" + tag,
          MakeAutoDiff("ContactConditions" + tag, 1, in_contact,
                       LinearForm{Eigen::VectorXd::Ones(static_cast<Eigen::Index>(in_contact.size()))}));
      if (spec_.contact_schedule.empty()) {
        mpcc_.AddComplementarity("NonPenetration" + tag, conditions, lambda_n);
      } else {
        p.x_upper()[lambda_n] = 0.0;  // swing: n . F = 0, so F_t = lambda_n u = 0 too
      }
    }
}

void QuadrupedTranscription::AddBoundary() {
  Problem& p = mpcc_.nlp();
  auto fix = [&](int index, const Eigen::Vector3d& value) {
    for (int j = 0; j < 3; ++j)
      if (std::isfinite(value[j])) p.x_lower()[index + j] = p.x_upper()[index + j] = value[j];
  };
  fix(r_index(0), spec_.base_initial);
  fix(theta_index(0), spec_.theta_initial);
  fix(v_index(0), Eigen::Vector3d::Zero());
  fix(w_index(0), Eigen::Vector3d::Zero());
  const auto start = InitialFootholds();
  for (int i = 0; i < kFeet; ++i) fix(foot_index(0, i), start[i]);
  fix(r_index(N_), spec_.base_final);
  fix(theta_index(N_), spec_.theta_final);
  // At rest over the last step as well: m (v_N - v_{N-1}) = 0 makes the feet carry m g h, so
  // the robot ends standing, not falling through the horizon's end.
  for (int k : {N_ - 1, N_}) {
    fix(v_index(k), Eigen::Vector3d::Zero());
    fix(w_index(k), Eigen::Vector3d::Zero());
  }
  for (int i = 0; i < kFeet; ++i) p.x_upper()[final_gap_[i]] = 0.0;  // every foot on the terrain
}

void QuadrupedTranscription::AddCosts() {
  Problem& p = mpcc_.nlp();
  const auto& w = spec_.weights;
  const double h = spec_.dt, weight = spec_.robot.mass * kGravity * h;
  for (int k = 0; k < N_; ++k)
    for (int i = 0; i < kFeet; ++i) {
      if (w.force > 0)
        p.AddCost(MakeAutoDiff("Force" + Tag(k, i), 1, Range(impulse_index(k, i), 3),
                               WeightedSquares{Eigen::Vector3d::Constant(w.force / (weight * weight)), Eigen::Vector3d::Zero()}));
      if (w.force_rate > 0 && k + 1 < N_)
        p.AddCost(MakeAutoDiff("ForceRate" + Tag(k, i), 1,
                               Concat({Range(impulse_index(k, i), 3), Range(impulse_index(k + 1, i), 3)}),
                               ImpulseRate{3, w.force_rate / (weight * weight)}));
      if (w.foot_speed > 0)
        p.AddCost(MakeAutoDiff("FootSpeed" + Tag(k, i), 1,
                               Concat({Range(foot_index(k, i), 3), Range(foot_index(k + 1, i), 3)}),
                               ImpulseRate{3, w.foot_speed / h}));
    }
  // The friction direction, the slip-speed bound and the touchdown excess are free while a foot
  // is in the air: a flat
  // direction slows the interior point method (CostWeights::friction_multiplier, the planar rule).
  if (w.contact_multipliers > 0)
    for (int k = 0; k < N_; ++k)
      for (int i = 0; i < kFeet; ++i) {
        const int u = friction_ + 2 * (kFeet * k + i);
        std::vector<int> vars{u, u + 1, gamma_ + kFeet * k + i};
        if (spec_.max_touchdown_speed > 0) vars.push_back(excess_ + kFeet * k + i);
        if (foothold_distance_ >= 0) vars.push_back(foothold_distance_ + kFeet * k + i);
        const auto n = static_cast<Eigen::Index>(vars.size());
        p.AddCost(MakeAutoDiff("ContactMultiplierRegularization" + Tag(k, i), 1, vars,
                               WeightedSquares{Eigen::VectorXd::Constant(n, w.contact_multipliers * h), Eigen::VectorXd::Zero(n)}));
      }
  if (w.angular_velocity > 0)
    for (int k = 1; k < N_; ++k)
      p.AddCost(MakeAutoDiff("AngularVelocity" + Tag(k), 1, Range(w_index(k), 3),
                             WeightedSquares{Eigen::Vector3d::Constant(w.angular_velocity * h), Eigen::Vector3d::Zero()}));
}

double QuadrupedTranscription::Share(int k, int i) const {
  if (spec_.contact_schedule.empty()) return 1.0 / kFeet;
  if (!spec_.contact_schedule[i][k]) return 0.0;
  int stance = 0;
  for (int j = 0; j < kFeet; ++j) stance += spec_.contact_schedule[j][k];
  return 1.0 / stance;
}

std::array<Eigen::Vector3d, QuadrupedTranscription::kFeet> QuadrupedTranscription::InitialFootholds() const {
  return cito::InitialFootholds(spec_);
}

std::array<Eigen::Vector3d, SingleRigidBodyQuadruped::kFeet> InitialFootholds(const QuadrupedSpec& spec) {
  std::array<Eigen::Vector3d, SingleRigidBodyQuadruped::kFeet> out;
  const Eigen::Matrix3d R = so3::Exp<double>(spec.theta_initial);
  for (int i = 0; i < SingleRigidBodyQuadruped::kFeet; ++i) {
    if (!spec.feet_initial.empty()) {
      out[i] = spec.feet_initial[i];
      continue;
    }
    const Eigen::Vector3d nominal = spec.base_initial + R * spec.robot.nominal_feet[i];
    out[i] = Eigen::Vector3d(nominal.x(), nominal.y(), spec.terrain.Height(nominal.x(), nominal.y()));
  }
  return out;
}

Eigen::VectorXd QuadrupedTranscription::InitialGuess() const {
  const Problem& p = mpcc_.nlp();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.num_variables());
  const double T = N_ * spec_.dt, m = spec_.robot.mass, h = spec_.dt;
  Eigen::Vector3d goal = spec_.base_final;
  if (!std::isfinite(goal.z())) goal.z() = spec_.base_initial.z();
  const auto start = InitialFootholds();
  // Over a gap (no ground, no box under the foot) a guessed foot keeps the height of its last
  // support instead of Height's "1 m below the lowest top", which is far outside its kinematic box.
  std::array<double, kFeet> last_z;
  for (int i = 0; i < kFeet; ++i) last_z[i] = start[i].z();
  auto over_support = [&](double x, double y) {
    if (spec_.terrain.has_ground()) return true;
    for (const auto& b : spec_.terrain.boxes())
      if (x >= b.x_min && x <= b.x_max && y >= b.y_min && y <= b.y_max) return true;
    return false;
  };
  auto base_at = [&](int k) {
    const double s = static_cast<double>(k) / N_;
    return std::make_pair(Eigen::Vector3d((1 - s) * spec_.base_initial + s * goal),
                          Eigen::Vector3d((1 - s) * spec_.theta_initial + s * spec_.theta_final));
  };
  std::vector<Eigen::Vector3d> base_r, base_theta;
  for (int k = 0; k <= N_; ++k) {
    base_r.push_back(base_at(k).first);
    base_theta.push_back(base_at(k).second);
  }
  const std::vector<std::array<Eigen::Vector3d, kFeet>> scheduled =
      spec_.contact_schedule.empty() ? std::vector<std::array<Eigen::Vector3d, kFeet>>{}
                                     : ScheduledFeet(base_r, base_theta);
  for (int k = 0; k <= N_; ++k) {
    const auto [r, theta] = base_at(k);
    x.segment<3>(r_index(k)) = r;
    x.segment<3>(theta_index(k)) = theta;
    if (k > 0 && k < N_ - 1) x.segment<3>(v_index(k)) = (goal - spec_.base_initial) / T;
    for (int i = 0; i < kFeet; ++i) {
      Eigen::Vector3d foot;
      if (!scheduled.empty()) {
        foot = scheduled[k][i];
      } else {  // each foot carried along with the base, on the terrain
        foot = start[i] + (r - spec_.base_initial);
        if (over_support(foot.x(), foot.y())) last_z[i] = spec_.terrain.Height(foot.x(), foot.y());
        foot.z() = last_z[i];
      }
      x.segment<3>(foot_index(k, i)) = foot;
      if (k < N_) x.segment<3>(impulse_index(k, i)) = Eigen::Vector3d(0.0, 0.0, m * kGravity * h * Share(k, i));
    }
  }
  CompleteGuess(x);
  return x;
}

Eigen::Vector3d QuadrupedTranscription::Foothold(double x, double y) const {
  // Where a pushing foot may stand: a box's top shrunk by the margin and the rounding, or the
  // ground an edge radius off every box (Terrain3d::FootholdDistance; FootholdDistance keeps
  // pushing feet there). The guess keeps its ground footholds `m` off the boxes' sides.
  const double m = FootholdMargin();
  Eigen::Vector2d best(x, y);
  double best_distance = kInf;
  auto consider = [&](const Eigen::Vector2d& c) {
    const double d = (c - Eigen::Vector2d(x, y)).norm();
    if (d < best_distance) best_distance = d, best = c;
  };
  bool on_ground = spec_.terrain.has_ground();
  for (const TerrainBox3d& b : spec_.terrain.boxes()) {
    if (b.x_max - b.x_min > 2 * m && b.y_max - b.y_min > 2 * m)
      consider(Eigen::Vector2d(std::clamp(x, b.x_min + m, b.x_max - m), std::clamp(y, b.y_min + m, b.y_max - m)));
    if (x > b.x_min - m && x < b.x_max + m && y > b.y_min - m && y < b.y_max + m) {
      on_ground = false;  // the ground here is under or beside this box: out to its grown sides
      if (spec_.terrain.has_ground())
        for (const Eigen::Vector2d& c : {Eigen::Vector2d(b.x_min - m, y), Eigen::Vector2d(b.x_max + m, y),
                                         Eigen::Vector2d(x, b.y_min - m), Eigen::Vector2d(x, b.y_max + m)})
          consider(c);
    }
  }
  if (on_ground) best = Eigen::Vector2d(x, y);
  return Eigen::Vector3d(best.x(), best.y(), spec_.terrain.Height(best.x(), best.y()));
}

std::vector<std::array<Eigen::Vector3d, QuadrupedTranscription::kFeet>> QuadrupedTranscription::ScheduledFeet(
    const std::vector<Eigen::Vector3d>& base_r, const std::vector<Eigen::Vector3d>& base_theta) const {
  // TOWR's heuristic for a given gait (59.9): a foot stands still through each stance phase, at
  // its nominal position under the base at the phase's middle moved to the nearest foothold
  // (Foothold), and swings to the next one along a chord lifted by the swing clearance. A guess
  // that carries the feet along with the base slides every stance foot and, over a gap, puts
  // it in the air: on a 0.15 m gap Ipopt then ended at its iteration limit, infeasible.
  std::vector<std::array<Eigen::Vector3d, kFeet>> feet(N_ + 1);
  const auto start = InitialFootholds();
  auto nominal = [&](int k, int i) {
    const Eigen::Vector3d p = base_r[k] + so3::Exp<double>(base_theta[k]) * spec_.robot.nominal_feet[i];
    return Foothold(p.x(), p.y());
  };
  const double lift = std::max(spec_.swing_clearance, 0.03) + 0.02;
  for (int i = 0; i < kFeet; ++i) {
    const std::vector<bool>& stance = spec_.contact_schedule[i];
    Eigen::Vector3d hold = start[i];
    feet[0][i] = hold;
    for (int a = 0; a < N_;) {
      int b = a;
      while (b < N_ && stance[b] == stance[a]) ++b;  // steps [a, b) of one phase
      if (stance[a]) {
        for (int k = a + 1; k <= b; ++k) feet[k][i] = hold;
      } else {
        int c = b;  // the next stance phase [b, c)
        while (c < N_ && stance[c]) ++c;
        // The last stance lasts to the goal, where the base ends: its foothold is the goal's
        // (at the middle of a long last stance a hind foot fell short of a box it must end on).
        const Eigen::Vector3d target = c < N_ ? nominal((b + c) / 2, i) : nominal(N_, i);
        // The chord's lift clears the terrain under it (a step up or down on the way) by `lift`:
        // a chord lifted by 5 cm only cut the corner of a 0.1 m box, and Ipopt, the foot inside
        // the box, pushed it back out of the wall instead of up over the edge.
        double a_lift = lift;
        for (int j = 1; j < 10; ++j) {
          const double s = j / 10.0;
          const Eigen::Vector3d c = (1 - s) * hold + s * target;
          a_lift = std::max(a_lift, (spec_.terrain.Height(c.x(), c.y()) + lift - c.z()) / std::sin(M_PI * s));
        }
        a_lift = std::min(a_lift, 0.3);
        for (int k = a + 1; k <= b; ++k) {
          const double s = static_cast<double>(k - a) / (b - a);
          feet[k][i] = (1 - s) * hold + s * target + Eigen::Vector3d(0, 0, a_lift * std::sin(M_PI * s));
        }
        hold = target;
      }
      a = b;
    }
  }
  return feet;
}

Eigen::VectorXd QuadrupedTranscription::GuessFromTrajectory(const std::vector<QuadrupedKnot>& t) const {
  if (static_cast<int>(t.size()) != N_ + 1)
    throw std::invalid_argument("quadruped: the guess has " + std::to_string(t.size()) + " knots, the problem " +
                                std::to_string(N_ + 1));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(mpcc_.nlp().num_variables());
  for (int k = 0; k <= N_; ++k) {
    x.segment<3>(r_index(k)) = t[k].r;
    x.segment<3>(theta_index(k)) = t[k].theta;
    x.segment<3>(v_index(k)) = t[k].v;
    x.segment<3>(w_index(k)) = t[k].w;
    for (int i = 0; i < kFeet; ++i) {
      x.segment<3>(foot_index(k, i)) = t[k].feet[i];
      if (k == N_) continue;
      x.segment<3>(impulse_index(k, i)) = t[k].impulse[i];
      // The friction direction of F_t = lambda_n u in the contact frame at p_{k+1} (FrictionCone3d).
      so3::Vec3<double> n, t1, t2;
      quadruped::TerrainFrame(spec_.terrain, t[k + 1].feet[i].data(), n, t1, t2);
      const double lambda_n = n.dot(t[k].impulse[i]);
      if (lambda_n > 1e-9) {
        const int u = friction_ + 2 * (kFeet * k + i);
        x[u] = t1.dot(t[k].impulse[i]) / lambda_n;
        x[u + 1] = t2.dot(t[k].impulse[i]) / lambda_n;
      }
    }
  }
  CompleteGuess(x);
  return x;
}

void QuadrupedTranscription::CompleteGuess(Eigen::VectorXd& x) const {
  const Problem& p = mpcc_.nlp();
  const double h = spec_.dt;
  for (int k = 0; k < N_; ++k) {  // the torque impulse of the guess's own impulses
    Eigen::Vector3d tau = Eigen::Vector3d::Zero();
    for (int i = 0; i < kFeet; ++i)
      tau += (x.segment<3>(foot_index(k + 1, i)) - x.segment<3>(r_index(k + 1))).cross(x.segment<3>(impulse_index(k, i)));
    x.segment<3>(torque_index(k)) = tau;
    // The slip speed and touchdown excess at the least values their rows allow (SlipSpeed,
    // TouchdownGap3d): a stance foot of the guess's own plan then has its conditions at 0. The
    // whole displacement |p_{k+1} - p_k| / h counted a touchdown's vertical speed as slip: from
    // a solved trot's own plan the start was 0.54 off in the stance conditions, and the warm
    // solve took 28 iterations where the cold one takes 25.
    for (int i = 0; i < kFeet; ++i) {
      const Eigen::Vector3d p0 = x.segment<3>(foot_index(k, i)), p1 = x.segment<3>(foot_index(k + 1, i));
      so3::Vec3<double> n, t1, t2;
      quadruped::TerrainFrame(spec_.terrain, p1.data(), n, t1, t2);
      x[gamma_ + kFeet * k + i] = std::max(std::abs(t1.dot(p1 - p0)), std::abs(t2.dot(p1 - p0))) / h;
      if (spec_.max_touchdown_speed > 0)
        x[excess_ + kFeet * k + i] = std::max(0.0, spec_.terrain.Distance(p0.data()) - h * spec_.max_touchdown_speed);
    }
    if (foothold_distance_ >= 0)
      for (int i = 0; i < kFeet; ++i)
        x[foothold_distance_ + kFeet * k + i] =
            std::max(0.0, spec_.terrain.FootholdDistance(x.data() + foot_index(k + 1, i), FootholdMargin()));
  }
  x = x.cwiseMax(p.x_lower()).cwiseMin(p.x_upper());
  mpcc_.InitializeSlacks(x);
}

std::vector<QuadrupedKnot> QuadrupedTranscription::ExtractTrajectory(const Eigen::VectorXd& x) const {
  std::vector<QuadrupedKnot> out(N_ + 1);
  for (int k = 0; k <= N_; ++k) {
    QuadrupedKnot& kn = out[k];
    kn.t = k * spec_.dt;
    kn.r = x.segment<3>(r_index(k));
    kn.theta = x.segment<3>(theta_index(k));
    kn.v = x.segment<3>(v_index(k));
    kn.w = x.segment<3>(w_index(k));
    for (int i = 0; i < kFeet; ++i) {
      kn.feet[i] = x.segment<3>(foot_index(k, i));
      kn.impulse[i] = k < N_ ? Eigen::Vector3d(x.segment<3>(impulse_index(k, i))) : Eigen::Vector3d::Zero();
    }
  }
  return out;
}

}  // namespace footfall::cito
