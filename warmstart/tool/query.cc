// footfall-library query: the k nearest entries of a problem and the adapted candidates.
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "footfall/warmstart/features.h"
#include "footfall/warmstart/warm_start_generator.h"

namespace footfall::library_tool {

namespace fs = std::filesystem;

int RunQuery(const QueryArgs& args) {
  warmstart::TrajectoryLibrary lib = LoadExistingLibrary(args.library);
  cito::ProblemDefinition problem;
  try {
    problem = cito::LoadProblemFile(args.problem);
  } catch (const cito::ProblemError& e) {
    throw InputError((e.field() == args.problem ? "" : args.problem + ": ") + std::string(e.what()));
  }
  const std::string sig = warmstart::ProblemSignature(problem);
  const auto near = lib.Nearest(sig, warmstart::ProblemFeatures(problem), warmstart::Horizon(problem), args.k);
  std::printf("%s: signature %s; the %zu nearest of %zu library entries (same signature, compatible horizon)\n", args.problem.c_str(), sig.c_str(),
              near.size(), lib.size());
  std::printf("%-4s %-44s %10s %12s %6s\n", "#", "nearest entry", "distance", "cost", "iter");
  for (size_t i = 0; i < near.size(); ++i)
    std::printf("%-4zu %-44s %10.4f %12.6g %6d\n", i + 1, near[i].entry->id.c_str(), near[i].distance,
                near[i].entry->cost, near[i].entry->iterations);

  warmstart::GeneratorOptions opt;
  opt.k = args.k;
  opt.blend = args.blend;
  const warmstart::GeneratorResult r = warmstart::GenerateWarmStarts(lib, problem, opt);
  std::printf("\n%zu candidates in %.1f ms%s%s\n", r.candidates.size(), r.compute_time_s * 1e3,
              r.message.empty() ? "" : ": ", r.message.c_str());
  std::printf("%-4s %-10s %-12s %-12s %5s  %s\n", "#", "kind", "residual", "projected", "GN", "sources (distance)");
  if (!args.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(args.out_dir, ec);
    if (ec) throw InputError("--out-dir: cannot create '" + args.out_dir + "': " + ec.message());
  }
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const warmstart::Candidate& c = r.candidates[i];
    std::string src;
    for (size_t j = 0; j < c.sources.size(); ++j) {
      char d[32];
      std::snprintf(d, sizeof d, " (%.3f)", c.distances[j]);
      src += (j ? ", " : "") + c.sources[j] + d;
    }
    std::printf("%-4zu %-10s %-12.3e %-12.3e %5d%s  %s\n", i + 1, c.kind.c_str(), c.projection.residual_before,
                c.projection.residual_after, c.projection.iterations,
                c.projection.factorization_failed ? " (factorization failed)" : "", src.c_str());
    if (!args.out_dir.empty()) {
      const fs::path out = fs::path(args.out_dir) / ("candidate-" + std::to_string(i + 1) + "-" + c.kind + ".json");
      cito::WritePlanFile(c.plan, out.string());
      std::printf("     -> %s\n", out.c_str());
    }
  }
  if (args.record_use) lib.Save(args.library);
  return r.candidates.empty() ? 1 : 0;
}

}  // namespace footfall::library_tool
