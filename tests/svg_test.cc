/// @file svg_test.cc
/// @brief Tests of the motion picture (svg.h): well-formed standalone SVG for a synthetic
/// hop of a point ball, and for degenerate plans (empty, all-zero impulses, NaN, wrong sizes).

#include "footfall/cito/pictures/svg.h"

#include <gtest/gtest.h>

#include "footfall/cito/models/bouncing_ball.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>  // getpid

namespace footfall::cito {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kGravity = 9.81;

/// The core's ball (radius 0.05 m, 1 kg): centre q = (x, z), one contact at its lowest point.
constexpr double kBallMass = 1.0;
constexpr double kBallRadius = 0.05;
BouncingBall MakeBall() { return BouncingBall({kBallMass, kBallRadius, kGravity}); }

/// 20 knots: stance (k <= 3), a parabolic flight, stance again (k >= 16; no impulse at the last knot).
Plan HopPlan() {
  Plan p;
  p.model = "ball";
  p.status = "solved";
  p.strategy = "relaxation";
  p.solver = "ipopt";
  p.cost = 1.25;
  p.dt = 0.05;
  p.iterations = 42;
  p.solve_time_s = 0.125;
  p.check.complementarity_violation = 3e-9;
  p.check.dynamics_residual = 2e-10;
  p.check.valid = true;
  const int n = 20;
  const double ta = 0.15, tb = 0.8;
  for (int k = 0; k < n; ++k) {
    Knot kn;
    kn.t = k * p.dt;
    const bool flight = kn.t > ta + 1e-9 && kn.t < tb - 1e-9;
    const double z = kBallRadius + (flight ? 0.5 * kGravity * (kn.t - ta) * (tb - kn.t) : 0.0);
    kn.q = Eigen::Vector2d(0.04 * k, z);
    kn.v = Eigen::Vector2d(0.8, flight ? kGravity * (0.5 * (ta + tb) - kn.t) : 0.0);
    kn.u.resize(0);
    kn.lambda_n = Eigen::VectorXd::Constant(1, flight || k == n - 1 ? 0.0 : kBallMass * kGravity * p.dt);
    if (k == 2) kn.lambda_n[0] += kBallMass * kGravity * 0.5 * (tb - ta);  // take-off push
    kn.lambda_t = Eigen::VectorXd::Zero(1);
    kn.phi = Eigen::VectorXd::Constant(1, z - kBallRadius);
    p.trajectory.push_back(kn);
  }
  return p;
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + what.size())) ++n;
  return n;
}

/// Number of <g> openings (not <glyph> or the like).
int CountGroupOpen(const std::string& s) { return Count(s, "<g ") + Count(s, "<g>"); }

/// A small XML well-formedness check: nested tags balance, entities are the five predefined
/// ones, no stray '<' in text. Returns "" when fine, else what is wrong.
std::string XmlProblem(const std::string& s) {
  std::vector<std::string> stack;
  size_t i = 0;
  int roots = 0;
  while (i < s.size()) {
    if (s[i] == '&') {
      bool ok = false;
      for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"})
        if (s.compare(i, std::strlen(e), e) == 0) ok = true;
      if (!ok) return "bad entity at " + std::to_string(i);
      ++i;
      continue;
    }
    if (s[i] != '<') {
      if (s[i] == '>') return "stray '>' at " + std::to_string(i);
      if (stack.empty() && !std::isspace(static_cast<unsigned char>(s[i])))
        return "text outside the root at " + std::to_string(i);
      ++i;
      continue;
    }
    const size_t end = s.find('>', i);
    if (end == std::string::npos) return "unterminated tag at " + std::to_string(i);
    const std::string tag = s.substr(i + 1, end - i - 1);
    if (tag.find('<') != std::string::npos) return "'<' inside a tag at " + std::to_string(i);
    if (!tag.empty() && (tag[0] == '?' || tag[0] == '!')) {
      i = end + 1;
      continue;
    }
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return "unbalanced </" + name + "> at " + std::to_string(i);
      stack.pop_back();
    } else {
      const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
      if (name.empty()) return "empty tag name at " + std::to_string(i);
      if (stack.empty() && ++roots > 1) return "second root element at " + std::to_string(i);
      if (tag.back() != '/') stack.push_back(name);
      // Quotes balance inside the tag.
      if (Count(tag, "\"") % 2 != 0) return "unbalanced quotes in <" + name + "> at " + std::to_string(i);
    }
    i = end + 1;
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return "no root element";
  return "";
}

