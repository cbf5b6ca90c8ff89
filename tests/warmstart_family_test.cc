// Problem families: grid and sample expansion, paths applied to the base problem, errors that
// name the family file and the field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "footfall/cito/transcription/problem_file.h"
#include "footfall/warmstart/problem_family.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace footfall::warmstart;

namespace {

const std::string kExamples = FOOTFALL_EXAMPLES;
const std::string kFixtures = FOOTFALL_FIXTURES;

fs::path Dir() {
  const fs::path d = fs::temp_directory_path() / ("footfall_family_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string Write(const std::string& name, const std::string& text) {
  const fs::path p = Dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

const std::string kHopperGrid = "base: " + kFixtures + R"(/hopper_platform_euler.yaml
name: hop
grid:
  - name: height
    set: {"terrain.boxes[0].height": 0}
    values: [0.2, 0.3]
  - name: distance
    set: {"final.q[0]": 0, "final.contact_x[0][0]": -0.2, "final.contact_x[0][1]": 0.25}
    values: [0.9, 1.0, 1.1]
)";

double PlatformHeight(const cito::ProblemDefinition& p) {
  return p.spec.terrain.Height(2.0);  // well inside the box (x 0.6 .. 3.0)
}

// Expects a FamilyError whose field contains `field` and whose message contains `text`.
void ExpectError(const std::string& family_text, const std::string& field, const std::string& text) {
  const std::string path = Write("bad.yaml", family_text);
  try {
    ExpandFamily(LoadFamilyFile(path));
    ADD_FAILURE() << "no error for:\n" << family_text;
  } catch (const FamilyError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
  }
}

}  // namespace

TEST(ProblemFamily, GridIsTheCartesianProductWithThePathsApplied) {
  const ProblemFamily f = LoadFamilyFile(Write("grid.yaml", kHopperGrid));
  EXPECT_EQ(f.name, "hop");
  const auto problems = ExpandFamily(f);
  ASSERT_EQ(problems.size(), 6u);
  EXPECT_EQ(problems[0].label, "height=0.2,distance=0.9");
  EXPECT_EQ(problems[1].label, "height=0.2,distance=1");  // the last parameter varies fastest
  EXPECT_EQ(problems[5].label, "height=0.3,distance=1.1");
  std::set<std::string> texts;
  for (const auto& fp : problems) {
    const cito::ProblemDefinition p = cito::ParseProblem(fp.problem_yaml, fp.label);
    ASSERT_EQ(fp.values.size(), 2u);
    const double h = fp.values[0].second, d = fp.values[1].second;
    EXPECT_NEAR(PlatformHeight(p), h, 1e-12) << fp.label;
    EXPECT_DOUBLE_EQ(p.spec.q_final[0], d);
    EXPECT_NEAR(p.spec.final_contact_x[0].first, d - 0.2, 1e-12);
    EXPECT_NEAR(p.spec.final_contact_x[0].second, d + 0.25, 1e-12);
    // Everything else is the base problem's.
    EXPECT_EQ(p.spec.steps, 30);
    EXPECT_FALSE(std::isfinite(p.spec.q_final[1]));  // null stays null
    texts.insert(fp.problem_yaml);
  }
  EXPECT_EQ(texts.size(), 6u);
}

TEST(ProblemFamily, SampleIsReproducibleBySeedAndWithinRange) {
  auto family = [](int seed) {
    return "base: " + kExamples + "/ball_throw.yaml\nname: s\nsample: {count: 7, seed: " + std::to_string(seed) +
           "}\nparameters:\n  - {name: x, set: {\"final.q[0]\": 0}, range: [1.5, 2.5]}\n"
           "  - {name: z0, set: {\"initial.q[1]\": 0.1}, range: [0.8, 1.2]}\n";
  };
  const auto a = ExpandFamily(LoadFamilyFile(Write("s1.yaml", family(3))));
  const auto b = ExpandFamily(LoadFamilyFile(Write("s2.yaml", family(3))));
  const auto c = ExpandFamily(LoadFamilyFile(Write("s3.yaml", family(4))));
  ASSERT_EQ(a.size(), 7u);
  ASSERT_EQ(c.size(), 7u);
  int same_as_other_seed = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].problem_yaml, b[i].problem_yaml);
    same_as_other_seed += a[i].label == c[i].label;
    const double x = a[i].values[0].second, z0 = a[i].values[1].second;
    EXPECT_GE(x, 1.5);
    EXPECT_LE(x, 2.5);
    EXPECT_NEAR(x * 1e4, std::round(x * 1e4), 1e-6);  // rounded to 1e-4
    const cito::ProblemDefinition p = cito::ParseProblem(a[i].problem_yaml);
    EXPECT_DOUBLE_EQ(p.spec.q_final[0], x);
    EXPECT_NEAR(p.spec.q_initial[1], z0 + 0.1, 1e-12);
  }
  EXPECT_EQ(same_as_other_seed, 0);
  // The first value of seed 3 from std::mt19937 (fixed by the standard): 1.5 + 2365658986 / 2^32.
  EXPECT_DOUBLE_EQ(a[0].values[0].second, std::round((1.5 + 2365658986.0 / 4294967296.0) * 1e4) / 1e4);
}

