#pragma once
/// @file quadruped_referee.h
/// @brief The MuJoCo referee of single-rigid-body quadruped plans (issue 14 item 4): the plan's
/// model has massless feet placed anywhere in their kinematic boxes; its honest counterpart is a
/// body with four light feet on actuated 3-DoF prismatic legs (slide joints along the base's
/// axes, ranges = the kinematic boxes), the total mass kept (the base carries m - 4 m_foot).
///
/// Geometry as the planar twin's (mjcf.h): each foot is a sphere of radius r (the terrain's edge
/// radius) against the ground plane at z = -r and sharp boxes shrunk by r, so MuJoCo's distance
/// is the plan's phi. Stiff inelastic contact, elliptic cone, friction mu.
///
/// Control at every MuJoCo step (>= 1 kHz), from the plan and the simulated state only:
///  - the planned contact forces F_i / h of the step, plus a base feedback wrench (PD on the base
///    position and orientation towards the plan) shared among the feet the plan has pushing by
///    least squares over the grasp map, normals kept >= 0;
///  - each leg's actuators: minus its foot's contact force (massless-leg transmission), the foot's
///    weight, and PD on the foot's world position towards the plan's (linear between knots).
/// Judgements, as the planar referee's: the one-step defect from every knot with feed-forward and
/// foot PD only; tracking over the horizon (largest base error at the knots); the task (goal pose
/// and rest, every foot on the terrain at the end); planned vs simulated contact timeline;
/// deepest penetration. Pass: task success, base error <= max_base_error, defects <=
/// max_position_defect.

#include <string>
#include <vector>

#include "footfall/cito/transcription/quadruped_problem.h"
#include "footfall/referee/referee.h"

namespace footfall::referee {

struct QuadrupedRefereeOptions {
  double max_timestep = 0.0005;        ///< s; MuJoCo's step is dt / ceil(dt / max_timestep)
  double max_position_defect = 0.01;   ///< m
  double max_base_error = 0.05;        ///< m
  double position_tolerance = 0.05;    ///< m, goal
  double angle_tolerance = 0.1;        ///< rad, goal
  double velocity_tolerance = 0.2;     ///< m/s, goal
  double contact_distance = 0.001;     ///< m, simulated contact
  double contact_impulse = 1e-3;       ///< planned contact: lambda_n > this * m g h
  std::string solref = "0.001 5";
  std::string solimp = "0.95 0.99 0.001 0.5 2";
  double flat_edge_radius = 0.01;      ///< m, foot sphere radius when the terrain has no boxes
  // Gains (per unit mass of the robot for the base, of the foot for the legs).
  double kp_base = 400.0, kd_base = 40.0;        ///< 1/s^2, 1/s: base position, times m
  double kp_rotation = 400.0, kd_rotation = 40.0;  ///< 1/s^2, 1/s: orientation, times the inertia
  double kp_foot = 3000.0, kd_foot = 80.0;       ///< N/m, N s/m per foot
  /// m: each leg's range is its kinematic box plus this, as a robot's workspace holds its
  /// planning box with room to spare: a plan that uses its box to the edge (the optimizer does)
  /// would otherwise put a tracking counterpart on its joint limits at the first centimetre of
  /// error, whose stiff stops kick the base (the 1 m walk: 50 cm off with 0, 5.7 cm with 0.03 m,
  /// 1.6 cm with 0.05 m).
  double leg_range_margin = 0.05;
  /// Weight of the feedback torque over the feedback force (per metre) in sharing the wrench.
  double torque_priority = 10.0;
  /// kPd: the base wrench above; kLqr: a time-varying LQR on MuJoCo's map over one plan step
  /// corrects the pushing feet's forces instead; kPdLqr: the LQR on top of the base wrench;
  /// kFeedForward: neither (the legs' foot PD always runs); kAuto: PD, and where it does not
  /// track or reach the goal at rest, the LQR and PD + LQR, the best run counting.
  TrackingController controller = TrackingController::kAuto;
  /// The LQR's Bryson scales (as the planar referee's): base and slide position (m), angle
  /// (rad), velocities (m/s), angular velocity (rad/s), the force correction per foot as a share
  /// of m g; the terminal cost is lqr_terminal Q.
  double lqr_length = 0.01, lqr_angle = 0.05, lqr_velocity = 0.2, lqr_angular_velocity = 0.5;
  double lqr_force_share = 0.2, lqr_terminal = 10.0;
};

struct QuadrupedRefereeReport {
  TrackingController controller = TrackingController::kPd;  ///< the tracking run that counts
  double pd_max_base_error = -1.0;      ///< m, PD's when auto fell back to the LQR (else -1)
  int substeps = 0;
  double timestep = 0.0;
  std::vector<double> defect_position;  ///< m, per step: base position after one step vs the next knot
  double max_defect_position = 0.0;
  std::vector<double> base_error, angle_error;  ///< tracking, per knot k + 1: m, rad
  double max_base_error = 0.0;          ///< m, tracking, max over knots of |r_sim - r_plan|
  double time_of_max_base_error = 0.0;
  double max_angle_error = 0.0;         ///< rad, |Log(R_plan^T R_sim)| max over knots
  double final_base_error = 0.0;
  double final_speed = 0.0;             ///< m/s at t_N
  double goal_distance = 0.0;           ///< m, simulated base at t_N from the goal (z: the plan's where free)
  double goal_angle = 0.0;              ///< rad, simulated orientation at t_N from the goal's
  bool feet_on_terrain_at_end = false;
  bool task_success = false;
  std::vector<std::vector<bool>> planned_contact, simulated_contact;  ///< [step][foot]
  int contact_mismatches = 0;
  double max_penetration = 0.0;
  bool pass = false;
  std::vector<std::string> reasons;
};

/// The MJCF text of the counterpart of `spec`'s robot and terrain.
std::string BuildQuadrupedMjcf(const cito::QuadrupedSpec& spec, const QuadrupedRefereeOptions& options = {});

/// Judges a plan of `spec` (its trajectory must have spec.steps + 1 knots; throws
/// std::invalid_argument otherwise).
QuadrupedRefereeReport RunQuadrupedReferee(const cito::QuadrupedSpec& spec,
                                           const std::vector<cito::QuadrupedKnot>& plan,
                                           const QuadrupedRefereeOptions& options = {});

/// A few lines for people: verdict, defects, tracking, task, contacts.
std::string QuadrupedReportSummary(const QuadrupedRefereeReport& report);

/// The quadruped's settings from the referee's (RunReferee, footfall-verify, the gateway):
/// timestep, bounds, goal tolerances, the contact thresholds, the controller and the LQR's
/// scales; the PD gains stay the quadruped's.
QuadrupedRefereeOptions QuadrupedOptionsOf(const RefereeOptions& options);
/// The quadruped's report in the referee's form (task checks base_final, rotation_final,
/// speed_final, feet_on_terrain; controller "pd" (base wrench + foot PD), "lqr", "pd+lqr" or
/// "feed-forward", as the planar referee names them).
RefereeReport RefereeReportOf(const QuadrupedRefereeReport& report, const cito::QuadrupedSpec& spec,
                              const QuadrupedRefereeOptions& options);

}  // namespace footfall::referee