/// With FOOTFALL_SVG_DUMP=<dir> set, writes the picture there for a person to look at.
void Dump(const std::string& name, const std::string& svg) {
  if (const char* dir = std::getenv("FOOTFALL_SVG_DUMP")) {
    std::ofstream out(std::filesystem::path(dir) / (name + ".svg"));
    out << svg << "\n";
  }
}

/// Common checks for every picture.
void ExpectWellFormedSvg(const std::string& svg) {
  ASSERT_FALSE(svg.empty());
  EXPECT_EQ(svg.rfind("<svg", 0), 0u) << svg.substr(0, 80);
  ASSERT_GE(svg.size(), 6u);
  EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
  EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_EQ(CountGroupOpen(svg), Count(svg, "</g>"));
  EXPECT_EQ(Count(svg, "<text"), Count(svg, "</text>"));
  EXPECT_EQ(XmlProblem(svg), "");
  std::string lower = svg;
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  EXPECT_EQ(lower.find("nan"), std::string::npos) << lower.substr(lower.find("nan") - std::min<size_t>(lower.find("nan"), 60), 120);
  EXPECT_EQ(lower.find("inf"), std::string::npos);
  // No external resources.
  EXPECT_EQ(svg.find("href"), std::string::npos);
  EXPECT_EQ(svg.find("http://", svg.find("2000/svg") + 8), std::string::npos);
}

TEST(MotionSvg, HopIsWellFormedAndComplete) {
  const BouncingBall ball = MakeBall();
  const Terrain flat;
  const std::string svg = RenderMotionSvg(HopPlan(), ball, flat);
  Dump("hop", svg);
  ExpectWellFormedSvg(svg);
  // Terrain profile, contact path, phi(t) and force(t): at least four polylines.
  EXPECT_GE(Count(svg, "<polyline"), 4);
  EXPECT_NE(svg.find("<polygon"), std::string::npos);  // ground fill
  // Header line with the plan's numbers.
  for (const char* s : {"ball", "solved", "relaxation", "ipopt", "42 iterations", "3e-09", "2e-10", "time (s)",
                        "contact 0", "(m)", "(N)"})
    EXPECT_NE(svg.find(s), std::string::npos) << s;
  // 12 stick frames by default, first and last drawn strong.
  EXPECT_EQ(Count(svg, "stroke-linecap=\"round\" opacity="), 12);
  EXPECT_EQ(Count(svg, "stroke-linecap=\"round\" opacity=\"1\""), 2);
  // Active knots: 0..3 and 16..18 -> seven dots on the ground (plus one in the legend).
  EXPECT_EQ(Count(svg, "<circle"), 7 + 1);
  // Two contact phases, shaded in both plots.
  EXPECT_EQ(Count(svg, "fill-opacity=\"0.14\""), 2 * 2);
  EXPECT_NE(svg.find("width=\"1000\""), std::string::npos);
}

TEST(MotionSvg, OptionsAreHonoured) {
  const BouncingBall ball = MakeBall();
  SvgOptions opt;
  opt.width = 640;
  opt.max_frames = 5;
  opt.title = "hop <test> & \"quotes\"";
  std::string svg = RenderMotionSvg(HopPlan(), ball, Terrain{}, opt);
  ExpectWellFormedSvg(svg);
  EXPECT_NE(svg.find("width=\"640\""), std::string::npos);
  EXPECT_EQ(Count(svg, "stroke-linecap=\"round\" opacity="), 5);
  EXPECT_NE(svg.find("hop &lt;test&gt; &amp; &quot;quotes&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<test>"), std::string::npos);

  opt.max_frames = 0;
  svg = RenderMotionSvg(HopPlan(), ball, Terrain{}, opt);
  ExpectWellFormedSvg(svg);
  EXPECT_EQ(Count(svg, "stroke-linecap=\"round\" opacity="), 0);
  opt.max_frames = 100;  // more than knots: every knot once
  svg = RenderMotionSvg(HopPlan(), ball, Terrain{}, opt);
  EXPECT_EQ(Count(svg, "stroke-linecap=\"round\" opacity="), 20);
}

TEST(MotionSvg, TerrainWithStep) {
  const BouncingBall ball = MakeBall();
  const Terrain steps({{0.3, 0.5, 0.1}, {0.9, 2.0, -0.05}}, 0.01);
  const std::string svg = RenderMotionSvg(HopPlan(), ball, steps);
  Dump("hop_steps", svg);
  ExpectWellFormedSvg(svg);
  EXPECT_GE(Count(svg, "<polyline"), 4);
}

