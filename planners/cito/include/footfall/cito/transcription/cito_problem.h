#pragma once
/// @file cito_problem.h
/// @brief The CITO transcription of 59.2.1 as an Mpcc.
///
/// Decision variables: x_0..x_N = (q, v), u_0..u_{N-1}, contact impulses
/// lambda_n, lambda_t at every knot for every potential contact, friction
/// multipliers, and the lifted slacks of the complementarity pairs.
/// Constraints (one small class per idea, see cito_blocks.h):
///  - TimeSteppingDynamics: Stewart–Trinkle semi-implicit Euler (59.2.2)
///      M(q_k)(v_{k+1} - v_k) = h_s (B u_k - h(q_k, v_k)) + J_c(q_k)^T (n lambda_n + t lambda_t)
///      q_{k+1} = q_k + h_s v_{k+1}
///  - NonPenetration: phi(q_{k+1}) >= 0, lambda_n >= 0, 0 <= phi ⊥ lambda_n >= 0
///  - CollisionDistance, SweptDistance: collision points out of the terrain at every knot,
///    contacts and collision points also inside every step (no tunnelling)
///  - FrictionCone + MaximumDissipation (59.2.4), either the cone (exact in
///    the plane) or the Stewart–Trinkle polyhedral LCP form.
///  - boundary conditions, joint and input limits.
/// Costs: effort, goal tracking, launch effort, force-rate smoothing (anti-chattering, 59 troubleshooting).

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "footfall/cito/models/contact_model.h"
#include "footfall/cito/mpcc/mpcc.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/terrain/terrain.h"

