// footfall_mpcc_collection_bench: every strategy x backend over the MPCC collection
// (tests/mpcc_collection): counts optimal / local / wrong / failed (Classify) and the median
// solve time of `--repeats` runs per problem; `--endgame off` for the homotopies alone.
// Results in BENCHMARKS.md ("MPCC correctness").
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "footfall/cito/mpcc/complementarity.h"
#include "mpcc_collection/mpcc_collection.h"

using namespace footfall::cito;
using namespace footfall::cito::collection;

int main(int argc, char** argv) {
  int repeats = 5;
  bool endgame = true, verbose = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--endgame") && i + 1 < argc) endgame = std::strcmp(argv[++i], "off") != 0;
    else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
    else {
      std::fprintf(stderr, "usage: %s [--repeats N] [--endgame on|off] [--verbose]\n", argv[0]);
      return 2;
    }
  }
  std::printf("| strategy | backend | optimal | local | wrong | failed | median time (ms) |\n|---|---|---|---|---|---|---|\n");
  for (const std::string backend : {"ipopt", "nlopt"}) {
    for (const auto method : {ComplementarityMethod::kRelaxation, ComplementarityMethod::kFischerBurmeister,
                              ComplementarityMethod::kAugmentedLagrangian}) {
      int counts[4] = {0, 0, 0, 0};
      std::vector<double> times;
      for (const auto& p : Problems()) {
        std::vector<double> runs;
        Outcome o = Outcome::kFailed;
        MpccResult r;
        for (int k = 0; k < repeats; ++k) {
          Mpcc m = p.build(false);
          auto solver = MakeSolver(backend);
          ContinuationOptions options;
          options.endgame = endgame;
          PrimalDual start;
          start.x = p.start;
          const auto t0 = std::chrono::steady_clock::now();
          r = MakeStrategy(method, options)->Solve(m, *solver, start, SolverOptions{});
          runs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          o = Classify(p, Succeeded(r.status), m.nlp().Cost(r.solution.x.data()),
                       m.Measure(r.solution.x.data()).natural_residual, m.nlp().ConstraintViolation(r.solution.x.data()));
        }
        std::sort(runs.begin(), runs.end());
        times.push_back(runs[runs.size() / 2]);
        ++counts[static_cast<int>(o)];
        if (verbose)
          std::fprintf(stderr, "%s %s %s: %s f %.6g residual %.2e %s: %s\n", ToString(method).c_str(), backend.c_str(),
                       p.name.c_str(), ToString(o).c_str(), r.objective, r.complementarity.natural_residual,
                       ToString(r.status).c_str(), r.message.c_str());
      }
      std::sort(times.begin(), times.end());
      std::printf("| %s | %s | %d | %d | %d | %d | %.2f |\n", ToString(method).c_str(), backend.c_str(), counts[0],
                  counts[1], counts[2], counts[3], times[times.size() / 2]);
    }
  }
  return 0;
}
