// footfall-library stats: what a library holds, per signature.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "commands.h"
#include "footfall/warmstart/trajectory_library.h"

namespace footfall::library_tool {

namespace {

namespace fs = std::filesystem;

struct Summary {
  double min = 0, median = 0, mean = 0, max = 0;
};

Summary Summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  const size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  for (double x : v) s.mean += x / n;
  return s;
}

void PrintSummary(const char* what, const std::vector<double>& v) {
  const Summary s = Summarize(v);
  std::printf("  %-16s min %10.4g  median %10.4g  mean %10.4g  max %10.4g\n", what, s.min, s.median, s.mean, s.max);
}

// Names of the feature entries, in the order of warmstart::ProblemFeatures (features.cc):
// q0[1..], v0, qN[0]-x0, qN[1..], vN, contact_x lo/hi per contact, 9 terrain heights, T, mu.
std::vector<std::string> FeatureNames(int nq, int count) {
  const int rest = count - (4 * nq - 1) - 9 - 2;
  std::vector<std::string> n;
  if (nq < 1 || rest < 0 || rest % 2) {
    for (int i = 0; i < count; ++i) n.push_back("f[" + std::to_string(i) + "]");
    return n;
  }
  for (int i = 1; i < nq; ++i) n.push_back("q0[" + std::to_string(i) + "]");
  for (int i = 0; i < nq; ++i) n.push_back("v0[" + std::to_string(i) + "]");
  n.push_back("qN[0]-x0");
  for (int i = 1; i < nq; ++i) n.push_back("qN[" + std::to_string(i) + "]");
  for (int i = 0; i < nq; ++i) n.push_back("vN[" + std::to_string(i) + "]");
  for (int c = 0; c < rest / 2; ++c) {
    n.push_back("contact_x[" + std::to_string(c) + "].lo-x0");
    n.push_back("contact_x[" + std::to_string(c) + "].hi-x0");
  }
  for (int j = 0; j < 9; ++j) n.push_back("terrain(x0" + std::string(j < 1 ? "" : "+") + std::to_string(-25 + 25 * j) + "cm)");
  n.push_back("T");
  n.push_back("mu");
  return n;
}

void PrintSignature(const std::string& sig, const std::vector<const warmstart::LibraryEntry*>& es) {
  std::map<std::string, int> strategies;
  std::vector<double> cost, iterations, time;
  uint64_t uses = 0;
  for (const auto* e : es) {
    ++strategies[e->strategy];
    cost.push_back(e->cost);
    iterations.push_back(e->iterations);
    time.push_back(e->solve_time_s);
    uses += e->uses;
  }
  std::printf("\nsignature %s\n  model %s, %zu entries, strategies:", sig.c_str(), es.front()->model.c_str(),
              es.size());
  for (const auto& [s, n] : strategies) std::printf(" %s %d", s.c_str(), n);
  std::printf("\n");
  PrintSummary("cost", cost);
  PrintSummary("iterations", iterations);
  PrintSummary("solve time (s)", time);
  const auto most = std::max_element(es.begin(), es.end(), [](auto* a, auto* b) { return a->uses < b->uses; });
  std::printf("  uses             %llu in total, %zu entries never used, most used %s (%llu)\n",
              static_cast<unsigned long long>(uses),
              static_cast<size_t>(std::count_if(es.begin(), es.end(), [](auto* e) { return e->uses == 0; })),
              (*most)->id.c_str(), static_cast<unsigned long long>((*most)->uses));
  const Eigen::Index dim = es.front()->features.size();
  const int nq = es.front()->plan.trajectory.empty() ? 0 : static_cast<int>(es.front()->plan.trajectory[0].q.size());
  const std::vector<std::string> names = FeatureNames(nq, static_cast<int>(dim));
  std::printf("  feature ranges (scaled units; %lld features", static_cast<long long>(dim));
  int constant = 0;
  std::string varying;
  for (Eigen::Index d = 0; d < dim; ++d) {
    double lo = es.front()->features[d], hi = lo;
    for (const auto* e : es) {
      lo = std::min(lo, e->features[d]);
      hi = std::max(hi, e->features[d]);
    }
    if (hi - lo < 1e-12) {
      ++constant;
      continue;
    }
    char line[160];
    std::snprintf(line, sizeof line, "    %-22s [%9.4g, %9.4g]\n", names[d].c_str(), lo, hi);
    varying += line;
  }
  std::printf(", %d constant):\n%s", constant, varying.c_str());
}

}  // namespace

warmstart::TrajectoryLibrary LoadExistingLibrary(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path + ": no such library file");
  try {
    return warmstart::TrajectoryLibrary::Load(path);
  } catch (const warmstart::LibraryFileError& e) {
    throw InputError(e.what());
  }
}

int RunStats(const StatsArgs& args) {
  const warmstart::TrajectoryLibrary lib = LoadExistingLibrary(args.library);
  std::error_code ec;
  const auto bytes = fs::file_size(args.library, ec);
  std::map<std::string, std::vector<const warmstart::LibraryEntry*>> by_signature;
  std::map<std::string, int> by_model;
  for (const auto& e : lib.entries()) {
    by_signature[e->signature].push_back(e.get());
    ++by_model[e->model];
  }
  std::printf("library %s: %zu entries, %zu signatures, %.1f KiB (%.1f KiB per entry)\n", args.library.c_str(),
              lib.size(), by_signature.size(), bytes / 1024.0, lib.size() ? bytes / 1024.0 / lib.size() : 0.0);
  std::printf("models:");
  for (const auto& [m, n] : by_model) std::printf(" %s %d", m.c_str(), n);
  std::printf("\n");
  for (const auto& [sig, es] : by_signature) PrintSignature(sig, es);
  return 0;
}

}  // namespace footfall::library_tool
