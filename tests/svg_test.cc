/// @file svg_test.cc
/// @brief Tests of the motion picture (svg.h): well-formed standalone SVG for a synthetic
/// hop of a point ball, and for degenerate plans (empty, all-zero impulses, NaN, wrong sizes).

#include "footfall/cito/pictures/svg.h"

#include <gtest/gtest.h>

#include "footfall/cito/models/bouncing_ball.h"

#include <cctype>
#include <cstdio>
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
  // Active steps: 0..3 and 16..18 -> seven contact markers.
  EXPECT_EQ(Count(svg, "class=\"footfall-contact-marker\""), 7);
  // Two contact phases, shaded in all four time plots.
  EXPECT_EQ(Count(svg, "class=\"footfall-contact-phase\""), 2 * 4);
  EXPECT_EQ(Count(svg, "fill-opacity=\"0.14\""), 2 * 4);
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
  EXPECT_EQ(Count(svg, "footfall-contact-marker"), 0);
  EXPECT_EQ(Count(svg, "footfall-force-arrows"), 0);
  EXPECT_EQ(Count(svg, "footfall-sliding\""), 0);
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

/// One knot of a ball plan: centre (x, z), velocity (vx, vz), normal impulse ln over the step
/// that starts here (and no friction).
Knot BallKnot(double t, double x, double z, double vx, double vz, double ln, double lt = 0.0) {
  Knot kn;
  kn.t = t;
  kn.q = Eigen::Vector2d(x, z);
  kn.v = Eigen::Vector2d(vx, vz);
  kn.u.resize(0);
  kn.lambda_n = Eigen::VectorXd::Constant(1, ln);
  kn.lambda_t = Eigen::VectorXd::Constant(1, lt);
  kn.phi = Eigen::VectorXd::Constant(1, z - kBallRadius);
  return kn;
}

Plan BallPlan(std::vector<Knot> knots) {
  Plan p;
  p.model = "ball";
  p.status = "solved";
  p.dt = 0.05;
  p.trajectory = std::move(knots);
  return p;
}

/// A ball resting on flat ground for 10 knots, moving at vx (0: sticking; 0.5 m/s: sliding).
Plan RestingPlan(double vx) {
  std::vector<Knot> knots;
  const double dt = 0.05, w = kBallMass * kGravity * dt;
  for (int k = 0; k < 10; ++k) knots.push_back(BallKnot(k * dt, vx * k * dt, kBallRadius, vx, 0.0, k < 9 ? w : 0.0));
  return BallPlan(knots);
}

/// The scene's world-to-pixel map from <desc id="footfall-scene-map">.
struct SceneMap {
  double ax = 0, s = 0, bz = 0;
  Eigen::Vector2d World(double px, double py) const { return {(px - ax) / s, (bz - py) / s}; }
};
SceneMap ReadSceneMap(const std::string& svg) {
  SceneMap m;
  const size_t at = svg.find("<desc id=\"footfall-scene-map\">");
  EXPECT_NE(at, std::string::npos);
  if (at == std::string::npos) return m;
  double s2 = 0;
  const int got = std::sscanf(svg.c_str() + at + std::strlen("<desc id=\"footfall-scene-map\">"),
                              "x_px = %lf + %lf x; y_px = %lf - %lf z", &m.ax, &m.s, &m.bz, &s2);
  EXPECT_EQ(got, 4);
  EXPECT_EQ(m.s, s2);
  return m;
}

/// The (cx, cy) of every element with this class, in order.
std::vector<Eigen::Vector2d> CirclesOfClass(const std::string& svg, const std::string& cls) {
  std::vector<Eigen::Vector2d> out;
  const std::string key = "class=\"" + cls + "\" cx=\"";
  for (size_t i = svg.find(key); i != std::string::npos; i = svg.find(key, i + 1)) {
    double cx = 0, cy = 0;
    if (std::sscanf(svg.c_str() + i + key.size(), "%lf\" cy=\"%lf", &cx, &cy) == 2) out.emplace_back(cx, cy);
  }
  return out;
}

