#pragma once
/// @file plan.h
/// @brief A solved contact plan: the trajectory and the numbers that judge it.
///
/// Impulses, not forces: lambda_k acts over the step k -> k+1 (59.2.2);
/// divide by dt for the average contact force.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace footfall::cito {

/// @brief State, input and contact impulses at knot k.
struct Knot {
  double t = 0.0;
  Eigen::VectorXd q, v;        ///< nq each
  Eigen::VectorXd u;           ///< nu; zero at the last knot
  Eigen::VectorXd lambda_n;    ///< normal impulse per contact over step k -> k+1 (zero at the last knot)
  Eigen::VectorXd lambda_t;    ///< tangential impulse per contact
  Eigen::VectorXd phi;         ///< gap per contact at q_k (exact distance to the terrain, terrain.h)
  /// Where the impulse lambda_k acts, per contact, in the world frame: (x, z) for the planar
  /// models, (x, y, z) for the quadruped. At the end of the step, q_{k+1}, where its phi and
  /// complementarity are evaluated (59.4.1): the robot's point that touches, the unit normal of
  /// the terrain feature closest to it, and the impulse n lambda_n + t lambda_t (N s). Empty at
  /// the last knot, as lambda is.
  std::vector<Eigen::VectorXd> contact_point, contact_normal, contact_impulse;
};

/// @brief Physical validity recomputed from the trajectory alone (see validation.h).
struct PlanCheck {
  double dynamics_residual = 0.0;          ///< max |time-stepping residual| (N s and m)
  /// Natural residual (59.3.5) of the contact conditions, the validity test: max over steps and
  /// contacts of |min(phi(q_{k+1}), lambda_n)| and |min(|v_t|, mu lambda_n - |lambda_t|)|.
  double complementarity_residual = 0.0;
  double complementarity_violation = 0.0;  ///< max |phi lambda_n|, max-dissipation products (information only)
  double penetration = 0.0;                ///< max(0, -phi)
  double friction_violation = 0.0;         ///< max(0, |lambda_t| - mu lambda_n, lambda_t v_t)
  double negative_normal_impulse = 0.0;    ///< max(0, -lambda_n)
  /// Deepest point of the swept motion inside the terrain (m): contacts and the model's
  /// collision segments, at 10 configurations per step (linear in q) and 17 points per
  /// segment, against the exact terrain. Reported; not yet part of `valid`.
  double swept_penetration = 0.0;
  /// The quadruped's (0 for the planar models, whose joint limits are in TaskCheck and whose slip
  /// is in the complementarity residual): a foot's largest excess over its kinematic box (m), and
  /// the largest tangential displacement over a step of a foot that pushes (m).
  double kinematic_violation = 0.0;
  double stance_slip = 0.0;
  bool valid = false;                      ///< every number within the tolerances below
  bool operator==(const PlanCheck&) const = default;
};

/// Tolerances a plan must meet to be valid.
struct PlanTolerances {
  double dynamics = 1e-6;
  double complementarity = 1e-6;
  double penetration = 1e-6;
  double friction = 1e-6;
  /// For swept_penetration (no tunnelling between knots, docs/design.md): between knots the
  /// motion is an interpolation, not a constraint at every instant; a millimetre is about what
  /// a stiff simulated contact penetrates.
  double swept = 1e-3;
};

/// One continuation stage of the solve.
struct PlanStage {
  double parameter = 0.0;
  std::string status;
  int iterations = 0;
  double objective = 0.0;
  double complementarity = 0.0;
  double solve_time_s = 0.0;
};

/// @brief Energy balance of one flight phase (steps with no contact impulse): in physics the
/// change of T + V equals the work of the inputs; `error` is what the discretization adds.
struct FlightEnergy {
  double t_start = 0.0, t_end = 0.0;  ///< s, knots where the phase starts and ends
  double error = 0.0;                 ///< J: E(t_end) - E(t_start) - sum_k u_k^T B^T (q_{k+1} - q_k)
  bool operator==(const FlightEnergy&) const = default;
};

/// @brief Everything `footfall-solve` writes to plan.json.
struct Plan {
  std::string model;
  std::string status;  ///< solved | acceptable | infeasible | max_iter | diverged | error
  std::string message;
  std::string strategy;
  std::string solver;
  /// The phase-based variant's given schedule (59.9), per contact phase durations in s
  /// alternating stance, swing, ... from t = 0 (PhasesOfSchedule); empty: contact-implicit,
  /// the contact modes were discovered.
  std::vector<std::vector<double>> contact_phases;
  double cost = 0.0;
  double dt = 0.0;
  /// semi_implicit_euler | variational_midpoint (CitoSpec::integrator); inputs are held
  /// constant over each step with both; the quadruped's is newton_euler_trapezoidal (pose by
  /// the trapezoidal rule, orientation by the exponential map, quadruped_problem.h).
  std::string integrator = "semi_implicit_euler";
  /// zero_order_hold (u_k over [t_k, t_{k+1})) | linear (between u_k and u_{k+1}; the last held).
  std::string input_interpolation = "zero_order_hold";
  int iterations = 0;
  double solve_time_s = 0.0;
  /// Natural residual max_i |min(G_i, H_i)| of the MPCC's pairs as the solver saw them (on the
  /// lifted functions), the solver's success measure; for comparison with `check`.
  double solver_complementarity = 0.0;
  double solver_complementarity_product = 0.0;  ///< max_i |G_i H_i| there (information only)
  /// The endgame (complementarity.h MpccEndgame): "accepted: ..." | "not accepted: ..." | "off".
  std::string endgame;
  double endgame_time_s = 0.0;  ///< its NLP solve time (s), included in solve_time_s
  PlanCheck check;                      ///< recomputed independently
  std::vector<PlanStage> stages;
  std::string stationarity;             ///< S | M | C | W | undecided | "" (not analysed)
  int biactive_pairs = -1;
  /// How the type was decided: "multiplier set" | "solver multipliers" | "" (not analysed);
  /// with "multiplier set", multipliers_unique says whether MPEC-LICQ's uniqueness held.
  std::string stationarity_method;
  bool multipliers_unique = false;
  std::vector<Knot> trajectory;
  std::vector<FlightEnergy> flight_energy;  ///< per flight phase (validation.h FlightEnergyBalance)
};

/// JSON text of a plan (full double precision).
std::string PlanToJson(const Plan& plan, int indent = 1);
/// Parses a plan; throws std::runtime_error naming the missing or bad field.
Plan PlanFromJson(const std::string& text);
/// Writes atomically (temporary file + rename); throws std::runtime_error naming the file.
void WritePlanFile(const Plan& plan, const std::string& path);
Plan ReadPlanFile(const std::string& path);

}  // namespace footfall::cito
