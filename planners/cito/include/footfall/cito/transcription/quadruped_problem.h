#pragma once
/// @file quadruped_problem.h
/// @brief Contact-implicit transcription of the single-rigid-body quadruped (59.6, TOWR's model
/// class) as an Mpcc: no gait is given, each foot's contact is a complementarity pair per step.
///
/// Decision variables (knots k = 0..N, steps k = 0..N-1):
///  - base position r_k, rotation vector theta_k (R_k = Exp(theta_k), so3.h), linear velocity
///    v_k (world), angular velocity w_k (body);
///  - foot positions p_{i,k} (world, i = LF, RF, LH, RH);
///  - impulses F_{i,k} (world, N s) over step k, acting at p_{i,k+1}, and the world torque
///    impulse tau_k they make about r_{k+1};
///  - per foot and step: the friction direction u (F_t = lambda_n u), the slip speed bound gamma
///    and the touchdown excess e (both >= 0).
/// Constraints (quadruped_blocks.h): LinearMomentum, ContactTorque, AngularMomentum,
/// PositionStep, OrientationStep; KinematicBox and the foot speed limit (FootStep) at every
/// knot; per foot and step
///   NonPenetration  0 <= phi(p_{k+1}) + gamma + e  ⊥  lambda_n = n . F >= 0,
/// with FrictionCone3d (and FrictionDisc, or the pyramid's bounds), SlipSpeed, TouchdownGap3d and SwingClearance3d:
/// while a foot pushes it is on the terrain, does not slide and arrived slowly. Boundary: the
/// start (pose, rest, footholds) and the goal (pose, rest, every foot on the terrain).
/// Costs: force (the legs' effort), force rate, foot speed, angular velocity.
/// With QuadrupedSpec::contact_schedule the pair of each foot and step is replaced by its mode
/// (the phase-based variant).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "footfall/cito/models/single_rigid_body.h"
#include "footfall/cito/mpcc/complementarity.h"
#include "footfall/cito/mpcc/mpcc.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/terrain/terrain3d.h"
#include "footfall/cito/transcription/cito_problem.h"

