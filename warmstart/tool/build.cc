// footfall-library build: one child process per problem (at most --jobs at once). A child
// parses its problem, runs SolveCito and writes the plan JSON to a temporary file; the parent
// collects it, adds valid plans to the library and saves it once at the end. Processes, not
// threads: a solve that crashes or hangs takes only its child down, and Ctrl-C stops them all.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "commands.h"
#include "footfall/cito/plan/plan.h"
#include "footfall/cito/text.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/referee/referee.h"
#include "footfall/warmstart/problem_family.h"
#include "footfall/warmstart/trajectory_library.h"
#include "footfall/warmstart/warm_start_generator.h"

namespace footfall::library_tool {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

void InstallHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct Running {
  size_t index;
  fs::path out;
  Clock::time_point start;
};

struct Tally {
  int valid = 0, failed = 0;
  int refereed_out = 0;  // valid, but the referee failed them (among `failed`)
  std::map<warmstart::AddOutcome, int> outcomes;
};

cito::ProblemDefinition PrepareProblem(const warmstart::FamilyProblem& p, const BuildArgs& args) {
  cito::ProblemDefinition problem = cito::ParseProblem(p.problem_yaml, p.label);
  if (!args.strategy.empty()) problem.settings.strategy = cito::ParseComplementarityMethod(args.strategy);
  if (args.time_limit > 0) problem.settings.nlp.max_cpu_seconds = args.time_limit;
  return problem;
}

fs::path VerdictPath(const fs::path& out) { return fs::path(out.string() + ".referee"); }

bool Valid(const cito::Plan& plan) {
  return (plan.status == "solved" || plan.status == "acceptable") && plan.check.valid;
}

// The child: never returns. Exit 0 with the plan written (and, for a valid plan when the referee is
// required, its verdict beside it: "pass", or the reasons it fails), 3 if even that failed. The
// referee runs here, in parallel with the other solves, not in the parent.
[[noreturn]] void RunChild(const warmstart::FamilyProblem& p, const BuildArgs& args, const fs::path& out) {
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  try {
    const cito::ProblemDefinition problem = PrepareProblem(p, args);
    const cito::Plan plan = cito::SolveCito(problem);
    if (args.requires_referee && Valid(plan)) {
      std::string verdict;
      try {
        const referee::RefereeReport report = referee::JudgePlan(problem, plan, cito::PlanToJson(plan, -1), args.referee, p.label);
        for (const std::string& r : report.reasons) verdict += (verdict.empty() ? "" : "; ") + r;
        if (report.pass) verdict = "pass";
      } catch (const std::exception& e) {
        verdict = std::string("referee could not run: ") + e.what();
      }
      std::ofstream(VerdictPath(out)) << verdict;
    }
    cito::WritePlanFile(plan, out.string());
    _exit(0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "footfall-library: %s: %s\n", p.label.c_str(), e.what());
    _exit(3);
  }
}

// Reads what a finished child left; nullopt (and the reason) if it left no plan.
std::optional<cito::Plan> Collect(int wait_status, const fs::path& out, std::string& why) {
  if (WIFSIGNALED(wait_status)) {
    why = std::string("killed by signal ") + std::to_string(WTERMSIG(wait_status));
    return std::nullopt;
  }
  if (!WIFEXITED(wait_status) || WEXITSTATUS(wait_status) != 0) {
    why = "child exited with code " + std::to_string(WEXITSTATUS(wait_status));
    return std::nullopt;
  }
  try {
    cito::Plan plan = cito::ReadPlanFile(out.string());
    fs::remove(out);
    return plan;
  } catch (const std::exception& e) {
    why = e.what();
    return std::nullopt;
  }
}

// The verdict the child left for a valid plan; "" if it left none (the referee was not required).
std::string ReadVerdict(const fs::path& out) {
  std::string verdict;
  if (std::ifstream in(VerdictPath(out)); in) verdict.assign(std::istreambuf_iterator<char>(in), {});
  std::error_code ec;
  fs::remove(VerdictPath(out), ec);
  return verdict.empty() ? "the referee left no verdict" : verdict;
}

void Report(const BuildArgs& args, int done, size_t total, const warmstart::FamilyProblem& p,
            const std::optional<cito::Plan>& plan, const std::string& why, double wall_s, const std::string& added) {
  if (args.quiet) return;
  if (!plan) {
    std::printf("[%d/%zu] %-34s FAILED (%s), %.2f s\n", done, total, p.label.c_str(), why.c_str(), wall_s);
  } else {
    std::printf("[%d/%zu] %-34s %-10s %-9s cost %10.5g  %5d it  %7.2f s solve  %7.2f s wall  %s\n", done, total,
                p.label.c_str(), plan->status.c_str(), plan->check.valid ? "valid" : "NOT-valid", plan->cost,
                plan->iterations, plan->solve_time_s, wall_s, added.c_str());
  }
  std::fflush(stdout);
}

void StopChildren(std::map<pid_t, Running>& running) {
  for (const auto& [pid, r] : running) kill(pid, SIGTERM);
  for (auto& [pid, r] : running) {
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    std::error_code ec;
    fs::remove(r.out, ec);
  }
  running.clear();
}

}  // namespace

