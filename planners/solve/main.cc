// footfall-solve: one CITO solve from a problem file, written to plan.json
// (and optionally an SVG of the motion; with --verify, then judged by the MuJoCo referee,
// docs/referee.md). Exit codes: 0 valid plan, 1 solve
// failed or the referee rejected it (the plan is still written, with its status), 2 bad input
// (nothing written).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/pictures/quadruped_svg.h"
#include "footfall/cito/pictures/svg.h"
#include "footfall/referee/referee.h"

using namespace footfall::cito;

int main(int argc, char** argv) {
  CLI::App app{"footfall-solve: contact-implicit trajectory optimization of one problem file"};
  std::string problem_path, out_path, svg_path, warm_path, strategy, solver;
  bool progress_flag = false, quiet = false, stationarity = false, verify = false;
  app.add_option("--problem", problem_path, "problem file (YAML), e.g. examples/hopper_block_towr.yaml")->required();
  app.add_option("--out", out_path, "where to write the plan (JSON)")->required();
  app.add_option("--strategy", strategy, "complementarity strategy: relax | fb | alm (default: the file's)");
  app.add_option("--solver", solver, "NLP backend: ipopt | nlopt (default: the file's)");
  app.add_option("--warm-start", warm_path, "initial guess from a plan file of the same model and horizon");
  app.add_option("--svg", svg_path, "also draw the motion and contact schedule to this SVG file");
  app.add_flag("--progress", progress_flag, "print every iteration even when stderr is not a terminal");
  app.add_flag("--quiet", quiet, "no progress output");
  app.add_flag("--stationarity", stationarity, "classify the result as S/M/C-stationary (59.3.5)");
  std::string endgame = "on";
  double time_limit = 0.0;
  app.add_option("--endgame", endgame, "on | off: the TNLP endgame after the homotopy (docs/mpcc.md)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--time-limit", time_limit, "wall-time limit of the whole solve in s (overrides the file's)");
  std::string initial_guess;
  app.add_option("--initial-guess", initial_guess,
                 "cold start: straight_line | flight | footholds (a given gait's, TOWR's heuristic; default: the file's)")
      ->check(CLI::IsMember({"straight_line", "flight", "footholds"}));
  std::string phases_from;
  app.add_option("--phases-from", phases_from,
                 "phase-based refinement (59.9): solve with the contact schedule of this plan (same model and "
                 "horizon; stance where it carries an impulse) instead of discovering one; add --warm-start with "
                 "the same file to start from it");
  app.add_flag("--verify", verify, "then replay the plan in MuJoCo (footfall-verify's defaults); exit 1 if it fails");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  ProblemDefinition problem;
  Plan warm;
  CitoSolveOptions options;
  options.analyze_stationarity = stationarity;
  try {
    problem = LoadProblemFile(problem_path);
    if (!strategy.empty()) {
      try {
        problem.settings.strategy = ParseComplementarityMethod(strategy);
      } catch (const std::invalid_argument& e) {
        throw ProblemError("--strategy", e.what());
      }
    }
    if (!solver.empty()) {
      if (solver != "ipopt" && solver != "nlopt")
        throw ProblemError("--solver", "expected ipopt or nlopt, got '" + solver + "'");
      problem.settings.backend = solver;
    }
    if (problem.quadruped && !initial_guess.empty())
      throw ProblemError("--initial-guess", "the quadruped starts from TOWR's heuristic (docs/quadruped.md) or --warm-start");
    if (!initial_guess.empty()) {
      const InitialGuessShape shape = initial_guess == "flight"      ? InitialGuessShape::kFlight
                                      : initial_guess == "footholds" ? InitialGuessShape::kFootholds
                                                                     : InitialGuessShape::kStraightLine;
      const std::string why = InitialGuessShapeError(*problem.model, shape);
      if (!why.empty()) throw ProblemError("--initial-guess", why);
      problem.spec.initial_guess = shape;
    }
    problem.settings.continuation.endgame = endgame == "on";
    if (time_limit > 0) {
      problem.settings.continuation.time_limit_s = time_limit;
      problem.settings.nlp.max_cpu_seconds = time_limit;
    }
    if (!phases_from.empty()) {
      Plan seed;
      try {
        seed = ReadPlanFile(phases_from);
      } catch (const std::exception& e) {
        throw ProblemError("--phases-from", e.what());
      }
      CheckWarmStart(seed, problem, "--phases-from");
      for (size_t k = 0; k + 1 < seed.trajectory.size(); ++k)
        if (seed.trajectory[k].lambda_n.size() != (problem.quadruped ? 4 : problem.model->num_contacts()))
          throw ProblemError("--phases-from", "knot " + std::to_string(k) +
                                                  " has no lambda_n: the schedule is read from the contact impulses");
      UseScheduleOf(seed, problem);
      // As the parser says of contact.phases: a contact that ends standing (and still) carries the
      // weight over the last step, so its schedule must end in stance.
      for (size_t c = 0; c < problem.spec.final_standing.size() && c < problem.spec.contact_schedule.size(); ++c)
        if (problem.spec.final_standing[c] && !problem.spec.contact_schedule[c].back())
          throw ProblemError("--phases-from", "contact " + std::to_string(c) +
                                                  " carries no impulse over the plan's last step, but final.standing "
                                                  "puts it on the terrain at the end");
    }
    if (problem.spec.initial_guess == InitialGuessShape::kFootholds && problem.spec.contact_schedule.empty())
      throw ProblemError("--initial-guess", "footholds needs a gait: contact.phases or --phases-from");
    if (!warm_path.empty()) {
      try {
        warm = ReadPlanFile(warm_path);
      } catch (const std::exception& e) {
        throw ProblemError("--warm-start", e.what());
      }
      CheckWarmStart(warm, problem, "--warm-start");  // a plan of the wrong size is bad input (exit 2)
      options.warm_start = &warm;
    }
  } catch (const ProblemError& e) {
    std::cerr << "footfall-solve: error: " << (e.field() == problem_path ? "" : problem_path + ": ") << e.what()
              << "\n";
    return 2;
  }

  const bool show = !quiet && (progress_flag || isatty(STDERR_FILENO));
  CitoProgressCallback cb;
  if (show) {
    std::fprintf(stderr, "%5s %5s %10s %6s %14s %10s %10s\n", "stage", "param", "", "iter", "objective",
                 "constr", "min(G,H)");
    cb = [](const CitoProgress& p) {
      std::fprintf(stderr, "%5d %10.1e %6d %6d %14.7e %10.2e %10.2e\n", p.stage, p.parameter, p.iteration,
                   p.total_iterations, p.objective, p.constraint_violation, p.complementarity);
      return true;
    };
  }
  const Plan plan = SolveCito(problem, options, cb);
  try {
    WritePlanFile(plan, out_path);
    SvgOptions svg;
    svg.mu = problem.spec.mu;  // the friction panel's cone limit
    if (!svg_path.empty() && problem.quadruped)
      WriteQuadrupedMotionSvg(plan, *problem.quadruped, svg, svg_path);
    else if (!svg_path.empty())
      WriteMotionSvg(plan, *problem.model, problem.spec.terrain, svg, svg_path);
  } catch (const std::exception& e) {
    std::cerr << "footfall-solve: error: " << e.what() << "\n";
    return 2;
  }
  std::fprintf(stderr,
               "%s: %s (%s) cost %.6g, %d iterations, %.3f s, complementarity residual %.2e, dynamics residual %.2e, "
               "penetration %.2e, friction %.2e%s%s\n",
               problem_path.c_str(), plan.status.c_str(), plan.check.valid ? "valid" : "NOT valid", plan.cost,
               plan.iterations, plan.solve_time_s, plan.check.complementarity_residual, plan.check.dynamics_residual,
               plan.check.penetration, plan.check.friction_violation,
               plan.stationarity.empty()
                   ? ""
                   : (", " + plan.stationarity + "-stationary, " + std::to_string(plan.biactive_pairs) +
                      " biactive pairs")
                         .c_str(),
               plan.message.empty() || plan.status == "solved" ? "" : ("; " + plan.message).c_str());
  bool ok = (plan.status == "solved" || plan.status == "acceptable") && plan.check.valid;
  if (verify) {
    footfall::referee::RefereePlan judged;
    judged.plan = plan;
    judged.source = out_path;
    try {
      footfall::referee::CheckPlanFitsProblem(judged, problem);
      const footfall::referee::RefereeReport report = footfall::referee::RunReferee(problem, judged);
      std::cout << out_path << ": " << footfall::referee::ReportSummary(report);
      ok = ok && report.pass;
    } catch (const std::exception& e) {
      std::cerr << "footfall-solve: --verify: " << e.what() << "\n";
      ok = false;
    }
  }
  return ok ? 0 : 1;
}