TEST(ProblemFamily, RelativeBaseIsResolvedFromTheFamilyFile) {
  const fs::path sub = Dir() / "fam";
  fs::create_directories(sub);
  fs::copy_file(kExamples + "/ball_throw.yaml", Dir() / "ball.yaml", fs::copy_options::overwrite_existing);
  const std::string path = (sub / "f.yaml").string();
  std::ofstream(path) << "base: ../ball.yaml\nname: r\ngrid:\n  - {name: x, set: {\"final.q[0]\": 0}, values: [1, 2]}\n";
  const ProblemFamily f = LoadFamilyFile(path);
  EXPECT_EQ(fs::path(f.base_path), (Dir() / "ball.yaml").lexically_normal());
  EXPECT_EQ(ExpandFamily(f).size(), 2u);
}

TEST(ProblemFamily, SetYamlPathNamesTheMissingSegment) {
  const std::string base = "a: {b: [1, [2, 3]], c: null}\n";
  EXPECT_NE(SetYamlPath(base, "a.b[1][0]", 7.5).find("7.5"), std::string::npos);
  EXPECT_NE(SetYamlPath(base, "a.c", 0.25).find("0.25"), std::string::npos);
  auto message = [&](const std::string& path) {
    try {
      SetYamlPath(base, path, 1.0);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("a.x").find("'a.x' is not in the base problem"), std::string::npos) << message("a.x");
  EXPECT_NE(message("a.b[2]").find("'a.b' has 2 entries"), std::string::npos) << message("a.b[2]");
  EXPECT_NE(message("a.c[0]").find("'a.c' is not a list"), std::string::npos) << message("a.c[0]");
  EXPECT_NE(message("a.b[1]").find("not a number"), std::string::npos) << message("a.b[1]");
  EXPECT_NE(message("a.b[x]").find("bad index"), std::string::npos) << message("a.b[x]");
}

TEST(ProblemFamily, ErrorsNameTheFileAndTheField) {
  const std::string ball = "base: " + kExamples + "/ball_throw.yaml\nname: e\n";
  ExpectError(ball + "grid:\n  - {name: x, set: {\"final.qq[0]\": 0}, values: [1]}\n",
              "grid[0].set[\"final.qq[0]\"]", "'final.qq' is not in the base problem");
  ExpectError(ball + "grid:\n  - {name: x, set: {\"final.q[0]\": 0}, values: [1]}\n"
                     "  - {name: y, set: {\"final.q[5]\": 0}, values: [1]}\n",
              "grid[1].set[\"final.q[5]\"]", "has 2 entries");
  ExpectError(ball + "grid:\n  - {name: x, set: {\"final.q[0]\": 0}, values: [1, abc]}\n", "grid[0].values[1]",
              "must be a number");
  ExpectError(ball + "grid:\n  - {name: x, set: {\"final.q[0]\": 0}, value: [1]}\n", "grid[0].value",
              "unknown field");
  ExpectError(ball + "grid:\n  - {name: x, set: {\"final.q[0]\": 0}, values: [1, 1]}\n", "grid", "share the label");
  ExpectError(ball + "sample: {count: 3}\nparameters:\n  - {name: x, set: {\"final.q[0]\": 0}, values: [1]}\n",
              "parameters[0]", "unknown field");
  ExpectError(ball + "grid: []\nsample: {count: 2}\n", "grid", "exactly one of grid or sample");
  ExpectError(ball + "sample: {count: 0}\nparameters: []\n", "sample.count", "integer");
  ExpectError("name: e\ngrid: []\n", "base", "required");
  ExpectError("base: /nonexistent/p.yaml\nname: e\ngrid: []\n", "base", "cannot read '/nonexistent/p.yaml'");
  ExpectError(ball + "grid: [\n", "line", "YAML syntax error");
  // The library holds the planar models: a quadruped family is refused before any solve.
  ExpectError("base: " + kExamples + "/quadruped_trot.yaml\nname: q\ngrid: []\n", "base",
              "the library holds the planar models only");
  // A value that makes the problem itself invalid: the problem's own field is named too.
  ExpectError(ball + "grid:\n  - {name: n, set: {\"horizon.steps\": 0}, values: [0]}\n", "grid (n=0)",
              "horizon.steps");
  try {
    LoadFamilyFile((Dir() / "missing.yaml").string());
    ADD_FAILURE();
  } catch (const FamilyError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yaml"), std::string::npos);
  }
}