namespace footfall::cito {

/// @brief Everything that defines one quadruped instance besides the robot.
struct QuadrupedSpec {
  SingleRigidBodyQuadruped robot;
  Terrain3d terrain;
  int steps = 48;    ///< N
  double dt = 0.05;  ///< h (s)
  double mu = 0.8;
  FrictionModel friction = FrictionModel::kCone;
  Eigen::Vector3d base_initial{0.0, 0.0, 0.45};  ///< r_0 (m)
  Eigen::Vector3d theta_initial = Eigen::Vector3d::Zero();
  /// Footholds at the start, world frame; empty: each foot under its nominal position, on the
  /// terrain.
  std::vector<Eigen::Vector3d> feet_initial;
  Eigen::Vector3d base_final{1.0, 0.0, 0.45};  ///< r_N (m); z NaN: free
  Eigen::Vector3d theta_final = Eigen::Vector3d::Zero();
  double max_foot_speed = 3.0;       ///< m/s, |p_{k+1} - p_k| per axis <= this h
  double max_touchdown_speed = 1.0;  ///< m/s (<= 0: no limit)
  double swing_clearance = 0.03;     ///< m (0: none)
  /// The phase-based variant (59.9, TOWR's manner): per foot, N entries, true where the foot is
  /// in stance over step k (ScheduleFromPhases). Stance: the foot is on the terrain, does not slip
  /// and arrived slowly (the pair's conditions held at 0); swing: it carries no impulse. No
  /// complementarity is left. Empty: contact-implicit, the gait is discovered.
  std::vector<std::vector<bool>> contact_schedule;
  /// Points of each step's chord (evenly spaced, interior) held outside the terrain (0: none);
  /// CheckQuadrupedPlan samples 9 of them. Needed where a foot passes a box's edge (box, stairs).
  int chord_points = 0;
  /// >= 0: a pushing foot stands on a box's top or the ground, this (m) plus the rounding from
  /// every edge (FootholdDistance); < 0: no such condition.
  double foothold_margin = -1.0;
  struct Weights {
    /// w sum_k |F_k|^2 / (m g h)^2, per foot: the legs' effort, least when the weight is shared
    /// by many feet (four feet carry m g h for 1/4 of what two do), so that feet swing briefly.
    double force = 1e-1;
    double force_rate = 1e-2;        ///< w sum_k |F_{k+1} - F_k|^2 / (m g h)^2, per foot
    double foot_speed = 1e-2;        ///< w sum_k |p_{k+1} - p_k|^2 / h
    /// w sum_k h |w_k|^2: a base that rocks little. At 1e-2 the 0.4 m step pitched on its front
    /// feet with the hind ones in the air, held by friction near the cone, and MuJoCo's counterpart
    /// pitched 0.2 rad off; at 10 it passes with 3 cm of margin (quadruped_test.cc).
    double angular_velocity = 10.0;
    double contact_multipliers = 1e-3;  ///< w sum_k h (|u|^2 + gamma^2 + e^2) per foot
  } weights;
};

/// @brief One knot of a quadruped plan.
struct QuadrupedKnot {
  double t = 0.0;
  Eigen::Vector3d r, theta, v, w;  ///< base position, rotation vector, velocity (world), angular velocity (body)
  std::array<Eigen::Vector3d, SingleRigidBodyQuadruped::kFeet> feet;
  /// World impulse per foot over step k -> k+1 (zero at the last knot), acting at feet of knot k+1.
  std::array<Eigen::Vector3d, SingleRigidBodyQuadruped::kFeet> impulse;
};

/// @brief Validity recomputed from the trajectory alone (quadruped_validation.cc), with its own
/// rotations (Eigen's AngleAxis) and no torque variable.
struct QuadrupedCheck {
  double dynamics_residual = 0.0;         ///< max |Newton–Euler and pose-step residual| (N s, kg m^2/s, m, rad)
  /// max over steps and feet of |min(phi(p_{k+1}), lambda_n)| and |min(lambda_n, slip speed)|.
  double complementarity_residual = 0.0;
  double penetration = 0.0;               ///< max(0, -phi) of the feet at the knots
  /// max(0, -phi) between the knots, the feet on their chords (9 points a step): the planar
  /// models' swept_penetration, valid up to QuadrupedTolerances::swept.
  double swept_penetration = 0.0;
  double friction_violation = 0.0;        ///< max(0, |F_t| - mu lambda_n, -lambda_n)
  double kinematic_violation = 0.0;       ///< max excess of a foot over its kinematic box (m)
  double max_stance_slip = 0.0;           ///< largest tangential displacement of a pushing foot (m)
  bool valid = false;
};

struct QuadrupedPlan {
  std::string status;  ///< solved | acceptable | infeasible | max_iter | diverged | error
  std::string message;
  std::string strategy;
  double cost = 0.0;
  double dt = 0.0;
  int iterations = 0;
  double solve_time_s = 0.0;
  double solver_complementarity = 0.0;
  std::vector<QuadrupedKnot> trajectory;
  QuadrupedCheck check;
};

/// Tolerances of QuadrupedCheck::valid.
struct QuadrupedTolerances {
  double dynamics = 1e-6;
  double complementarity = 1e-6;
  double penetration = 1e-6;
  double friction = 1e-6;
  double kinematics = 1e-6;
  double slip = 1e-6;  ///< m, tangential displacement of a pushing foot over a step
  /// m, between knots (PlanTolerances::swept, the planar rule: a millimetre is about what a stiff
  /// simulated contact penetrates; the motion between knots is an interpolation).
  double swept = 1e-3;
  /// An impulse above this fraction of m g h counts as pushing (the planar referee's threshold).
  double contact_impulse = 1e-3;
};

/// @brief The Mpcc of a QuadrupedSpec and the layout of its variables.
class QuadrupedTranscription {
 public:
  static constexpr int kFeet = SingleRigidBodyQuadruped::kFeet;
  explicit QuadrupedTranscription(QuadrupedSpec spec);

