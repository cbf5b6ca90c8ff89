// footfall-library: builds a trajectory library from a problem family (parallel solves),
// prints its statistics, and queries it for the warm-start candidates of a problem.
// Exit codes: 0 ok, 1 some solves failed / no candidate, 2 bad input, 130 interrupted.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.h"

using namespace footfall::library_tool;

int main(int argc, char** argv) {
  CLI::App app{"footfall-library: trajectory libraries of warm starts (59.8.2)"};
  app.require_subcommand(1);
  BuildArgs b;
  CLI::App* build = app.add_subcommand("build", "solve every problem of a family and add the valid plans");
  build->add_option("--family", b.family, "family file (YAML, docs/warmstart_family.md)")->required();
  build->add_option("--library", b.library, "library file (created, or loaded and extended)")->required();
  build->add_option("--jobs", b.jobs, "solves running at once (one process each)")->check(CLI::Range(1, 256));
  build->add_option("--strategy", b.strategy, "complementarity strategy: relax | fb | alm (default: the file's)");
  build->add_option("--time-limit", b.time_limit, "NLP time limit per homotopy stage, s (default: the file's)");
  build->add_flag("--quiet", b.quiet, "only the summary");
  std::string requires_referee = "on";
  build->add_option("--requires-referee", requires_referee,
                    "add a valid plan only if it passes the MuJoCo referee, run in the solve's process (docs/referee.md)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  build->add_option("--referee-controller", b.referee.controller,
                    "feedback while tracking: pd | lqr | pd+lqr | auto (as footfall-verify, the gateway and footfall-warmstart)")
      ->transform(CLI::CheckedTransformer(footfall::referee::TrackingControllerNames(), CLI::ignore_case))
      ->capture_default_str();
  StatsArgs s;
  CLI::App* stats = app.add_subcommand("stats", "entries, features, costs and usage of a library");
  stats->add_option("--library", s.library, "library file")->required();
  QueryArgs q;
  CLI::App* query = app.add_subcommand("query", "nearest entries and adapted warm-start candidates for a problem");
  query->add_option("--library", q.library, "library file")->required();
  query->add_option("--problem", q.problem, "problem file (YAML)")->required();
  query->add_option("-k", q.k, "neighbours retrieved")->check(CLI::Range(1, 100));
  query->add_option("--out-dir", q.out_dir, "write each candidate plan (JSON, for footfall-solve --warm-start)");
  bool no_blend = false;
  query->add_flag("--no-blend", no_blend, "do not offer the distance-weighted blend");
  query->add_flag("--record-use", q.record_use, "save the library back with the returned entries marked used");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  q.blend = !no_blend;
  b.requires_referee = requires_referee == "on";
  try {
    if (*build) return RunBuild(b);
    if (*stats) return RunStats(s);
    return RunQuery(q);
  } catch (const std::exception& e) {  // InputError, and I/O failures (e.g. saving the library)
    std::cerr << "footfall-library: error: " << e.what() << "\n";
    return 2;
  }
}