int RunBuild(const BuildArgs& args) {
  warmstart::ProblemFamily family;
  std::vector<warmstart::FamilyProblem> problems;
  try {
    family = warmstart::LoadFamilyFile(args.family);
    problems = warmstart::ExpandFamily(family);
  } catch (const warmstart::FamilyError& e) {
    throw InputError(e.what());
  }
  if (!args.strategy.empty()) {
    try {
      cito::ParseComplementarityMethod(args.strategy);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--strategy: ") + e.what());
    }
  }
  warmstart::TrajectoryLibrary library;
  try {
    library = warmstart::TrajectoryLibrary::Load(args.library);  // missing: a new, empty library
  } catch (const warmstart::LibraryFileError& e) {
    // Never overwrite a corrupt library with a fresh one: that would lose it silently.
    throw InputError(e.what());
  }
  const size_t before = library.size();
  std::string dir_template = (fs::temp_directory_path() / "footfall-library-XXXXXX").string();
  if (!mkdtemp(dir_template.data())) throw std::runtime_error("cannot create a temporary directory " + dir_template);
  const fs::path tmp = dir_template;

  std::printf("%s: %zu problems, %d jobs; library %s (%zu entries)\n", family.name.c_str(), problems.size(),
              args.jobs, args.library.c_str(), before);
  std::fflush(stdout);
  InstallHandlers();
  std::map<pid_t, Running> running;
  size_t next = 0;
  int done = 0;
  Tally tally;
  while (!g_stop && (next < problems.size() || !running.empty())) {
    while (!g_stop && next < problems.size() && static_cast<int>(running.size()) < args.jobs) {
      const fs::path out = tmp / ("plan-" + std::to_string(next) + ".json");
      std::fflush(nullptr);  // the child must not flush the parent's buffered output again
      const pid_t pid = fork();
      if (pid < 0) throw std::runtime_error("fork failed");
      if (pid == 0) RunChild(problems[next], args, out);
      running[pid] = {next++, out, Clock::now()};
    }
    int st = 0;
    // Polling (not a blocking wait): a signal that lands just before a blocking waitpid would
    // otherwise go unnoticed until some child finishes.
    const pid_t pid = waitpid(-1, &st, WNOHANG);
    if (pid <= 0) {
      usleep(20000);
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running r = it->second;
    running.erase(it);
    const warmstart::FamilyProblem& p = problems[r.index];
    std::string why;
    const std::optional<cito::Plan> plan = Collect(st, r.out, why);
    std::string added;
    const std::string verdict = plan && Valid(*plan) && args.requires_referee ? ReadVerdict(r.out) : "pass";
    if (plan && Valid(*plan) && verdict != "pass") {
      ++tally.failed;
      ++tally.refereed_out;
      added = "-> skipped: fails the referee: " + cito::Excerpt(verdict, 200);
    } else if (plan && Valid(*plan)) {
      const warmstart::AddOutcome o = library.Add(warmstart::MakeEntry(family.name + "/" + p.label, p.problem_yaml, *plan));
      ++tally.outcomes[o];
      ++tally.valid;
      added = "-> " + warmstart::ToString(o);
    } else {
      ++tally.failed;
      added = "-> skipped";
      if (plan && why.empty()) why = plan->message;
    }
    Report(args, ++done, problems.size(), p, plan, why,
           std::chrono::duration<double>(Clock::now() - r.start).count(), added);
  }
  const bool interrupted = g_stop;
  if (interrupted) {
    std::fprintf(stderr, "footfall-library: interrupted: stopping %zu running solve(s)\n", running.size());
    StopChildren(running);
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  library.Save(args.library);
  const std::string refereed =
      args.requires_referee ? " (" + std::to_string(tally.refereed_out) + " of them fail the referee)" : "";
  std::printf("%d of %zu solved valid%s, %d failed%s%s; library %s: %zu entries (was %zu; "
              "%d added, %d replaced a near-duplicate, %d kept the existing one)\n",
              tally.valid, problems.size(), args.requires_referee ? " and pass the referee" : "", tally.failed,
              refereed.c_str(), interrupted ? ", interrupted (finished plans saved)" : "",
              args.library.c_str(), library.size(), before, tally.outcomes[warmstart::AddOutcome::kAdded],
              tally.outcomes[warmstart::AddOutcome::kReplacedDuplicate],
              tally.outcomes[warmstart::AddOutcome::kKeptExisting]);
  if (interrupted) return 130;
  return tally.failed == 0 ? 0 : 1;
}

}  // namespace footfall::library_tool
