// Warm starts vs cold starts on a held-apart problem family (issue 4, chapter 59.8.2).
//
//   footfall_warmstart_bench --library hopper.ffl --family examples/families/hopper_platform_heldout.yaml
//       [-k 3] [--time-limit S] [--no-ipopt-variants] [--shard I/N --rows-out rows.jsonl]
//   footfall_warmstart_bench --merge rows0.jsonl rows1.jsonl     # table + summary of shards
//
// Shards run a subset of the problems (index % N == I) so that two processes can share the
// two cores; every time is CPU time of the process that solved it, so shards do not mix
// their clocks.
// Per problem: a cold solve, then GenerateWarmStarts (k neighbours + their blend) and one
// solve from every candidate. Reported: the nearest-neighbour candidate alone, best-of-k (the
// valid candidate of lowest cost; you pay for all k+1 solves if run one after the other), and
// the fastest valid candidate (what a parallel portfolio of the candidates waits for). Every
// warm time includes the adaptation. Times are CPU seconds of this process (the machine is
// shared: wall time would measure the neighbours' builds). Valid = status solved/acceptable
// and the independent check passed (footfall-solve's exit 0).
//
// Ipopt warm-start settings (only through the public ContinuationOptions): from the same
// nearest-neighbour guess, the core's warm settings (mu_init 1e-5, bound_push 1e-6) vs
// Ipopt's defaults (mu_init 0.1, bound_push 0.01) vs only bound_push at its default.
// The library is read, never written.
#include <time.h>

#include <CLI/CLI.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/warmstart/features.h"
#include "footfall/warmstart/problem_family.h"
#include "footfall/warmstart/warm_start_generator.h"

using namespace footfall;

