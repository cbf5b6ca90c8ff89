// Robustness of the KKT solvers over multistart guesses: every example x
// strategy x KKT solver, seeds 0..N-1 (CitoSolveOptions::seed perturbs the cold
// guess), summed iterations and solve time, and how many plans failed the
// independent check or ended other than "solved".
// Run: build/bench/footfall_multistart_bench [seeds (default 8)]
#include <cstdio>
#include <cstdlib>

#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"

using namespace footfall::cito;

int main(int argc, char** argv) {
  const unsigned seeds = argc > 1 ? static_cast<unsigned>(std::atoi(argv[1])) : 8u;
  std::printf("%-22s %-6s %-6s %10s %8s %11s %10s\n", "example", "strat.", "KKT", "iterations", "invalid",
              "not solved", "solve (s)");
  for (const char* example : {"examples/ball_throw.yaml", "tests/fixtures/hopper_hop_euler.yaml",
                              "tests/fixtures/hopper_platform_euler.yaml"})
    for (auto strategy : {ComplementarityMethod::kRelaxation, ComplementarityMethod::kAugmentedLagrangian,
                          ComplementarityMethod::kFischerBurmeister})
      for (const char* linear_solver : {"ldl", "mumps"}) {
        int iterations = 0, invalid = 0, not_solved = 0;
        double seconds = 0.0;
        for (unsigned seed = 0; seed < seeds; ++seed) {
          ProblemDefinition def = LoadProblemFile(std::string(FOOTFALL_SOURCE_DIR) + "/" + example);
          def.settings.strategy = strategy;
          def.settings.nlp.linear_solver = linear_solver;
          CitoSolveOptions options;
          options.seed = seed;
          const Plan plan = SolveCito(def, options);
          iterations += plan.iterations;
          seconds += plan.solve_time_s;
          invalid += !plan.check.valid;
          not_solved += plan.status != "solved";
        }
        std::printf("%-22s %-6s %-6s %10d %8d %11d %10.2f\n", example, ToString(strategy).c_str(), linear_solver,
                    iterations, invalid, not_solved, seconds);
        std::fflush(stdout);
      }
  return 0;
}