namespace footfall::cito {

enum class FrictionModel { kCone, kPyramid };

/// @brief How the dynamics are discretized (docs/design.md, "Integrators").
enum class Integrator {
  kSemiImplicitEuler,   ///< Stewart–Trinkle time stepping (59.2.2): TimeSteppingDynamics + SemiImplicitEuler
  kVariationalMidpoint  ///< midpoint variational integrator (59.5): DiscreteEulerLagrange start + end
};
const char* ToString(Integrator integrator);
struct CitoSpec;
/// Steps at the end over which the final velocity goal holds: 1, or ceil(final_hold / dt), at
/// least 2 when a contact must end standing (an equilibrium the contact carries), at most steps.
int FinalHoldSteps(const CitoSpec& spec);

/// @brief Cost weights; each term is documented with its formula.
struct CostWeights {
  Eigen::VectorXd effort;     ///< w_a: sum_k h_s sum_a w_a u_{k,a}^2 (nu entries; empty = none)
  double goal = 0.0;          ///< w_goal sum_i (q_{N,i} - q_goal,i)^2 over given q_goal entries
  Eigen::VectorXd q_goal;     ///< nq, NaN = not tracked
  double force_rate = 0.0;    ///< w sum_k (lambda_{k+1} - lambda_k)^2 (normal and tangential)
  double launch = 0.0;        ///< w |v_0|^2 (only useful when v_0 is free, e.g. a thrown ball)
  /// w sum h_s m^2 (friction multipliers: sliding speed gamma / zeta, beta): they are free
  /// while a contact is open, and a flat direction slows the interior point method.
  double friction_multiplier = 1e-3;
};

/// @brief Everything that defines one CITO instance besides the model.
/// The shape of a cold start (CitoTranscription::InitialGuess).
enum class InitialGuessShape {
  kStraightLine,  ///< every coordinate linear from start to goal, the base lifted off the terrain
  kFlight,        ///< stand, one ballistic flight of flight_time, stand (a floating base with actuators)
  /// TOWR's heuristic for a given gait (contact_schedule; 59.9): the base on its straight line
  /// (rising ballistically where every contact swings), each contact still at a foothold through
  /// each stance phase and on an arc between footholds in swing, the joints by inverse kinematics.
  kFootholds,
};

struct CitoSpec {
  std::string model;
  Terrain terrain;
  int steps = 20;       ///< N (knots 0..N)
  double dt = 0.05;     ///< h_s, the time step
  double mu = 0.7;      ///< friction coefficient
  FrictionModel friction = FrictionModel::kCone;
  Integrator integrator = Integrator::kSemiImplicitEuler;
  /// Variational integrator only: inputs linear between knots (u_{N-1} held over the last step)
  /// instead of held over each step.
  bool linear_inputs = false;
  /// No slip (TOWR's stance): a contact that carries an impulse does not slide, v_t = 0.
  /// With false (free) it slides when the cone is saturated (maximum dissipation, 59.2.4).
  bool no_slip = false;
  /// Largest normal speed (m/s) at which a contact may arrive: an impulse lambda_k > 0 needs
  /// phi(q_k) <= h * this (the gap closed within the step). Infinite: no limit.
  double max_touchdown_speed = std::numeric_limits<double>::infinity();
  /// m: a contact moving along the terrain stays this far above it (SwingClearance); 0: off.
  double swing_clearance = 0.0;
  Eigen::VectorXd q_initial, v_initial;  ///< nq each; NaN = free
  Eigen::VectorXd v_initial_bound;       ///< |v_0,i| <= bound where v_0,i is free (nq; default 10)
  Eigen::VectorXd q_final, v_final;      ///< nq each; NaN = free
  double final_tolerance = 0.0;          ///< |q_N - q_final| <= tol (0: equality)
  /// Per contact: [x_min, x_max] that contact must lie in at the last knot (NaN pair = free).
  std::vector<std::pair<double, double>> final_contact_x;
  /// Per contact: true = on the terrain at the last knot, phi(q_N) = 0 (empty = free). "At rest"
  /// is in contact: without it a plan met final.v = 0 at the apex of a last small jump
  /// (hopper_block_towr relax ended 17 cm above the block).
  std::vector<bool> final_standing;
  /// Seconds the plan ends still: final.v holds over the last ceil(hold / dt) steps
  /// (FinalEquilibrium), at least two with final_standing (FinalHoldSteps). A plan that reaches
  /// its final pose at the last knot by a small hop (hopper_block_towr relax: hip -0.21 -> 0 in
  /// a 0.06 s flight landing on knot 98 of 100) meets every goal and is not at rest.
  double final_hold = 0.0;
  CostWeights weights;
  /// Configurations inside each step (linear in q) where contacts and collision points must
  /// stay out of the terrain (SweptDistance); 0 checks the knots only. Off by default for
  /// now: one midpoint took the 1 m hop from 0.38 to 2.8 s and still left the platform plan
  /// 8 cm deep between samples (BENCHMARKS.md, "Tunnelling").
  int swept_samples = 0;
  /// Variational integrator only: points s = j / (n + 1), j = 1..n, of each step where every
  /// contact stays out of the terrain along PostImpulsePath (the constant-acceleration motion
  /// from q_k at the post-impulse velocity w_k to q_{k+1}); 0 turns the rows and the w_k
  /// variables off. A lift-off foot on the ground with no impulse and moving down dipped into
  /// the ground between the knots, and MuJoCo stopped it: one-step defects of 1.1-1.3 cm.
  int post_impulse_samples = 3;
  /// The cold start. A straight line slides a stance foot along the ground all the way (with
  /// slip: none, against the rows), and the first relaxed NLP of hopper_hop_towr spent 1000 of
  /// its 1573 iterations reaching feasibility; a flight of 0.4 s took it to 442 (BENCHMARKS.md).
  InitialGuessShape initial_guess = InitialGuessShape::kStraightLine;
  double guess_flight_time = 0.4;  ///< s, kFlight only: the ballistic phase, centred in the horizon
  /// The phase-based variant in TOWR's manner (59.9): contact_schedule[c][k] says whether
  /// contact c is in stance over step k (it may carry an impulse: the contact conditions hold
  /// as equalities, the gap closed and, with no_slip, the foot still) or in swing (no impulse,
  /// the gap free). The schedule replaces the complementarity pairs it decides, so with no_slip
  /// none are left and one smooth NLP is solved. Empty: contact-implicit, the optimizer finds
  /// the modes. Per contact N entries (ScheduleFromPhases, ScheduleFromPlan).
  std::vector<std::vector<bool>> contact_schedule;
};

/// The schedule of phase durations: per contact, durations in s alternating stance, swing,
/// stance, ... from t = 0 (a leading 0 starts in swing). Step k is in stance when its midpoint
/// (k + 1/2) dt falls in a stance phase. Throws std::invalid_argument naming the contact when a
/// duration is negative or not finite, or the durations do not add up to steps * dt (within dt / 2).
std::vector<std::vector<bool>> ScheduleFromPhases(const std::vector<std::vector<double>>& phases, int steps,
                                                   double dt);
/// The contact timeline of a plan (a discovered gait): stance where lambda_n > threshold. The
/// seed of a phase-based refinement (59.9: a discovered gait seeds TOWR's formulation).
std::vector<std::vector<bool>> ScheduleFromPlan(const Plan& plan, double threshold);
/// The impulse above which a plan's contact counts as in stance: 1e-3 of the weight's impulse
/// over a step, m g dt / 1000 (the referee's planned-contact threshold).
double DiscoveredContactImpulse(const ContactModel& model, const CitoSpec& spec);
/// Phase durations of a schedule (the inverse of ScheduleFromPhases), for files and reports.
std::vector<std::vector<double>> PhasesOfSchedule(const std::vector<std::vector<bool>>& schedule, double dt);

/// @brief Builds the Mpcc of a CitoSpec and maps between its vector and a Plan.
class CitoTranscription {
 public:
  CitoTranscription(std::shared_ptr<const ContactModel> model, CitoSpec spec);