  const QuadrupedSpec& spec() const { return spec_; }
  const Mpcc& mpcc() const { return mpcc_; }

  // Indices of the first of 3 entries.
  int r_index(int k) const { return r_ + 3 * k; }
  int theta_index(int k) const { return theta_ + 3 * k; }
  int v_index(int k) const { return v_ + 3 * k; }
  int w_index(int k) const { return w_ + 3 * k; }
  int foot_index(int k, int i) const { return feet_ + 3 * (kFeet * k + i); }
  int impulse_index(int k, int i) const { return impulse_ + 3 * (kFeet * k + i); }
  int torque_index(int k) const { return torque_ + 3 * k; }

  /// The start footholds (spec.feet_initial, or each foot under its nominal position).
  std::array<Eigen::Vector3d, kFeet> InitialFootholds() const;
  /// TOWR's heuristic start (59.9): the base on the straight line from start to goal, each foot
  /// under its nominal position on the terrain, the weight shared by the feet (Share); user variables and
  /// lifted slacks.
  Eigen::VectorXd InitialGuess() const;
  /// A start from a trajectory of N + 1 knots (a warm start: a plan of the same horizon), with
  /// the torque impulse, friction directions and slip speeds it implies; throws
  /// std::invalid_argument if the number of knots differs.
  Eigen::VectorXd GuessFromTrajectory(const std::vector<QuadrupedKnot>& trajectory) const;
  /// The trajectory of x (dim mpcc().nlp().num_variables()).
  std::vector<QuadrupedKnot> ExtractTrajectory(const Eigen::VectorXd& x) const;

 private:
  void AddDynamics();
  void AddFeet();
  void AddBoundary();
  void AddCosts();
  /// The torque impulses and slip speeds of x's own knots and impulses, x within its bounds, the
  /// lifted slacks at their functions.
  void CompleteGuess(Eigen::VectorXd& x) const;
  /// The share of m g h that foot i carries over step k in the heuristic start: 1/4, or with a
  /// schedule 1 / (feet in stance) in stance and 0 in swing.
  double Share(int k, int i) const;
  /// How far from an edge a pushing foot stands: the foothold margin plus the edges' rounding.
  double FootholdMargin() const { return std::max(0.0, spec_.foothold_margin) + spec_.terrain.edge_radius(); }
  /// The nearest point to (x, y) where a pushing foot may stand, on the terrain.
  Eigen::Vector3d Foothold(double x, double y) const;
  /// With a contact schedule, the heuristic feet per knot (TOWR's: still in stance at nominal
  /// footholds, a lifted chord in swing), the base at knot k at (base_r[k], base_theta[k]).
  std::vector<std::array<Eigen::Vector3d, kFeet>> ScheduledFeet(const std::vector<Eigen::Vector3d>& base_r,
                                                                const std::vector<Eigen::Vector3d>& base_theta) const;

  QuadrupedSpec spec_;
  Mpcc mpcc_;
  int N_ = 0;
  int r_ = 0, theta_ = 0, v_ = 0, w_ = 0, feet_ = 0, impulse_ = 0, torque_ = 0, friction_ = 0, gamma_ = 0, excess_ = 0;
  std::vector<int> final_gap_;  ///< lifted phi(p_{i,N}) per foot
  int foothold_distance_ = -1;
};

/// The start footholds: spec.feet_initial, or each foot under its nominal position at the start
/// pose, on the terrain (Terrain3d::Height).
std::array<Eigen::Vector3d, SingleRigidBodyQuadruped::kFeet> InitialFootholds(const QuadrupedSpec& spec);

/// Recomputes validity from the trajectory alone (quadruped_validation.cc).
QuadrupedCheck CheckQuadrupedPlan(const QuadrupedSpec& spec, const std::vector<QuadrupedKnot>& trajectory,
                                  const QuadrupedTolerances& tolerances = {});

}  // namespace footfall::cito
