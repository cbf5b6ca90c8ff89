// footfall_quadruped_bench: the single-rigid-body quadruped on TOWR's flat task (1 m in 2.4 s) and
// random variations of it, cold, contact-implicit: time, iterations, the independent check and the
// MuJoCo referee per run, medians and success shares at the end (BENCHMARKS.md, "Quadruped").
// --gait trot gives the trot of examples/quadruped_trot_phases.yaml (the phase-based variant,
// 59.9, TOWR's input); --warm starts every run from the nominal task's plan (a neighbour's).
// --task box: onto the box of examples/quadruped_box_phases.yaml (3 cm foothold margin; --size,
// its height, default 0.08 m); --task gap: across the gap between the two stones of
// examples/quadruped_gap_phases.yaml (no ground; --size, its width, default 0.15 m).
//   footfall_quadruped_bench [--strategy relax|fb|alm] [--variations 20] [--seed 1] [--gait trot] [--warm]
//                            [--task flat|box|gap] [--size S]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "footfall/cito/plan/quadruped_plan.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/quadruped_problem.h"
#include "footfall/referee/quadruped_referee.h"

using namespace footfall;

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"footfall_quadruped_bench: the quadruped's flat walk and its variations"};
  std::string strategy = "relax";
  int variations = 20;
  unsigned seed = 1;
  app.add_option("--strategy", strategy, "relax | fb | alm")->check(CLI::IsMember({"relax", "fb", "alm"}));
  app.add_option("--variations", variations, "random variations after the nominal task")->check(CLI::Range(0, 1000));
  app.add_option("--seed", seed, "of the variations");
  std::string gait = "discover";
  bool warm = false;
  app.add_option("--gait", gait, "discover (contact-implicit) | trot (given, phase-based)")
      ->check(CLI::IsMember({"discover", "trot"}));
  app.add_flag("--warm", warm, "start each variation from the nominal task's plan");
  std::string task = "flat";
  app.add_option("--task", task, "flat | box (examples/quadruped_box_phases.yaml) | gap (quadruped_gap_phases.yaml)")
      ->check(CLI::IsMember({"flat", "box", "gap"}));
  double size = 0.0;
  app.add_option("--size", size, "m: the box's height (default 0.08) or the gap's width (default 0.15)")
      ->check(CLI::Range(0.01, 0.5));
  CLI11_PARSE(app, argc, argv);
  const cito::ComplementarityMethod method = strategy == "fb"    ? cito::ComplementarityMethod::kFischerBurmeister
                                             : strategy == "alm" ? cito::ComplementarityMethod::kAugmentedLagrangian
                                                                 : cito::ComplementarityMethod::kRelaxation;
  // Variations: the goal 0.8-1.2 m ahead, up to 0.1 m aside, turned up to 0.2 rad.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ahead(0.8, 1.2), aside(-0.1, 0.1), yaw(-0.2, 0.2);
  // The trot of examples/quadruped_trot_phases.yaml: the diagonal pairs in turn.
  const std::vector<double> early{0.4, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.6}, late{0.6, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.4};
  std::vector<double> times, iterations;
  int valid = 0, pass = 0;
  cito::Plan nominal;
  for (int run = 0; run <= variations; ++run) {
    auto spec = std::make_shared<cito::QuadrupedSpec>();
    if (task == "box") {
      const double height = size > 0 ? size : 0.08;
      spec->terrain = cito::Terrain3d({cito::TerrainBox3d{0.6, 3.0, -1.0, 1.0, height}}, 0.02);
      spec->foothold_margin = 0.03;
      spec->base_final.z() = 0.45 + height;
    } else if (task == "gap") {
      const double width = size > 0 ? size : 0.15;
      spec->terrain = cito::Terrain3d(
          {cito::TerrainBox3d{-1.0, 0.45, -1.0, 1.0, 0.0}, cito::TerrainBox3d{0.45 + width, 3.0, -1.0, 1.0, 0.0}}, 0.02, false);
      spec->foothold_margin = 0.03;
    }
    if (run > 0) {
      spec->base_final = Eigen::Vector3d(ahead(rng), aside(rng), spec->base_final.z());
      spec->theta_final = Eigen::Vector3d(0.0, 0.0, yaw(rng));
    }
    if (gait == "trot") spec->contact_schedule = cito::ScheduleFromPhases({early, late, late, early}, spec->steps, spec->dt);
    cito::ProblemDefinition problem;
    problem.quadruped = spec;
    problem.spec.model = "quadruped";
    problem.spec.steps = spec->steps;
    problem.spec.dt = spec->dt;
    problem.settings.strategy = method;
    cito::CitoSolveOptions options;
    if (warm && run > 0) options.warm_start = &nominal;
    const auto start = std::chrono::steady_clock::now();
    const cito::Plan plan = cito::SolveCito(problem, options);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (run == 0) nominal = plan;
    bool passed = false;
    std::string verdict = "not refereed";
    if (plan.check.valid) {
      const referee::QuadrupedRefereeReport report = referee::RunQuadrupedReferee(*spec, cito::QuadrupedKnotsOf(plan));
      passed = report.pass;
      char text[80];
      std::snprintf(text, sizeof text, "%s (base error %.3f m)", report.pass ? "pass" : "FAIL", report.max_base_error);
      verdict = text;
      for (const std::string& reason : report.reasons) verdict += "; " + reason;
    }
    valid += plan.check.valid;
    pass += passed;
    times.push_back(wall);
    iterations.push_back(plan.iterations);
    std::printf("run %2d goal (%.3f, %.3f) yaw %+.3f: %s, %s, %d iterations, %.2f s; referee %s\n", run,
                spec->base_final.x(), spec->base_final.y(), spec->theta_final.z(), plan.status.c_str(),
                plan.check.valid ? "valid" : "not valid", plan.iterations, wall, verdict.c_str());
    std::fflush(stdout);
  }
  const int runs = variations + 1;
  std::printf("%s, %s, %s%s: %d runs, median %.2f s, median %.0f iterations, valid %d/%d, referee pass %d/%d\n",
              task.c_str(), strategy.c_str(), gait.c_str(), warm ? ", warm" : "", runs, Median(times), Median(iterations), valid, runs, pass, runs);
  return 0;
}