TEST(MotionSvg, ContactIsDrawnWhereTheImpulseActs) {
  // A ball landing: knot 0 is 0.3 m above the ground, knot 1 on it; the landing impulse of
  // step 0 -> 1 acts at q_1, its contact point (0.1, 0), not below q_0 at x = 0.
  const BouncingBall ball = MakeBall();
  const double w = kBallMass * kGravity * 0.05;
  Plan landing = BallPlan({BallKnot(0.0, 0.0, 0.35, 2.0, -6.0, 0.3), BallKnot(0.05, 0.1, kBallRadius, 0.0, 0.0, w),
                           BallKnot(0.1, 0.1, kBallRadius, 0.0, 0.0, w), BallKnot(0.15, 0.1, kBallRadius, 0.0, 0.0, 0.0)});
  for (bool with_plan_fields : {false, true}) {
    if (with_plan_fields)
      for (size_t k = 0; k + 1 < landing.trajectory.size(); ++k) {
        Knot& kn = landing.trajectory[k];
        kn.contact_point = {Eigen::Vector2d(0.1, 0.0)};
        kn.contact_normal = {Eigen::Vector2d(0.0, 1.0)};
        kn.contact_impulse = {Eigen::Vector2d(0.0, kn.lambda_n[0])};
      }
    const std::string svg = RenderMotionSvg(landing, ball, Terrain{});
    Dump(with_plan_fields ? "landing_fields" : "landing", svg);
    ExpectWellFormedSvg(svg);
    const SceneMap map = ReadSceneMap(svg);
    const auto markers = CirclesOfClass(svg, "footfall-contact-marker");
    ASSERT_EQ(markers.size(), 3u);
    const Eigen::Vector2d first = map.World(markers[0].x(), markers[0].y());
    EXPECT_NEAR(first.x(), 0.1, 0.01) << "marker of step 0 must be at knot 1's contact point";
    EXPECT_NEAR(first.y(), 0.0, 0.01);
    // One force arrow per active step, the landing's pointing up.
    EXPECT_NE(svg.find("class=\"footfall-force-arrows\""), std::string::npos);
    EXPECT_NE(svg.find("plotted at t_{k+1}"), std::string::npos);
  }
  // The plan's contact_point is used when present: a different (made-up) point moves the marker.
  landing.trajectory[0].contact_point = {Eigen::Vector2d(0.2, 0.0)};
  const std::string svg = RenderMotionSvg(landing, ball, Terrain{});
  const SceneMap map = ReadSceneMap(svg);
  const auto markers = CirclesOfClass(svg, "footfall-contact-marker");
  ASSERT_EQ(markers.size(), 3u);
  EXPECT_NEAR(map.World(markers[0].x(), markers[0].y()).x(), 0.2, 0.01);
}

TEST(MotionSvg, FrictionPanelWarnsOfSliding) {
  const BouncingBall ball = MakeBall();
  SvgOptions opt;
  opt.mu = 0.7;
  const std::string sliding = RenderMotionSvg(RestingPlan(0.5), ball, Terrain{}, opt);
  Dump("sliding", sliding);
  ExpectWellFormedSvg(sliding);
  EXPECT_EQ(Count(sliding, "class=\"footfall-sliding\""), 9);  // every step in contact
  EXPECT_NE(sliding.find("footfall-sliding-warning"), std::string::npos);
  EXPECT_GE(Count(sliding, "class=\"footfall-friction-limit\""), 2);  // +- mu lambda_n / dt
  EXPECT_GE(Count(sliding, "class=\"footfall-friction-force\""), 1);
  EXPECT_GE(Count(sliding, "class=\"footfall-slip-in-contact\""), 1);
  EXPECT_NE(sliding.find("\xce\xbc = 0.7"), std::string::npos);

  const std::string sticking = RenderMotionSvg(RestingPlan(0.0), ball, Terrain{}, opt);
  Dump("sticking", sticking);
  ExpectWellFormedSvg(sticking);
  EXPECT_EQ(Count(sticking, "class=\"footfall-sliding\""), 0);
  EXPECT_EQ(sticking.find("footfall-sliding-warning"), std::string::npos);
  EXPECT_NE(sticking.find("no sliding in contact"), std::string::npos);

  // Without mu, no envelope, and the caption says why.
  const std::string no_mu = RenderMotionSvg(RestingPlan(0.5), ball, Terrain{});
  ExpectWellFormedSvg(no_mu);
  EXPECT_EQ(Count(no_mu, "footfall-friction-limit"), 0);
  EXPECT_NE(no_mu.find("not given"), std::string::npos);
}

TEST(MotionSvg, SweptPointsInsideTheTerrainAreRed) {
  const BouncingBall ball = MakeBall();
  // Two knots in flight either side of a box: q linear between them cuts through it.
  const Plan cut = BallPlan({BallKnot(0.0, 0.0, 0.25, 8.0, 0.0, 0.0), BallKnot(0.05, 0.4, 0.25, 8.0, 0.0, 0.0)});
  const Terrain wall({{0.15, 0.25, 0.35}}, 0.01);
  const std::string svg = RenderMotionSvg(cut, ball, wall);
  Dump("swept_cut", svg);
  ExpectWellFormedSvg(svg);
  EXPECT_EQ(Count(svg, "class=\"footfall-swept-inside\""), 1);
  EXPECT_NE(svg.find("stroke=\"#d00000\" stroke-width=\"4.4\""), std::string::npos);

  // A lower box: the swept path passes 3 cm above it (near, not inside).
  const Terrain low({{0.15, 0.25, 0.17}}, 0.01);
  const std::string near = RenderMotionSvg(cut, ball, low);
  ExpectWellFormedSvg(near);
  EXPECT_EQ(Count(near, "footfall-swept-inside"), 0);
  EXPECT_EQ(Count(near, "class=\"footfall-swept-near\""), 1);

  // Far from the terrain: neither.
  const std::string clean = RenderMotionSvg(cut, ball, Terrain({{0.15, 0.25, 0.05}}, 0.01));
  ExpectWellFormedSvg(clean);
  EXPECT_EQ(Count(clean, "footfall-swept-inside"), 0);
  EXPECT_EQ(Count(clean, "footfall-swept-near"), 0);
  // A resting contact (phi = 0 exactly) is near, not inside.
  const std::string rest = RenderMotionSvg(RestingPlan(0.0), ball, Terrain{});
  EXPECT_EQ(Count(rest, "footfall-swept-inside"), 0);
  EXPECT_EQ(Count(rest, "class=\"footfall-swept-near\""), 1);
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
