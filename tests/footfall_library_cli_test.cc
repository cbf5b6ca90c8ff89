// footfall-library as a user runs it: build a small library of real ball solves, extend it,
// stats, query (candidates written and solved by footfall-solve), bad input (exit 2, one line
// naming the file or field), and Ctrl-C during a build.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <vector>

#include "footfall/warmstart/trajectory_library.h"
#include "library_craft.h"
#include "process.h"

namespace fs = std::filesystem;
using namespace footfall;

namespace {

const std::string kTool = FOOTFALL_LIBRARY;
const std::string kSolve = FOOTFALL_SOLVE;
const std::string kExamples = FOOTFALL_EXAMPLES;
const std::string kFixtures = FOOTFALL_FIXTURES;

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("footfall_library_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

struct Result {
  int code = -1;
  std::string out;  // stdout and stderr
};

Result RunTool(const std::string& args) {
  Result r;
  FILE* p = popen((kTool + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string Write(const std::string& name, const std::string& text) {
  const fs::path p = Dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

// Balls thrown with the variational integrator: their relax plans pass the MuJoCo referee, which a
// build requires by default (semi-implicit Euler throws end 8 cm short there: fixtures/ball_throw_euler.yaml).
std::string BallFamily(const std::string& name, const std::string& values,
                       const std::string& base = kExamples + "/ball_throw.yaml") {
  return Write(name + ".yaml", "base: " + base + "\nname: " + name +
                                   "\ngrid:\n  - {name: x, set: {\"final.q[0]\": 0}, values: [" + values + "]}\n");
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

void ExpectOneErrorLine(const Result& r, const std::string& text) {
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_EQ(r.out.rfind("footfall-library: error: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(text), std::string::npos) << r.out;
}

}  // namespace

// One test: the steps share the library they build (each solve is real, ~0.3-1 s).
TEST(FootfallLibraryCli, BuildExtendStatsQuery) {
  const std::string lib = (Dir() / "ball.ffl").string();
  fs::remove(lib);
  Result b = RunTool("build --family " + BallFamily("balls", "1.7, 2.0") + " --library " + lib + " --jobs 2");
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("[1/2]"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("[2/2]"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("x=1.7"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("2 of 2 solved valid and pass the referee, 0 failed"), std::string::npos) << b.out;
  {
    const auto l = warmstart::TrajectoryLibrary::Load(lib);
    ASSERT_EQ(l.size(), 2u);
    for (const auto& e : l.entries()) {
      EXPECT_TRUE(e->id == "balls/x=1.7" || e->id == "balls/x=2") << e->id;
      EXPECT_EQ(e->model, "bouncing_ball");
      EXPECT_TRUE(e->plan.check.valid);
      EXPECT_GT(e->iterations, 0);
    }
  }
  // An existing library is loaded and extended, not replaced.
  b = RunTool("build --family " + BallFamily("more", "2.2") + " --library " + lib + " --jobs 1");
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("(2 entries)"), std::string::npos) << b.out;
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(lib).size(), 3u);

  const Result s = RunTool("stats --library " + lib);
  ASSERT_EQ(s.code, 0) << s.out;
  EXPECT_NE(s.out.find("3 entries, 1 signatures"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("bouncing_ball 3"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("qN[0]-x0"), std::string::npos) << s.out;  // the one varying feature
  EXPECT_NE(s.out.find("[       17,        22]"), std::string::npos) << s.out;  // 1.7 .. 2.2 m in 0.1 m units
  EXPECT_NE(s.out.find("iterations"), std::string::npos) << s.out;

  // Query a problem between the entries; candidates written and usable by footfall-solve.
  std::ifstream in(kExamples + "/ball_throw.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string problem = text.str();
  const auto at = problem.find("q: [2.0, null]");
  ASSERT_NE(at, std::string::npos);
  problem.replace(at, 14, "q: [1.8, null]");
  const std::string problem_path = Write("ball18.yaml", problem);
  const fs::path out_dir = Dir() / "candidates";
  fs::remove_all(out_dir);
  const Result q = RunTool("query --library " + lib + " --problem " + problem_path + " -k 2 --out-dir " + out_dir.string());
  ASSERT_EQ(q.code, 0) << q.out;
  const auto first = q.out.find("balls/x=1.7");
  ASSERT_NE(first, std::string::npos) << q.out;
  EXPECT_LT(first, q.out.find("balls/x=2")) << "nearest first:\n" << q.out;
  EXPECT_EQ(q.out.find("more/x=2.2"), std::string::npos) << "k = 2:\n" << q.out;
  EXPECT_NE(q.out.find("3 candidates"), std::string::npos) << q.out;
  EXPECT_NE(q.out.find("blend"), std::string::npos) << q.out;
  const fs::path cand = out_dir / "candidate-1-neighbour.json";
  ASSERT_TRUE(fs::exists(cand)) << q.out;
  ASSERT_TRUE(fs::exists(out_dir / "candidate-3-blend.json")) << q.out;
  const std::string cmd = kSolve + " --problem " + problem_path + " --warm-start " + cand.string() + " --out " +
                          (Dir() / "warm.json").string() + " --quiet 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // Without --record-use the library file is not written.
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(lib).entries()[0]->uses, 0u);
  ASSERT_EQ(RunTool("query --library " + lib + " --problem " + problem_path + " -k 1 --record-use").code, 0);
  uint64_t uses = 0;
  const auto used = warmstart::TrajectoryLibrary::Load(lib);  // named: a range-for over a temporary's member dangles
  for (const auto& e : used.entries()) uses += e->uses;
  EXPECT_EQ(uses, 1u);
  EXPECT_NE(RunTool("stats --library " + lib).out.find("uses             1 in total"), std::string::npos);
}

TEST(FootfallLibraryCli, AFailedSolveIsSkippedNotFatal) {
  const std::string lib = (Dir() / "fail.ffl").string();
  fs::remove(lib);
  // 20 m in 1.2 s with |v0| <= 10 m/s is infeasible; 2.0 m is the example.
  const Result b = RunTool("build --family " + BallFamily("mixed", "2.0, 20") + " --library " + lib + " --time-limit 5");
  EXPECT_EQ(b.code, 1) << b.out;
  EXPECT_NE(b.out.find("1 of 2 solved valid and pass the referee, 1 failed"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("-> skipped"), std::string::npos) << b.out;
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(lib).size(), 1u);
}

// The library grows only from plans MuJoCo executes (issue 11 item 5): a semi-implicit Euler throw
// is valid by Footfall's own check but ends short in MuJoCo, so it is skipped, with the referee's
// reason; --requires-referee off adds it.
TEST(FootfallLibraryCli, AValidPlanThatFailsTheRefereeIsNotAdded) {
  const std::string lib = (Dir() / "euler.ffl").string();
  fs::remove(lib);
  const std::string family = BallFamily("euler", "2.0", FOOTFALL_FIXTURES "/ball_throw_euler.yaml");
  Result b = RunTool("build --family " + family + " --library " + lib);
  EXPECT_EQ(b.code, 1) << b.out;
  EXPECT_NE(b.out.find("-> skipped: fails the referee: "), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("1 failed (1 of them fail the referee)"), std::string::npos) << b.out;
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(lib).size(), 0u);
  b = RunTool("build --family " + family + " --library " + lib + " --requires-referee off");
  EXPECT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("1 of 1 solved valid, 0 failed"), std::string::npos) << b.out;
  EXPECT_EQ(warmstart::TrajectoryLibrary::Load(lib).size(), 1u);
}

TEST(FootfallLibraryCli, BadInputIsOneLineAndExitTwo) {
  const std::string missing = (Dir() / "missing.ffl").string();
  ExpectOneErrorLine(RunTool("stats --library " + missing), missing + ": no such library file");
  const std::string corrupt = Write("corrupt.ffl", "this is not a library\n");
  ExpectOneErrorLine(RunTool("stats --library " + corrupt), corrupt);
  ExpectOneErrorLine(RunTool("query --library " + corrupt + " --problem " + kExamples + "/ball_throw.yaml"), corrupt);
  // A build never replaces a corrupt library.
  ExpectOneErrorLine(RunTool("build --family " + BallFamily("ok", "2.0") + " --library " + corrupt), corrupt);
  std::ifstream in(corrupt);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "this is not a library");

  const std::string bad_path = Write("badpath.yaml", "base: " + kExamples + "/ball_throw.yaml\nname: b\ngrid:\n"
                                                     "  - {name: x, set: {\"final.qx[0]\": 0}, values: [1]}\n");
  ExpectOneErrorLine(RunTool("build --family " + bad_path + " --library " + (Dir() / "x.ffl").string()),
                     bad_path + ": grid[0].set[\"final.qx[0]\"]: 'final.qx' is not in the base problem");
  EXPECT_FALSE(fs::exists(Dir() / "x.ffl"));
  ExpectOneErrorLine(RunTool("build --family " + (Dir() / "nofamily.yaml").string() + " --library x.ffl"),
                     "nofamily.yaml");
  ExpectOneErrorLine(RunTool("build --family " + BallFamily("ok", "2.0") + " --library " + (Dir() / "y.ffl").string() +
                         " --strategy nope"),
                     "--strategy: unknown strategy 'nope'");

  // A bad problem for query names the problem file and the field.
  const std::string lib = (Dir() / "one.ffl").string();
  fs::remove(lib);
  ASSERT_EQ(RunTool("build --family " + BallFamily("one", "2.0") + " --library " + lib).code, 0);
  const std::string bad_problem = Write("badproblem.yaml", "model: bouncing_ball\nhorizon: {steps: 0, dt: 0.04}\n");
  ExpectOneErrorLine(RunTool("query --library " + lib + " --problem " + bad_problem), bad_problem + ": horizon.steps");
  ExpectOneErrorLine(RunTool("query --library " + lib + " --problem " + (Dir() / "none.yaml").string()), "none.yaml");
  // A usage error is exit 2 as well.
  EXPECT_EQ(RunTool("query --library " + lib).code, 2);
}

TEST(FootfallLibraryCli, InterruptStopsTheSolvesAndKeepsTheFinishedPlans) {
  // 40 hopper solves of about 0.25 s each on 2 jobs: the build is surely still running when the
  // signal comes half a second in.
  std::string heights;
  for (int i = 0; i < 40; ++i) heights += (i ? ", " : "") + std::to_string(0.40 + 0.01 * i);
  const std::string family = Write("hop.yaml", "base: " + kFixtures + "/hopper_platform_euler.yaml\nname: hop\ngrid:\n"
                                               "  - {name: h, set: {\"terrain.boxes[0].height\": 0}, values: [" +
                                                   heights + "]}\n");
  const fs::path tmp = Dir() / "tmp";
  fs::create_directories(tmp);
  const std::string lib = (Dir() / "hop.ffl").string();
  fs::remove(lib);
  const fs::path log = Dir() / "interrupt.log";  // before TMPDIR changes what Dir() returns
  setenv("TMPDIR", tmp.c_str(), 1);  // the build's temporary plans go here: checked below
  testing_support::Process p({kTool, "build", "--family", family, "--library", lib, "--jobs", "2"}, log);
  unsetenv("TMPDIR");
  ASSERT_TRUE(p.WaitForLog("40 problems, 2 jobs", std::chrono::seconds(20))) << p.Log();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t0 = std::chrono::steady_clock::now();
  const int code = p.Stop(SIGINT);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 130) << p.Log();
  EXPECT_LT(s, 5.0) << "the build did not stop promptly";
  EXPECT_NE(p.Log().find("interrupted"), std::string::npos) << p.Log();
  EXPECT_TRUE(fs::is_empty(tmp)) << "temporary plans left behind";
  // The library was saved, with whatever had finished.
  EXPECT_NO_THROW(warmstart::TrajectoryLibrary::Load(lib));
  EXPECT_TRUE(fs::exists(lib));
}

// Crafted files with a valid checksum (issue 13): each bad entry gives one error line naming the
// entry and the field, in stats and in query; no crash.
TEST(FootfallLibraryCli, CraftedEntriesAreRefusedNamingTheField) {
  const std::string lib = (Dir() / "craft_base.ffl").string();
  fs::remove(lib);
  ASSERT_EQ(RunTool("build --family " + BallFamily("craft", "2.0") + " --library " + lib).code, 0);
  ASSERT_EQ(RunTool("stats --library " + lib).code, 0);
  struct Craft {
    const char* name;
    std::function<void(nlohmann::json&)> edit;
    const char* says;
  };
  const std::vector<Craft> crafts{
      {"no_features", [](nlohmann::json& b) { b["entries"][0]["features"] = nlohmann::json::array(); },
       "entry 0 ('craft"},
      {"no_features_field", [](nlohmann::json& b) { b["entries"][0].erase("features"); }, "features"},
      {"no_trajectory", [](nlohmann::json& b) { b["entries"][0]["plan"]["trajectory"] = nlohmann::json::array(); },
       "plan"},
      {"short_trajectory",
       [](nlohmann::json& b) { b["entries"][0]["plan"]["trajectory"].erase(b["entries"][0]["plan"]["trajectory"].size() - 1); },
       "knots, the problem has"},
      {"bad_problem", [](nlohmann::json& b) { b["entries"][0]["problem_yaml"] = "model: [unclosed"; }, "YAML"},
      {"duplicate_id", [](nlohmann::json& b) { b["entries"].push_back(b["entries"][0]); },
       "entry 1 ('craft"},
      {"wide_features",
       [](nlohmann::json& b) {
         nlohmann::json other = b["entries"][0];
         other["id"] = "other";
         other["features"].push_back(1.0);
         b["entries"].push_back(other);
       },
       "features: "},
  };
  for (const Craft& c : crafts) {
    SCOPED_TRACE(c.name);
    const std::string crafted = (Dir() / (std::string(c.name) + ".ffl")).string();
    fs::copy_file(lib, crafted, fs::copy_options::overwrite_existing);
    testing_support::RewriteLibrary(crafted, c.edit);
    const Result stats = RunTool("stats --library " + crafted);
    ExpectOneErrorLine(stats, c.says);
    EXPECT_NE(stats.out.find(crafted), std::string::npos) << stats.out;
    ExpectOneErrorLine(RunTool("query --library " + crafted + " --problem " + kExamples + "/ball_throw.yaml"), c.says);
  }
}