namespace {

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Run {
  bool valid = false;
  std::string status;
  double cost = NAN;
  int iterations = 0;
  double cpu_s = 0.0;
};

Run Solve(const cito::ProblemDefinition& problem, const cito::Plan* warm = nullptr) {
  cito::CitoSolveOptions opt;
  opt.warm_start = warm;
  const double t0 = CpuSeconds();
  const cito::Plan plan = cito::SolveCito(problem, opt);
  Run r;
  r.cpu_s = CpuSeconds() - t0;
  r.status = plan.status;
  r.valid = (plan.status == "solved" || plan.status == "acceptable") && plan.check.valid;
  r.cost = plan.cost;
  r.iterations = plan.iterations;
  return r;
}

struct Row {
  std::string label;
  double nn_distance = NAN;
  Run cold;
  double adapt_cpu_s = 0.0;
  double residual_before = NAN, residual_after = NAN;  // nearest-neighbour candidate
  std::vector<std::string> kinds;
  std::vector<Run> warm;  // one per candidate, nearest first, blend last
  std::optional<Run> ipopt_defaults, default_push;
  int best = -1, fastest = -1;  // indices into warm (valid ones only)
  double serial_cpu_s = 0.0;    // adaptation + all candidate solves
};

nlohmann::json ToJson(const Run& r) {
  return {{"valid", r.valid}, {"status", r.status}, {"cost", r.cost}, {"iterations", r.iterations}, {"cpu_s", r.cpu_s}};
}
Run RunFromJson(const nlohmann::json& j) {
  Run r;
  r.valid = j.at("valid");
  r.status = j.at("status");
  r.cost = j.at("cost").is_null() ? NAN : j.at("cost").get<double>();
  r.iterations = j.at("iterations");
  r.cpu_s = j.at("cpu_s");
  return r;
}
nlohmann::json ToJson(const Row& r, size_t index) {
  nlohmann::json j = {{"index", index}, {"label", r.label}, {"nn_distance", r.nn_distance}, {"cold", ToJson(r.cold)},
                      {"adapt_cpu_s", r.adapt_cpu_s}, {"residual_before", r.residual_before},
                      {"residual_after", r.residual_after}, {"kinds", r.kinds}, {"best", r.best},
                      {"fastest", r.fastest}, {"serial_cpu_s", r.serial_cpu_s}};
  j["warm"] = nlohmann::json::array();
  for (const Run& w : r.warm) j["warm"].push_back(ToJson(w));
  if (r.ipopt_defaults) j["ipopt_defaults"] = ToJson(*r.ipopt_defaults);
  if (r.default_push) j["default_push"] = ToJson(*r.default_push);
  return j;
}
double Num(const nlohmann::json& j) { return j.is_null() ? NAN : j.get<double>(); }
Row RowFromJson(const nlohmann::json& j) {
  Row r;
  r.label = j.at("label");
  r.nn_distance = Num(j.at("nn_distance"));
  r.cold = RunFromJson(j.at("cold"));
  r.adapt_cpu_s = j.at("adapt_cpu_s");
  r.residual_before = Num(j.at("residual_before"));
  r.residual_after = Num(j.at("residual_after"));
  r.kinds = j.at("kinds").get<std::vector<std::string>>();
  r.best = j.at("best");
  r.fastest = j.at("fastest");
  r.serial_cpu_s = j.at("serial_cpu_s");
  for (const auto& w : j.at("warm")) r.warm.push_back(RunFromJson(w));
  if (j.contains("ipopt_defaults")) r.ipopt_defaults = RunFromJson(j["ipopt_defaults"]);
  if (j.contains("default_push")) r.default_push = RunFromJson(j["default_push"]);
  return r;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string Cell(const Run& r) {
  char b[96];
  if (r.valid)
    std::snprintf(b, sizeof b, "%.4g / %d / %.2f", r.cost, r.iterations, r.cpu_s);
  else
    std::snprintf(b, sizeof b, "**%s** / %d / %.2f", r.status.c_str(), r.iterations, r.cpu_s);
  return b;
}

Row Measure(warmstart::TrajectoryLibrary& library, const warmstart::FamilyProblem& fp, int k, double time_limit,
            bool ipopt_variants) {
  Row row;
  row.label = fp.label;
  cito::ProblemDefinition problem = cito::ParseProblem(fp.problem_yaml, fp.label);
  if (time_limit > 0) problem.settings.nlp.max_cpu_seconds = time_limit;
  row.cold = Solve(problem);

  warmstart::GeneratorOptions g;
  g.k = k;
  g.blend = true;
  g.budget = std::chrono::milliseconds(60000);  // measure the adaptation, do not truncate it
  const double t0 = CpuSeconds();
  const warmstart::GeneratorResult gen = warmstart::GenerateWarmStarts(library, problem, g);
  row.adapt_cpu_s = CpuSeconds() - t0;
  row.serial_cpu_s = row.adapt_cpu_s;
  if (gen.candidates.empty()) {
    std::fprintf(stderr, "  %s: no candidates: %s\n", fp.label.c_str(), gen.message.c_str());
    return row;
  }
  row.nn_distance = gen.candidates[0].distances.front();
  row.residual_before = gen.candidates[0].projection.residual_before;
  row.residual_after = gen.candidates[0].projection.residual_after;
  for (size_t i = 0; i < gen.candidates.size(); ++i) {
    const warmstart::Candidate& c = gen.candidates[i];
    row.kinds.push_back(c.kind);
    row.warm.push_back(Solve(problem, &c.plan));
    const Run& r = row.warm.back();
    row.serial_cpu_s += r.cpu_s;
    if (r.valid && (row.best < 0 || r.cost < row.warm[row.best].cost)) row.best = static_cast<int>(i);
    if (r.valid && (row.fastest < 0 || r.cpu_s < row.warm[row.fastest].cpu_s)) row.fastest = static_cast<int>(i);
  }
  if (ipopt_variants) {
    cito::ProblemDefinition p = problem;
    p.settings.continuation.warm_mu_init = -1.0;   // Ipopt default 0.1
    p.settings.continuation.warm_bound_push = -1.0;  // Ipopt default 0.01
    row.ipopt_defaults = Solve(p, &gen.candidates[0].plan);
    p.settings.continuation.warm_mu_init = problem.settings.continuation.warm_mu_init;
    row.default_push = Solve(p, &gen.candidates[0].plan);
  }
  return row;
}

void PrintTable(const std::vector<Row>& rows) {
  std::printf("\n| problem | NN dist | cold: cost / it / CPU s | NN warm | best-of-k (which) | fastest valid CPU s | "
              "adapt ms | NN residual before -> after |\n|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    const std::string nn = r.warm.empty() ? "none" : Cell(r.warm[0]);
    const std::string best =
        r.best < 0 ? "no valid" : Cell(r.warm[r.best]) + " (" + r.kinds[r.best] + (r.kinds[r.best] == "blend" ? "" : " " + std::to_string(r.best + 1)) + ")";
    char fastest[32] = "-";
    if (r.fastest >= 0) std::snprintf(fastest, sizeof fastest, "%.2f", r.adapt_cpu_s + r.warm[r.fastest].cpu_s);
    std::printf("| %s | %.2f | %s | %s | %s | %s | %.0f | %.1e -> %.1e |\n", r.label.c_str(), r.nn_distance,
                Cell(r.cold).c_str(), nn.c_str(), best.c_str(), fastest, r.adapt_cpu_s * 1e3, r.residual_before,
                r.residual_after);
  }
  bool any = false;
  for (const Row& r : rows) any = any || r.ipopt_defaults;
  if (!any) return;
  std::printf("\nIpopt settings from the same nearest-neighbour guess (cost / it / CPU s):\n\n"
              "| problem | core warm (mu 1e-5, push 1e-6) | Ipopt defaults (mu 0.1, push 0.01) | "
              "push 0.01 only (mu 1e-5) |\n|---|---|---|---|\n");
  for (const Row& r : rows)
    if (r.ipopt_defaults)
      std::printf("| %s | %s | %s | %s |\n", r.label.c_str(), Cell(r.warm[0]).c_str(), Cell(*r.ipopt_defaults).c_str(),
                  Cell(*r.default_push).c_str());
}

void PrintSummary(const std::vector<Row>& rows) {
  const double n = static_cast<double>(rows.size());
  int cold_ok = 0, nn_ok = 0, best_ok = 0, hard = 0, hard_warm = 0, hard_nn = 0;
  std::vector<double> su_nn, su_fast, su_serial, it_nn, it_best, dcost, dcost_rel, su_def, it_def;
  int def_ok = 0, push_ok = 0, core_ok = 0, variants = 0;
  std::vector<double> su_push, it_push;
  for (const Row& r : rows) {
    cold_ok += r.cold.valid;
    const bool nn = !r.warm.empty() && r.warm[0].valid;
    nn_ok += nn;
    best_ok += r.best >= 0;
    if (!r.cold.valid) {
      ++hard;
      hard_warm += r.best >= 0;
      hard_nn += nn;
    }
    if (r.cold.valid && nn) {
      su_nn.push_back(r.cold.cpu_s / (r.adapt_cpu_s + r.warm[0].cpu_s));
      it_nn.push_back(static_cast<double>(r.warm[0].iterations) / std::max(1, r.cold.iterations));
    }
    if (r.cold.valid && r.best >= 0) {
      su_fast.push_back(r.cold.cpu_s / (r.adapt_cpu_s + r.warm[r.fastest].cpu_s));
      su_serial.push_back(r.cold.cpu_s / r.serial_cpu_s);
      it_best.push_back(static_cast<double>(r.warm[r.best].iterations) / std::max(1, r.cold.iterations));
      dcost.push_back(r.warm[r.best].cost - r.cold.cost);
      dcost_rel.push_back((r.warm[r.best].cost - r.cold.cost) / std::abs(r.cold.cost));
    }
    if (r.ipopt_defaults && !r.warm.empty()) {
      ++variants;
      core_ok += r.warm[0].valid;
      def_ok += r.ipopt_defaults->valid;
      push_ok += r.default_push->valid;
      if (r.warm[0].valid && r.ipopt_defaults->valid) {
        su_def.push_back(r.ipopt_defaults->cpu_s / r.warm[0].cpu_s);
        it_def.push_back(static_cast<double>(r.ipopt_defaults->iterations) / std::max(1, r.warm[0].iterations));
      }
      if (r.warm[0].valid && r.default_push->valid) {
        su_push.push_back(r.default_push->cpu_s / r.warm[0].cpu_s);
        it_push.push_back(static_cast<double>(r.default_push->iterations) / std::max(1, r.warm[0].iterations));
      }
    }
  }
  std::printf("\nSummary over %zu held-apart problems (medians over the problems where both solves are valid):\n\n",
              rows.size());
  std::printf("- success: cold %d/%zu (%.0f%%), warm best-of-k %d/%zu (%.0f%%), warm NN alone %d/%zu (%.0f%%)\n",
              cold_ok, rows.size(), 100 * cold_ok / n, best_ok, rows.size(), 100 * best_ok / n, nn_ok, rows.size(),
              100 * nn_ok / n);
  std::printf("- where cold failed (%d): warm best-of-k valid %d, NN alone valid %d\n", hard, hard_warm, hard_nn);
  std::printf("- median speed-up, cold CPU / warm CPU (adaptation included): NN %.2fx (n=%zu), fastest valid "
              "candidate %.2fx, all k+1 candidates one after another %.2fx (n=%zu)\n",
              Median(su_nn), su_nn.size(), Median(su_fast), Median(su_serial), su_serial.size());
  std::printf("- median iteration ratio warm / cold: NN %.3f, best-of-k %.3f\n", Median(it_nn), Median(it_best));
  std::printf("- median cost difference best-of-k - cold: %.4g (%.2f%%)\n", Median(dcost), 100 * Median(dcost_rel));
  if (variants)
    std::printf("- Ipopt settings from the NN guess: valid core %d/%d, Ipopt defaults %d/%d, push 0.01 only %d/%d; "
                "median CPU ratio defaults/core %.2f (it %.2f, n=%zu), push-only/core %.2f (it %.2f, n=%zu)\n",
                core_ok, variants, def_ok, variants, push_ok, variants, Median(su_def), Median(it_def), su_def.size(),
                Median(su_push), Median(it_push), su_push.size());
}

}  // namespace

int Merge(const std::vector<std::string>& files) {
  std::vector<std::pair<size_t, Row>> indexed;
  for (const std::string& f : files) {
    std::ifstream in(f);
    if (!in) {
      std::fprintf(stderr, "footfall_warmstart_bench: error: cannot read %s\n", f.c_str());
      return 2;
    }
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        const nlohmann::json j = nlohmann::json::parse(line);
        indexed.emplace_back(j.at("index").get<size_t>(), RowFromJson(j));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "footfall_warmstart_bench: error: %s: %s\n", f.c_str(), e.what());
        return 2;
      }
    }
  }
  std::sort(indexed.begin(), indexed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Row> rows;
  for (auto& [i, r] : indexed) rows.push_back(std::move(r));
  PrintTable(rows);
  PrintSummary(rows);
  return 0;
}

