#pragma once
/// @file referee.h
/// @brief An independent referee: does a plan survive MuJoCo?
///
/// Three judgements of one plan (docs/referee.md):
///  - one-step defect: from every knot (q_k, v_k), MuJoCo integrates one plan step dt with the
///    plan's inputs; the gap to q_{k+1}, in length (m) and angle (rad) separately;
///  - tracking: from (q_0, v_0) over the whole horizon, the plan's feed-forward inputs plus PD
///    feedback on the actuated joints towards the planned trajectory (cubic Hermite through
///    the knots), clamped to the limits; errors are measured at the knots;
///  - task: the problem's goal, footholds and standing at the end; the planned vs simulated
///    contact timeline; the deepest penetration.
/// The verdict is pass only if the task succeeds, the base stays within max_base_error of the
/// plan and every one-step defect is within max_position_defect.

#include <Eigen/Core>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/referee/mjcf.h"

namespace footfall::referee {

/// How inputs act between knots: held (today's semi-implicit Euler) or linear (a plan with
/// "input_interpolation": "linear", e.g. from a variational integrator).
enum class InputInterpolation { kZeroOrderHold, kLinear };
const char* ToString(InputInterpolation interpolation);

/// @brief Bad input for the referee: `what()` is one line naming the file or field.
class RefereeInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// @brief A plan as the referee reads it.
struct RefereePlan {
  cito::Plan plan;
  InputInterpolation interpolation = InputInterpolation::kZeroOrderHold;
  std::string source = "plan";  ///< file name, for messages
};

/// Parses plan JSON (cito::PlanFromJson plus the optional "input_interpolation" string).
/// Throws RefereeInputError "<source>: <field>: <message>".
RefereePlan RefereePlanFromJson(const std::string& text, const std::string& source = "plan");
/// Reads a plan file; a missing, unreadable or corrupt file is a RefereeInputError naming it.
RefereePlan ReadRefereePlan(const std::string& path);
/// Throws RefereeInputError naming the plan and the field when the plan does not fit the
/// problem: model, number of knots, dt, per-knot sizes, finite numbers.
void CheckPlanFitsProblem(const RefereePlan& plan, const cito::ProblemDefinition& problem);

/// The feedback while tracking: none, PD on the actuated joints, a time-varying LQR on MuJoCo's
/// one-step map along the plan, the LQR on top of PD (gains from the map with PD inside), or
/// auto: PD, and where PD does not keep the base within max_base_error the LQR and PD + LQR
/// (the best run counts).
enum class TrackingController { kFeedForward, kPd, kLqr, kPdLqr, kAuto };
const char* ToString(TrackingController controller);
/// The command-line names: pd, lqr, pd+lqr, auto (CLI11's CheckedTransformer takes it as is).
const std::map<std::string, TrackingController>& TrackingControllerNames();

/// @brief Tolerances, gains and MuJoCo settings of the referee (defaults: docs/referee.md).
struct RefereeOptions {
  double max_timestep = 0.00025;       ///< s; MuJoCo's step is dt / ceil(dt / max_timestep)
  double max_position_defect = 0.01;   ///< m, verdict bound on the one-step defect
  double max_base_error = 0.05;        ///< m, verdict bound on |(x, z)_sim - (x, z)_plan| while tracking
  double position_tolerance = 0.05;    ///< m, goal tolerance of lengths (at least final.tolerance)
  double angle_tolerance = 0.1;        ///< rad, goal tolerance of angles (at least final.tolerance)
  double velocity_tolerance = 0.2;     ///< m/s and rad/s, goal tolerance of final velocities
  double foothold_tolerance = 0.01;    ///< m, slack on final.contact_x
  double contact_impulse = 1e-3;       ///< planned contact: lambda_n > this * total mass * g * dt
  double contact_distance = 0.001;     ///< m, simulated contact: MuJoCo distance <= this (<= detection_distance)
  bool feedback = true;                ///< PD on the actuated joints (false: feed-forward only)
  double kp_angle = 100.0, kd_angle = 10.0;    ///< N m/rad, N m s/rad for hinge actuators
  double kp_length = 3000.0, kd_length = 80.0;  ///< N/m, N s/m for slide actuators
  TrackingController controller = TrackingController::kAuto;  ///< with feedback
  /// LQR weights (Bryson): acceptable errors of lengths (m), angles (rad), their rates, and the
  /// share of each actuator's range for its correction; the terminal cost is lqr_terminal Q.
  double lqr_length = 0.01, lqr_angle = 0.05, lqr_velocity = 0.2, lqr_angular_velocity = 0.5;
  double lqr_input_share = 0.2, lqr_terminal = 10.0;
  MjcfOptions mjcf;
};

/// One check of the task: a goal coordinate, a velocity, a foothold or standing.
struct TaskCheck {
  std::string what;         ///< e.g. "q_final.x", "v_final.z", "contact_x[0]", "standing[0]"
  double value = 0.0;       ///< simulated
  double target = 0.0;      ///< planned goal (for a range: its centre)
  double tolerance = 0.0;   ///< allowed |value - target| (a range: its half width + slack)
  bool ok = false;
};

/// @brief Everything the referee found.
struct RefereeReport {
  std::string model;
  int steps = 0;
  double dt = 0.0;
  double timestep = 0.0;   ///< MuJoCo's step [s]
  int substeps = 0;        ///< MuJoCo steps per plan step
  InputInterpolation interpolation = InputInterpolation::kZeroOrderHold;
  std::string controller;  ///< the tracking run that counts: "pd" | "lqr" | "pd+lqr" | "feed-forward"

