#include "footfall/warmstart/warm_start_generator.h"

#include <memory>

#include "footfall/warmstart/features.h"

namespace footfall::warmstart {

LibraryEntry MakeEntry(const std::string& id, const std::string& problem_yaml, const cito::Plan& plan) {
  return MakeEntry(id, problem_yaml, cito::ParseProblem(problem_yaml, "library entry " + id), plan);
}

LibraryEntry MakeEntry(const std::string& id, const std::string& problem_yaml, const cito::ProblemDefinition& problem,
                       const cito::Plan& plan) {
  if (problem.quadruped)
    throw cito::ProblemError("model", "quadruped: the trajectory library holds the planar models only (docs/warmstart.md)");
  LibraryEntry e;
  e.id = id;
  e.model = problem.model->name();
  e.signature = ProblemSignature(problem);
  e.features = ProblemFeatures(problem);
  e.problem_yaml = problem_yaml;
  e.plan = plan;
  e.cost = plan.cost;
  e.strategy = plan.strategy;
  e.solve_time_s = plan.solve_time_s;
  e.iterations = plan.iterations;
  return e;
}

GeneratorResult GenerateWarmStarts(TrajectoryLibrary& library, const cito::ProblemDefinition& problem,
                                   const GeneratorOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  GeneratorResult out;
  auto finish = [&]() {
    out.compute_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return out;
  };
  auto note = [&](const std::string& what) { out.message += (out.message.empty() ? "" : "; ") + what; };
  if (problem.quadruped) {  // the features and adaptation below are the planar models'
    out.message = "no library for model quadruped (the library holds the planar models only)";
    return finish();
  }
  if (library.size() == 0) {
    out.message = "the library is empty";
    return finish();
  }
  const std::vector<Neighbour> near =
      library.Nearest(ProblemSignature(problem), ProblemFeatures(problem), Horizon(problem), options.k);
  if (near.empty()) {
    out.message = "no library entry of signature " + ProblemSignature(problem) + " with a compatible horizon";
    return finish();
  }
  library.MarkUsed(near, NowUnixNs());
  const cito::CitoTranscription transcription(problem.model, problem.spec);
  const DynamicsProjection projection(transcription);
  // The sources' own problems (terrain, boundary) are needed by ShiftTowards.
  std::vector<std::unique_ptr<cito::ProblemDefinition>> problems;
  std::vector<Source> sources;
  for (const Neighbour& n : near) {
    try {
      problems.push_back(std::make_unique<cito::ProblemDefinition>(
          cito::ParseProblem(n.entry->problem_yaml, "library entry " + n.entry->id)));
      sources.push_back({n.entry->id, n.distance, &n.entry->plan, problems.back().get()});
    } catch (const std::exception& e) {
      note("skipped " + n.entry->id + ": " + e.what());
    }
  }
  for (const Source& s : sources) {
    if (Clock::now() - start > options.budget) {
      note("time budget reached");
      return finish();
    }
    try {
      out.candidates.push_back(AdaptNeighbour(s, problem, transcription, projection, options.projection));
    } catch (const std::exception& e) {
      note("adapting " + s.id + ": " + e.what());
    }
  }
  if (options.blend && sources.size() >= 2 && Clock::now() - start <= options.budget) {
    try {
      out.candidates.push_back(BlendNeighbours(sources, problem, transcription, projection, options.projection));
    } catch (const std::exception& e) {
      note(std::string("blend: ") + e.what());
    }
  }
  return finish();
}

}  // namespace footfall::warmstart
