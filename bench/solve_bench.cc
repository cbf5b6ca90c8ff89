// Solve time and iterations per example x strategy x backend (cold starts),
// plus L-BFGS and MUMPS variants of the relaxation solves.
// Run: build/bench/footfall_solve_bench --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true [--benchmark_filter=hopper]
// Each repetition is one full solve (all homotopy stages); counters report the
// iterations, whether the plan passed the independent check, and the final
// recomputed complementarity violation. (A "cost" counter came out as
// garbage in the median aggregate of Google Benchmark 1.7, so cost is not one.)
#include <benchmark/benchmark.h>

#include <string>

#include "footfall/cito/transcription/cito_solver.h"

using namespace footfall::cito;

namespace {

void Solve(benchmark::State& state, const std::string& example, ComplementarityMethod strategy,
           const std::string& backend, bool exact_hessian = true, const std::string& linear_solver = "") {  // "": the default
  ProblemDefinition def = LoadProblemFile(std::string(FOOTFALL_SOURCE_DIR) + "/" + example);  // a path from the repository root
  def.settings.strategy = strategy;
  def.settings.backend = backend;
  def.settings.nlp.exact_hessian = exact_hessian;
  def.settings.nlp.linear_solver = linear_solver;
  Plan plan;
  for (auto _ : state) {
    plan = SolveCito(def);
    benchmark::DoNotOptimize(plan.cost);
  }
  state.counters["iterations"] = plan.iterations;
  state.counters["valid"] = plan.check.valid ? 1 : 0;
  state.counters["complementarity"] = plan.check.complementarity_violation;
}

const bool registered = [] {
  struct Entry {
    const char* example;
    const char* name;
    std::vector<std::string> backends;
  };
  const Entry entries[] = {{"examples/ball_throw.yaml", "ball", {"ipopt", "nlopt"}},
                           {"tests/fixtures/hopper_hop_euler.yaml", "hopper_hop", {"ipopt"}},
                           {"tests/fixtures/hopper_platform_euler.yaml", "hopper_platform", {"ipopt"}}};
  for (const auto& e : entries)
    for (auto m : {ComplementarityMethod::kRelaxation, ComplementarityMethod::kFischerBurmeister,
                   ComplementarityMethod::kAugmentedLagrangian})
      for (const auto& backend : e.backends)
        benchmark::RegisterBenchmark((std::string(e.name) + "/" + ToString(m) + "/" + backend).c_str(),
                                     [=](benchmark::State& s) { Solve(s, e.example, m, backend); })
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
  // Exact Hessian (AD2) vs Ipopt's limited-memory BFGS, same problems.
  for (const auto& e : entries)
    benchmark::RegisterBenchmark((std::string(e.name) + "/relax/ipopt/lbfgs").c_str(),
                                 [=](benchmark::State& s) {
                                   Solve(s, e.example, ComplementarityMethod::kRelaxation, "ipopt", false);
                                 })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  // Ipopt's own MUMPS instead of the LDL^T KKT solver, same problems and run.
  for (const auto& e : entries)
    benchmark::RegisterBenchmark((std::string(e.name) + "/relax/ipopt/mumps").c_str(),
                                 [=](benchmark::State& s) {
                                   Solve(s, e.example, ComplementarityMethod::kRelaxation, "ipopt", true, "mumps");
                                 })
        ->Iterations(1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