  const Mpcc& mpcc() const { return mpcc_; }
  const ContactModel& model() const { return *model_; }
  const CitoSpec& spec() const { return spec_; }

  /// Interpolated guess: q linear from initial to final, the base raised where a contact would
  /// be inside the terrain, v by differences,
  /// weight-supporting normal impulses (gravity-compensation prior, 59 troubleshooting).
  Eigen::VectorXd InitialGuess() const;
  /// Guess from a plan of the same model and N (a warm start); throws std::invalid_argument otherwise.
  Eigen::VectorXd GuessFromPlan(const Plan& plan) const;
  /// A multistart guess (59 troubleshooting: "try several random initial guesses"):
  /// q at knots 1..N-1 moved by up to `amplitude` (m or rad), v re-derived by differences.
  Eigen::VectorXd PerturbGuess(const Eigen::VectorXd& x, unsigned seed, double amplitude = 0.05) const;
  /// Raises the base (q[1] of a planar floating base, where its bound is free) at every knot
  /// where a contact is inside the terrain, until all clear it by `clearance` (m).
  void LiftAboveTerrain(Eigen::VectorXd& x, double clearance) const;
  /// InitialGuessShape::kFlight on the knots' q: the start's pose until the flight, the goal's
  /// after it, and in between the chord plus the ballistic rise g t (T - t) / 2 of the base.
  void ShapeAsFlight(Eigen::VectorXd& x) const;
  /// InitialGuessShape::kFootholds on the knots' q (needs contact_schedule; else nothing).
  void ShapeAsFootholds(Eigen::VectorXd& x) const;
  /// Trajectory of a solution vector (status, costs and checks are filled by the caller).
  Plan ExtractPlan(const Eigen::VectorXd& x) const;

  // Offsets of knot k's blocks in the decision vector.
  int q_index(int k) const { return q_ + k * nq_; }
  int v_index(int k) const { return v_ + k * nq_; }
  int u_index(int k) const { return u_ + k * nu_; }
  int lambda_n_index(int k) const { return ln_ + k * nc_; }
  int lambda_t_index(int k) const { return lt_ + k * nc_; }
  /// The post-impulse velocity w_k (PostImpulseVelocity), k < N; -1 where it is not a variable.
  int w_index(int k) const { return w_ < 0 ? -1 : w_ + k * nq_; }

 private:
  void AddVariables();
  void AddDynamics();
  void AddContacts();
  void AddSweptNonPenetration();
  void AddJointRangeBetweenKnots();
  void AddPostImpulsePath();
  void FillPostImpulseVelocity(Eigen::VectorXd& x) const;
  void AddBoundaryConditions();
  void AddCosts();

  std::shared_ptr<const ContactModel> model_;
  CitoSpec spec_;
  Mpcc mpcc_;
  int nq_, nu_, nc_, N_;
  int q_ = 0, v_ = 0, u_ = 0, ln_ = 0, lt_ = 0, friction_ = 0, w_ = -1;  // variable-set offsets
};

}  // namespace footfall::cito
