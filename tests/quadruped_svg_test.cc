/// @file quadruped_svg_test.cc
/// @brief Tests of the quadruped's picture (quadruped_svg.h) on a small solved plan: well-formed
/// standalone SVG, one timeline row per foot with the plan's stances, the top view's footholds
/// where the plan's feet are (read back through the picture's world-to-pixel map), one scale
/// for both views, the terrain's boxes; and degenerate plans (no knots, NaN, sizes that do not
/// fit) still drawn.

#include "footfall/cito/pictures/quadruped_svg.h"

#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>  // the timeline bars
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>  // getpid

#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"

namespace footfall::cito {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kFeet = SingleRigidBodyQuadruped::kFeet;
constexpr char kProblem[] =
    "model: quadruped\nhorizon: {steps: 16, dt: 0.05}\ninitial: {base: [0, 0, 0.45]}\nfinal: {base: [0.2, 0, "
    "0.45]}\n";

struct Solved {
  ProblemDefinition problem;
  Plan plan;
};

/// The 0.2 m walk, solved once for every test (about 1.5 s).
const Solved& Small() {
  static const Solved s = [] {
    Solved r{ParseProblem(kProblem, "small"), {}};
    r.plan = SolveCito(r.problem);
    return r;
  }();
  return s;
}

const QuadrupedSpec& Spec() { return *Small().problem.quadruped; }

/// With FOOTFALL_SVG_DUMP=<dir> set, writes the picture there for a person to look at.
void Dump(const std::string& name, const std::string& svg) {
  if (const char* dir = std::getenv("FOOTFALL_SVG_DUMP")) std::ofstream(std::filesystem::path(dir) / (name + ".svg")) << svg;
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + what.size())) ++n;
  return n;
}

/// Tags balance and nest, attribute values are quoted, text and values hold no '<' or '>' and
/// only the five XML entities, one root element. "" when fine, else what is wrong.
std::string MarkupError(const std::string& svg) {
  auto entities_ok = [](const std::string& text) {
    for (size_t a = text.find('&'); a != std::string::npos; a = text.find('&', a + 1)) {
      const size_t semi = text.find(';', a);
      const std::string name = semi == std::string::npos ? "" : text.substr(a + 1, semi - a - 1);
      if (name != "amp" && name != "lt" && name != "gt" && name != "quot" && name != "apos") return false;
    }
    return text.find('>') == std::string::npos;
  };
  std::vector<std::string> open;
  int roots = 0;
  size_t at = 0;
  while (at < svg.size()) {
    const size_t lt = svg.find('<', at);
    const std::string text = svg.substr(at, lt == std::string::npos ? std::string::npos : lt - at);
    if (!entities_ok(text)) return "bad text at " + std::to_string(at) + ": " + text.substr(0, 80);
    if (open.empty() && text.find_first_not_of(" \n") != std::string::npos) return "text outside the root at " + std::to_string(at);
    if (lt == std::string::npos) break;
    // The tag: a name, then name="value" pairs, then "/" or nothing.
    size_t c = lt + 1;
    const bool closing = svg[c] == '/';
    c += closing;
    const size_t name_end = svg.find_first_of(" \n/>", c);
    if (name_end == std::string::npos || name_end == c) return "a tag without a name at " + std::to_string(lt);
    const std::string name = svg.substr(c, name_end - c);
    c = name_end;
    bool self_closing = false;
    for (;;) {
      c = svg.find_first_not_of(" \n", c);
      if (c == std::string::npos) return "<" + name + "> not closed";
      if (svg[c] == '>') break;
      if (svg.compare(c, 2, "/>") == 0) {
        self_closing = true;
        ++c;
        break;
      }
      const size_t eq = svg.find('=', c);
      if (closing || eq == std::string::npos || svg[eq + 1] != '"' || svg.find_first_of(" <>", c) < eq)
        return "a bad attribute in <" + name + "> at " + std::to_string(c);
      const size_t quote = svg.find('"', eq + 2);
      if (quote == std::string::npos) return "an unterminated value in <" + name + ">";
      const std::string value = svg.substr(eq + 2, quote - eq - 2);
      if (value.find('<') != std::string::npos || !entities_ok(value)) return "a bad value in <" + name + ">: " + value.substr(0, 80);
      c = quote + 1;
    }
    if (closing) {
      if (open.empty() || open.back() != name) return "</" + name + "> closes nothing open at " + std::to_string(lt);
      open.pop_back();
    } else {
      if (open.empty() && ++roots > 1) return "a second root <" + name + ">";
      if (!self_closing) open.push_back(name);
    }
    at = c + 1;
  }
  if (!open.empty()) return "<" + open.back() + "> left open";
  return roots == 1 ? "" : "no root";
}