  // (a) one-step defects, per step k -> k+1 (size steps)
  std::vector<double> defect_position, defect_angle;  ///< m, rad (0 if the model has no such coordinate)
  double max_defect_position = 0.0, max_defect_angle = 0.0;
  int worst_defect_knot = -1;                         ///< k of max_defect_position
  bool inputs_clamped = false;                        ///< some planned input was beyond its limit

  // (b) tracking
  double max_base_error = 0.0;          ///< m, max over the knots t_k of |(x, z)_sim - (x, z)_plan|
  double time_of_max_base_error = 0.0;  ///< s
  double final_base_error = 0.0;        ///< m at t_N
  double max_angle_error = 0.0;         ///< rad, max over every angle coordinate and knot
  std::vector<Eigen::VectorXd> q_tracked;  ///< simulated q at every knot t_0..t_N of the run that counts
  Eigen::VectorXd q_end, v_end;         ///< simulated state at t_N
  bool saturated = false;               ///< some input hit its limit
  double pd_max_base_error = -1.0;      ///< m, PD's when auto fell back to the LQR (else -1)

  // (c) task
  std::vector<TaskCheck> task;
  bool task_success = false;
  /// Per step k (size steps) and contact c: planned (lambda_n_k > threshold) and simulated
  /// (MuJoCo has a contact of that sphere at some state in (t_k, t_{k+1}]).
  std::vector<std::vector<bool>> planned_contact, simulated_contact;
  int contact_mismatches = 0;
  double max_penetration = 0.0;         ///< m, deepest MuJoCo contact while tracking (>= 0)

  bool pass = false;
  std::vector<std::string> reasons;     ///< why not (empty when pass)
};

/// Runs the three judgements. The plan must fit the problem (CheckPlanFitsProblem).
RefereeReport RunReferee(const cito::ProblemDefinition& problem, const RefereePlan& plan,
                         const RefereeOptions& options = {});

/// The referee on a plan already parsed (and checked) by its caller, from the text it came in
/// (read a second time only for its "input_interpolation"): CheckPlanFitsProblem, then
/// RunReferee. The gateway, the warm-start service and footfall-library judge a plan this one way.
/// Throws RefereeInputError when the plan does not fit the problem.
RefereeReport JudgePlan(const cito::ProblemDefinition& problem, const cito::Plan& plan, const std::string& plan_json,
                        const RefereeOptions& options = {}, const std::string& source = "plan");

/// JSON text of a report (with the MuJoCo settings used).
std::string ReportToJson(const RefereeReport& report, const RefereeOptions& options);
/// A few lines for people: verdict, defects, tracking, task, contacts.
std::string ReportSummary(const RefereeReport& report);

}  // namespace footfall::referee