TEST(MotionSvg, EmptyPlanSaysSo) {
  const BouncingBall ball = MakeBall();
  Plan p;
  p.model = "ball & <co>";
  p.status = "error";
  const std::string svg = RenderMotionSvg(p, ball, Terrain{});
  Dump("empty", svg);
  ExpectWellFormedSvg(svg);
  EXPECT_NE(svg.find("empty plan"), std::string::npos);
  EXPECT_NE(svg.find("ball &amp; &lt;co&gt;"), std::string::npos);
  EXPECT_LT(svg.size(), 1500u);
}

TEST(MotionSvg, AllZeroImpulsesHaveNoPhases) {
  const BouncingBall ball = MakeBall();
  Plan p = HopPlan();
  for (auto& k : p.trajectory) k.lambda_n.setZero();
  const std::string svg = RenderMotionSvg(p, ball, Terrain{});
  ExpectWellFormedSvg(svg);
  EXPECT_EQ(Count(svg, "fill-opacity=\"0.14\""), 0);
  EXPECT_EQ(Count(svg, "<circle"), 1);  // the legend only
  EXPECT_NE(svg.find("no contact phase"), std::string::npos);
}

TEST(MotionSvg, NonFiniteEntriesAreSkipped) {
  const BouncingBall ball = MakeBall();
  Plan p = HopPlan();
  p.cost = kNaN;
  p.dt = kNaN;
  p.solve_time_s = std::numeric_limits<double>::infinity();
  p.check.dynamics_residual = kNaN;
  p.trajectory[5].q[1] = kNaN;
  p.trajectory[6].t = kNaN;
  p.trajectory[7].phi[0] = kNaN;
  p.trajectory[1].lambda_n[0] = kNaN;
  p.trajectory[17].lambda_n[0] = std::numeric_limits<double>::infinity();
  p.trajectory[9].phi.resize(0);  // recomputed from q
  const std::string svg = RenderMotionSvg(p, ball, Terrain{});
  Dump("hop_nonfinite", svg);
  ExpectWellFormedSvg(svg);
  EXPECT_GE(Count(svg, "<polyline"), 4);
  EXPECT_NE(svg.find("n/a"), std::string::npos);
}

TEST(MotionSvg, DegenerateShapesDoNotCrash) {
  const BouncingBall ball = MakeBall();
  // Sizes that do not match the model, and a single knot.
  Plan p = HopPlan();
  for (auto& k : p.trajectory) {
    k.q = Eigen::VectorXd::Zero(3);
    k.lambda_n.resize(0);
    k.phi.resize(0);
  }
  ExpectWellFormedSvg(RenderMotionSvg(p, ball, Terrain{}));

  Plan one = HopPlan();
  one.trajectory.resize(1);
  ExpectWellFormedSvg(RenderMotionSvg(one, ball, Terrain{}));

  // All knots at the same time and place; zero dt; nonsense terrain width.
  Plan still = HopPlan();
  still.dt = 0.0;
  for (auto& k : still.trajectory) {
    k.t = 0.0;
    k.q = Eigen::Vector2d(0.0, kBallRadius);
  }
  const std::string still_svg = RenderMotionSvg(still, ball, Terrain({{-1, 1, 0.2}}, 0.0));
  Dump("still", still_svg);
  ExpectWellFormedSvg(still_svg);

  SvgOptions tiny;
  tiny.width = 10;
  tiny.max_frames = -3;
  ExpectWellFormedSvg(RenderMotionSvg(HopPlan(), ball, Terrain{}, tiny));
}

TEST(MotionSvg, WriteIsAtomicAndNamesTheFileOnError) {
  const BouncingBall ball = MakeBall();
  const auto path = std::filesystem::temp_directory_path() /
                    ("footfall_svg_test_" + std::to_string(::getpid()) + ".svg");
  WriteMotionSvg(HopPlan(), ball, Terrain{}, path.string());
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), RenderMotionSvg(HopPlan(), ball, Terrain{}) + "\n");
  std::filesystem::remove(path);

  const std::string bad = (std::filesystem::temp_directory_path() / "footfall_no_such_dir" / "m.svg").string();
  try {
    WriteMotionSvg(HopPlan(), ball, Terrain{}, SvgOptions{}, bad);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace footfall::cito