void ExpectValidSvg(const std::string& svg) {
  ASSERT_FALSE(svg.empty());
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << svg.substr(0, 80);
  EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
  EXPECT_EQ(MarkupError(svg), "");
  std::string lower = svg;
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* bad : {"nan", "inf"}) {
    const size_t at = lower.find(bad);
    EXPECT_EQ(at, std::string::npos) << bad << " in: " << (at == std::string::npos ? "" : svg.substr(at < 60 ? 0 : at - 60, 120));
  }
  EXPECT_EQ(svg.find("href"), std::string::npos);  // standalone
}

/// A world view's map from its <desc id="...">: x_px = a + s x; y_px = b - s v.
struct Map {
  double a = kNaN, s = kNaN, b = kNaN, s2 = kNaN;
  double X(double px) const { return (px - a) / s; }
  double V(double py) const { return (b - py) / s2; }
};

Map ReadMap(const std::string& svg, const std::string& id, char vertical) {
  Map m;
  const std::string open = "<desc id=\"" + id + "\">";
  const size_t at = svg.find(open);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no " << id;
    return m;
  }
  const std::string text = svg.substr(at + open.size(), svg.find("</desc>", at) - at - open.size());
  const std::string format = std::string("x_px = %lf + %lf x; y_px = %lf - %lf ") + vertical;
  EXPECT_EQ(std::sscanf(text.c_str(), format.c_str(), &m.a, &m.s, &m.b, &m.s2), 4) << text;
  return m;
}

/// The value of attribute `name` of the element whose id is `id` (NaN if there is none).
double Attribute(const std::string& svg, const std::string& id, const std::string& name) {
  const size_t at = svg.find("id=\"" + id + "\"");
  if (at == std::string::npos) return kNaN;
  const size_t start = svg.rfind('<', at), end = svg.find('>', at);
  const std::string tag = svg.substr(start, end - start);
  const size_t a = tag.find(" " + name + "=\"");
  return a == std::string::npos ? kNaN : std::atof(tag.c_str() + a + name.size() + 3);
}

/// The stances of foot i in the plan: runs of steps where lambda_n > 1e-3 m g dt.
std::vector<std::array<int, 2>> Stances(const Plan& plan, const QuadrupedSpec& spec, int i) {
  const double threshold = 1e-3 * spec.robot.mass * 9.81 * plan.dt;
  std::vector<std::array<int, 2>> runs;
  for (size_t k = 0; k + 1 < plan.trajectory.size(); ++k) {
    const int step = static_cast<int>(k);
    if (!(plan.trajectory[k].lambda_n[i] > threshold)) continue;
    if (!runs.empty() && runs.back()[1] == step - 1)
      runs.back()[1] = step;
    else
      runs.push_back({step, step});
  }
  return runs;
}

/// The text between the opening tag containing `marker` and its </g>.
std::string Group(const std::string& svg, const std::string& marker) {
  const size_t at = svg.find(marker);
  if (at == std::string::npos) return "";
  return svg.substr(at, svg.find("</g>", at) - at);
}

TEST(QuadrupedSvg, SmallPlanIsWellFormedWithItsHeaderAndPanels) {
  const Plan& plan = Small().plan;
  ASSERT_TRUE(plan.status == "solved" || plan.status == "acceptable") << plan.status << ": " << plan.message;
  ASSERT_EQ(plan.trajectory.size(), 17u);
  const std::string svg = RenderQuadrupedMotionSvg(plan, Spec());
  Dump("quadruped_small", svg);
  ExpectValidSvg(svg);
  for (const char* s : {"quadruped: ", "model quadruped", "strategy", "iterations", "solve time", "complementarity residual",
                        "dynamics residual", "kinematic violation", "stance slip", "side view", "top view",
                        "contact timeline", "time (s)", "\xce\xbc = 0.8"})
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  EXPECT_NE(svg.find(plan.check.valid ? ">valid</tspan>" : ">not valid</tspan>"), std::string::npos);
  EXPECT_NE(svg.find("width=\"1000\""), std::string::npos);
  // Base paths in both views, every foot's path in both, a normal force, a friction force and
  // its cone limit per foot.
  EXPECT_EQ(Count(svg, "class=\"footfall-base-path\""), 2);
  EXPECT_EQ(Count(svg, "class=\"footfall-foot-path\""), kFeet);
  EXPECT_EQ(Count(svg, "class=\"footfall-swing-path\""), kFeet);
  EXPECT_EQ(Count(svg, "class=\"footfall-normal-force\""), kFeet);
  EXPECT_EQ(Count(svg, "class=\"footfall-friction-force\""), kFeet);
  EXPECT_EQ(Count(svg, "class=\"footfall-friction-limit\""), kFeet);
  // The body at ceil(12 / 2) knots, in both views.
  EXPECT_EQ(Count(svg, "class=\"footfall-body\""), 2 * 6);
  EXPECT_GT(Count(svg, "class=\"footfall-impulse-marker\""), 0);
  EXPECT_NE(svg.find("class=\"footfall-force-arrows\""), std::string::npos);
}