int main(int argc, char** argv) {
  CLI::App app{"footfall_warmstart_bench: warm vs cold starts on a held-apart problem family"};
  std::string library_path, family_path, shard = "0/1", rows_out;
  std::vector<std::string> merge;
  int k = 3;
  double time_limit = 0.0;
  bool no_variants = false;
  app.add_option("--library", library_path, "trajectory library (footfall-library build)");
  app.add_option("--family", family_path, "held-apart family file");
  app.add_option("-k", k, "neighbours per problem")->check(CLI::Range(1, 20));
  app.add_option("--time-limit", time_limit, "NLP time limit per homotopy stage, s, for every solve");
  app.add_flag("--no-ipopt-variants", no_variants, "skip the Ipopt-settings comparison");
  app.add_option("--shard", shard, "I/N: only the problems with index % N == I");
  app.add_option("--rows-out", rows_out, "append the measured rows (JSON lines) to this file");
  app.add_option("--merge", merge, "print the table and summary of --rows-out files");
  CLI11_PARSE(app, argc, argv);
  if (!merge.empty()) return Merge(merge);
  size_t shard_i = 0, shard_n = 1;
  if (std::sscanf(shard.c_str(), "%zu/%zu", &shard_i, &shard_n) != 2 || shard_n == 0 || shard_i >= shard_n) {
    std::fprintf(stderr, "footfall_warmstart_bench: error: --shard: expected I/N with I < N, got '%s'\n",
                 shard.c_str());
    return 2;
  }
  if (library_path.empty() || family_path.empty()) {
    std::fprintf(stderr, "footfall_warmstart_bench: error: --library and --family are required\n");
    return 2;
  }

  warmstart::TrajectoryLibrary library;
  std::vector<warmstart::FamilyProblem> problems;
  try {
    library = warmstart::TrajectoryLibrary::Load(library_path);
    problems = warmstart::ExpandFamily(warmstart::LoadFamilyFile(family_path));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "footfall_warmstart_bench: error: %s\n", e.what());
    return 2;
  }
  if (library.size() == 0) {
    std::fprintf(stderr, "footfall_warmstart_bench: error: %s: the library is empty or missing\n",
                 library_path.c_str());
    return 2;
  }
  std::printf("library %s (%zu entries), family %s (%zu problems, shard %zu/%zu), k = %d\n", library_path.c_str(),
              library.size(), family_path.c_str(), problems.size(), shard_i, shard_n, k);
  std::vector<Row> rows;
  for (size_t i = shard_i; i < problems.size(); i += shard_n) {
    rows.push_back(Measure(library, problems[i], k, time_limit, !no_variants));
    const Row& r = rows.back();
    std::fprintf(stderr, "[%zu/%zu] %s: cold %s %.2f s, NN %s, best %s\n", i + 1, problems.size(), r.label.c_str(),
                 r.cold.status.c_str(), r.cold.cpu_s, r.warm.empty() ? "-" : r.warm[0].status.c_str(),
                 r.best < 0 ? "none" : r.kinds[r.best].c_str());
    if (!rows_out.empty()) std::ofstream(rows_out, std::ios::app) << ToJson(r, i).dump() << "\n";
  }
  PrintTable(rows);
  PrintSummary(rows);
  return 0;
}
