// footfall-verify: replays a plan in MuJoCo and judges it (docs/referee.md).
// Exit codes: 0 pass, 1 fail, 2 bad input (one error line naming the file or field).
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "footfall/referee/referee.h"

using namespace footfall;

int main(int argc, char** argv) {
  CLI::App app{"footfall-verify: an independent referee of a plan on MuJoCo"};
  std::string problem_path, plan_path, json_path;
  referee::RefereeOptions o;
  bool no_feedback = false;
  app.add_option("--problem", problem_path, "problem file (YAML) the plan was solved for")->required();
  app.add_option("--plan", plan_path, "plan file (JSON) from footfall-solve")->required();
  app.add_option("--json", json_path, "also write the full report (JSON) to this file");
  app.add_option("--max-defect", o.max_position_defect, "m, bound on the one-step position defect")->capture_default_str();
  app.add_option("--max-base-error", o.max_base_error, "m, bound on the tracking base error")->capture_default_str();
  app.add_option("--position-tolerance", o.position_tolerance, "m, goal tolerance of lengths")->capture_default_str();
  app.add_option("--angle-tolerance", o.angle_tolerance, "rad, goal tolerance of angles")->capture_default_str();
  app.add_option("--velocity-tolerance", o.velocity_tolerance, "m/s, rad/s, goal tolerance of velocities")->capture_default_str();
  app.add_option("--foothold-tolerance", o.foothold_tolerance, "m, slack on final.contact_x")->capture_default_str();
  app.add_option("--contact-impulse", o.contact_impulse, "planned contact: lambda_n > this * m g dt")->capture_default_str();
  app.add_option("--contact-distance", o.contact_distance, "m, simulated contact: MuJoCo distance <= this")->capture_default_str();
  app.add_option("--max-timestep", o.max_timestep, "s, largest MuJoCo step")->capture_default_str();
  app.add_flag("--no-feedback", no_feedback, "track with the feed-forward inputs only");
  app.add_option("--controller", o.controller, "feedback: pd | lqr | pd+lqr | auto (PD; where it fails tracking, also LQR and PD+LQR, the best counts)")
      ->transform(CLI::CheckedTransformer(referee::TrackingControllerNames(), CLI::ignore_case))
      ->capture_default_str();
  // The LQR's Bryson scales: the error (or input share of the actuator range) that costs as much
  // as any other; smaller = tighter.
  auto* lqr = app.add_option_group("LQR weights", "Bryson scales of the time-varying LQR (docs/referee.md)");
  lqr->add_option("--lqr-length", o.lqr_length, "m")->capture_default_str()->check(CLI::PositiveNumber);
  lqr->add_option("--lqr-angle", o.lqr_angle, "rad")->capture_default_str()->check(CLI::PositiveNumber);
  lqr->add_option("--lqr-velocity", o.lqr_velocity, "m/s")->capture_default_str()->check(CLI::PositiveNumber);
  lqr->add_option("--lqr-angular-velocity", o.lqr_angular_velocity, "rad/s")->capture_default_str()->check(CLI::PositiveNumber);
  lqr->add_option("--lqr-input-share", o.lqr_input_share, "share of each actuator's range")->capture_default_str()->check(CLI::PositiveNumber);
  lqr->add_option("--lqr-terminal", o.lqr_terminal, "terminal weight, times the running one")->capture_default_str()->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  o.feedback = !no_feedback;
  if (!(o.max_timestep > 0 && o.max_timestep <= 0.001)) {
    std::cerr << "footfall-verify: error: --max-timestep: must be in (0, 0.001] s\n";
    return 2;
  }

  cito::ProblemDefinition problem;
  referee::RefereePlan plan;
  try {
    problem = cito::LoadProblemFile(problem_path);
  } catch (const cito::ProblemError& e) {
    std::cerr << "footfall-verify: error: " << (e.field() == problem_path ? "" : problem_path + ": ") << e.what() << "\n";
    return 2;
  }
  try {
    plan = referee::ReadRefereePlan(plan_path);
    referee::CheckPlanFitsProblem(plan, problem);
  } catch (const referee::RefereeInputError& e) {
    std::cerr << "footfall-verify: error: " << e.what() << "\n";
    return 2;
  }
  referee::RefereeReport report;
  try {
    report = referee::RunReferee(problem, plan, o);
  } catch (const std::exception& e) {  // a model MuJoCo cannot take
    std::cerr << "footfall-verify: error: " << problem_path << ": " << e.what() << "\n";
    return 2;
  }
  std::cout << plan_path << ": " << referee::ReportSummary(report);
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << referee::ReportToJson(report, o);
    if (!out) {
      std::cerr << "footfall-verify: error: cannot write '" << json_path << "'\n";
      return 2;
    }
  }
  return report.pass ? 0 : 1;
}