TEST(QuadrupedSvg, OneTimelineRowPerFootWithThePlansStances) {
  const Plan& plan = Small().plan;
  const std::string svg = RenderQuadrupedMotionSvg(plan, Spec());
  EXPECT_EQ(Count(svg, "class=\"footfall-timeline-row\""), kFeet);
  const Map time = [&] {
    Map m;
    const size_t at = svg.find("<desc id=\"footfall-time-map\">");
    EXPECT_NE(at, std::string::npos);
    EXPECT_EQ(std::sscanf(svg.c_str() + at, "<desc id=\"footfall-time-map\">x_px = %lf + %lf t", &m.a, &m.s), 2);
    return m;
  }();
  int stances = 0, moved = 0;
  for (int i = 0; i < kFeet; ++i) {
    const std::string& name = Spec().robot.foot_names[i];
    const std::string row = Group(svg, "id=\"footfall-timeline-" + name + "\"");
    ASSERT_FALSE(row.empty()) << name;
    const auto runs = Stances(plan, Spec(), i);
    EXPECT_EQ(Count(row, "class=\"footfall-stance\""), static_cast<int>(runs.size())) << name;
    stances += static_cast<int>(runs.size());
    moved += runs.size() >= 2;
    // Each stance's bar starts at t_first and ends at t_{last+1}.
    const std::regex bar(R"re(class="footfall-stance" x="([0-9.]+)" y="[0-9.]+" width="([0-9.]+)")re");
    size_t r = 0;
    for (std::sregex_iterator it(row.begin(), row.end(), bar), end; it != end && r < runs.size(); ++it, ++r) {
      const double x = std::stod((*it)[1]), w = std::stod((*it)[2]);
      EXPECT_NEAR(time.X(x), plan.trajectory[runs[r][0]].t, 1.0 / time.s) << name << " stance " << r;
      EXPECT_NEAR(time.X(x + w), plan.trajectory[runs[r][1] + 1].t, 1.0 / time.s) << name << " stance " << r;
    }
  }
  // 0.2 m is beyond a foot's kinematic box (0.15 m): some foot steps, so its row has a gap.
  EXPECT_GT(moved, 0);
  EXPECT_EQ(Count(svg, "class=\"footfall-stance\""), stances);
}

TEST(QuadrupedSvg, FootholdsAreWhereThePlansFeetAreOnOneScale) {
  const Plan& plan = Small().plan;
  const std::string svg = RenderQuadrupedMotionSvg(plan, Spec());
  const Map top = ReadMap(svg, "footfall-top-map", 'y');
  const Map side = ReadMap(svg, "footfall-side-map", 'z');
  // Equal scale in each view, and the same x map for both (the views line up).
  EXPECT_DOUBLE_EQ(top.s, top.s2);
  EXPECT_DOUBLE_EQ(side.s, side.s2);
  EXPECT_DOUBLE_EQ(top.s, side.s);
  EXPECT_DOUBLE_EQ(top.a, side.a);
  ASSERT_GT(top.s, 0.0);
  int footholds = 0;
  for (int i = 0; i < kFeet; ++i) {
    const std::string& name = Spec().robot.foot_names[i];
    for (const auto& run : Stances(plan, Spec(), i)) {
      const std::string id = "footfall-foothold-" + name + "-" + std::to_string(run[0]);
      const double cx = Attribute(svg, id, "cx"), cy = Attribute(svg, id, "cy");
      ASSERT_TRUE(std::isfinite(cx) && std::isfinite(cy)) << id;
      const Eigen::VectorXd& q = plan.trajectory[run[0] + 1].q;  // the impulse of step k acts at knot k + 1
      EXPECT_NEAR(top.X(cx), q[6 + 3 * i], 1.0 / top.s) << id;
      EXPECT_NEAR(top.V(cy), q[7 + 3 * i], 1.0 / top.s) << id;
      ++footholds;
    }
  }
  EXPECT_EQ(Count(svg, "class=\"footfall-foothold\""), footholds);
  EXPECT_GE(footholds, kFeet);
  // The start's feet, under the nominal positions, are inside the top view.
  const double x0 = top.a + top.s * plan.trajectory[0].q[6];
  EXPECT_GT(x0, 0.0);
  EXPECT_LT(x0, 1000.0);
}

TEST(QuadrupedSvg, TerrainBoxesInBothViewsAndStonesWithoutGround) {
  QuadrupedSpec spec = Spec();
  spec.terrain = Terrain3d({{-0.6, 0.1, -0.5, 0.5, 0.0}, {0.1, 0.7, -0.5, 0.5, 0.0}, {5.0, 6.0, -1, 1, 0.3}}, 0.01,
                           /*ground=*/false);
  const std::string svg = RenderQuadrupedMotionSvg(Small().plan, spec);
  Dump("quadruped_stones", svg);
  ExpectValidSvg(svg);
  // The two stones in view, once in each view; the far one is left out.
  EXPECT_EQ(Count(svg, "class=\"footfall-terrain-box\""), 2 * 2);
  EXPECT_NE(svg.find("no ground"), std::string::npos);
}

TEST(QuadrupedSvg, DegeneratePlansStillGiveAPicture) {
  const QuadrupedSpec& spec = Spec();
  Plan empty = Small().plan;
  empty.trajectory.clear();
  const std::string none = RenderQuadrupedMotionSvg(empty, spec);
  ExpectValidSvg(none);
  EXPECT_NE(none.find("empty plan"), std::string::npos);

  Plan nan = Small().plan;
  nan.trajectory[3].q[0] = kNaN;                          // a base position
  nan.trajectory[5].q.setConstant(kNaN);                  // a whole knot
  nan.trajectory[6].q[9] = std::numeric_limits<double>::infinity();  // a foot
  nan.trajectory[2].lambda_n[1] = kNaN;
  nan.trajectory[4].contact_impulse[0][2] = kNaN;
  nan.trajectory[7].t = kNaN;
  nan.cost = kNaN;
  nan.solve_time_s = -std::numeric_limits<double>::infinity();
  nan.check.stance_slip = kNaN;
  const std::string with_nan = RenderQuadrupedMotionSvg(nan, spec);
  Dump("quadruped_nan", with_nan);
  ExpectValidSvg(with_nan);
  EXPECT_EQ(Count(with_nan, "class=\"footfall-timeline-row\""), kFeet);

  Plan misfit = Small().plan;  // sizes that do not fit the layout
  misfit.trajectory[1].q.resize(5);
  misfit.trajectory[2].lambda_n.resize(2);
  misfit.trajectory[3].contact_point.resize(1);
  misfit.trajectory[4].contact_impulse[0].resize(2);
  misfit.trajectory[5].lambda_t.resize(0);
  misfit.dt = 0.0;
  ExpectValidSvg(RenderQuadrupedMotionSvg(misfit, spec));

  Plan all_nan = Small().plan;
  for (Knot& k : all_nan.trajectory) {
    k.t = kNaN;
    k.q.setConstant(kNaN);
    k.lambda_n.setConstant(kNaN);
    k.lambda_t.setConstant(kNaN);
  }
  all_nan.dt = kNaN;
  ExpectValidSvg(RenderQuadrupedMotionSvg(all_nan, spec));

  Plan one = Small().plan;
  one.trajectory.resize(1);
  ExpectValidSvg(RenderQuadrupedMotionSvg(one, spec));

  Plan bare;  // nothing but sizes of zero
  bare.trajectory.resize(3);
  ExpectValidSvg(RenderQuadrupedMotionSvg(bare, spec));

  SvgOptions odd;
  odd.width = 10;  // at least 320 is used
  odd.max_frames = 0;
  odd.title = "walk <0.2 m> & \"more\"";
  const std::string narrow = RenderQuadrupedMotionSvg(Small().plan, spec, odd);
  ExpectValidSvg(narrow);
  EXPECT_NE(narrow.find("width=\"320\""), std::string::npos);
  EXPECT_NE(narrow.find("walk &lt;0.2 m&gt; &amp; &quot;more&quot;"), std::string::npos);
  EXPECT_EQ(Count(narrow, "class=\"footfall-body\""), 0);
}

TEST(QuadrupedSvg, WriteIsAtomicAndNamesTheFileOnError) {
  const auto dir = std::filesystem::temp_directory_path() / ("quadruped_svg_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "walk.svg").string();
  WriteQuadrupedMotionSvg(Small().plan, Spec(), SvgOptions{}, path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), RenderQuadrupedMotionSvg(Small().plan, Spec()) + "\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const std::string bad = (dir / "missing" / "walk.svg").string();
  try {
    WriteQuadrupedMotionSvg(Small().plan, Spec(), SvgOptions{}, bad);
    ADD_FAILURE() << "no error for " << bad;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace footfall::cito
