/// @file quadruped_svg.cc
/// @brief The quadruped's picture (quadruped_svg.h): side and top views of the base and the
/// feet on one world scale, a contact timeline per foot and the forces per foot against time.
///
/// The plan is read in plan.json's layout (quadruped_plan.h) entry by entry, not through
/// QuadrupedKnotsOf (which rejects what does not fit): a knot whose q is not 18 numbers has no
/// pose, a non-finite entry is left out, and every number reaches the text through
/// svg_canvas.h's Coord() or Text().

#include "footfall/cito/pictures/quadruped_svg.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "footfall/cito/models/so3.h"
#include "footfall/cito/plan/quadruped_plan.h"
#include "svg_canvas.h"

namespace footfall::cito {
namespace {

using namespace svg_canvas;  // NOLINT(google-build-using-namespace): the shared primitives

constexpr int kFeet = SingleRigidBodyQuadruped::kFeet;
constexpr double kGravity = 9.81;
/// A foot pushes over a step when lambda_n exceeds this fraction of m g dt (the referee's and
/// CheckQuadrupedPlan's threshold, QuadrupedTolerances::contact_impulse).
constexpr double kPushingFraction = 1e-3;
/// Half the body's thickness in the side view (m): a slab through the base.
constexpr double kBodyHalfHeight = 0.05;

using V3 = Eigen::Vector3d;
using V2 = Eigen::Vector2d;
const V3 kNaN3(kNaN, kNaN, kNaN);
const V2 kNaN2(kNaN, kNaN);

/// One knot as far as it fits the layout; NaN where it does not.
struct QKnot {
  double t = kNaN;
  V3 r = kNaN3, theta = kNaN3;
  std::array<V3, kFeet> feet{kNaN3, kNaN3, kNaN3, kNaN3};
  // Step k -> k+1.
  std::array<V3, kFeet> impulse{kNaN3, kNaN3, kNaN3, kNaN3};  ///< world, N s
  std::array<V3, kFeet> point{kNaN3, kNaN3, kNaN3, kNaN3};    ///< where it acts (the foot at k+1)
  std::array<double, kFeet> lambda_n{kNaN, kNaN, kNaN, kNaN}, lambda_t{kNaN, kNaN, kNaN, kNaN};
  bool pose() const { return r.allFinite() && theta.allFinite(); }
};

V3 Finite3(const Eigen::VectorXd& v, Eigen::Index at) {
  if (v.size() < at + 3) return kNaN3;
  const V3 p = v.segment<3>(at);
  return p.allFinite() ? p : kNaN3;
}

double Entry(const Eigen::VectorXd& v, int i) { return i < v.size() && Finite(v[i]) ? v[i] : kNaN; }

std::vector<QKnot> ReadKnots(const Plan& plan) {
  std::vector<QKnot> knots(plan.trajectory.size());
  for (size_t k = 0; k < knots.size(); ++k) {
    const Knot& kn = plan.trajectory[k];
    QKnot& a = knots[k];
    a.t = Finite(kn.t) ? kn.t : kNaN;
    if (kn.q.size() == kQuadrupedCoordinates) {
      a.r = Finite3(kn.q, 0);
      a.theta = Finite3(kn.q, 3);
      for (int i = 0; i < kFeet; ++i) a.feet[i] = Finite3(kn.q, 6 + 3 * i);
    }
    for (int i = 0; i < kFeet; ++i) {
      a.lambda_n[i] = Entry(kn.lambda_n, i);
      a.lambda_t[i] = Entry(kn.lambda_t, i);
      if (kn.contact_impulse.size() == kFeet) a.impulse[i] = Finite3(kn.contact_impulse[i], 0);
      if (kn.contact_point.size() == kFeet) a.point[i] = Finite3(kn.contact_point[i], 0);
    }
  }
  for (size_t k = 0; k + 1 < knots.size(); ++k)
    for (int i = 0; i < kFeet; ++i)
      if (!knots[k].point[i].allFinite()) knots[k].point[i] = knots[k + 1].feet[i];
  return knots;
}

/// Exp(theta), or NaN when it is not finite.
Eigen::Matrix3d Rotation(const V3& theta) {
  if (!theta.allFinite()) return Eigen::Matrix3d::Constant(kNaN);
  return so3::Exp<double>(theta);
}

/// A stance: the steps first..last over which a foot pushes.
struct Stance {
  int first, last;
};

/// Line width of foot i's curves, widest first: feet that move together (a bound's pair, a
/// trot's diagonal) coincide, and each stays visible around the next one drawn over it.
std::string FootWidth(int i, double scale = 1.0) {
  static constexpr std::array<double, kFeet> kWidths = {3.0, 2.1, 1.4, 0.9};
  return Fixed(scale * kWidths[static_cast<size_t>(i) % kFeet], 2);
}

/// Appends a closed polygon through the points when all are finite.
void Polygon(std::string& out, const std::vector<V2>& pts, const std::string& attrs) {
  std::string d;
  for (const V2& p : pts) {
    if (!Finite(p)) return;
    d += Coord(p.x()) + "," + Coord(p.y()) + " ";
  }
  if (pts.size() >= 3) out += "<polygon points=\"" + d.substr(0, d.size() - 1) + "\" " + attrs + "/>\n";
}

/// Time ticks along the bottom of a band of rows, labelled, with faint grid lines across it.
void TimeTicks(std::string& out, const TimeAxis& ax, double top, double height) {
  out += "<g font-size=\"11\" fill=\"#333333\">\n";
  const Ticks tt = NiceTicks(ax.t0, ax.t1, 8);
  for (double t : tt.values) {
    const double x = ax.X(t);
    Line(out, x, top, x, top + height, "stroke=\"#dddddd\" stroke-width=\"1\"");
    Line(out, x, top + height, x, top + height + 4, "stroke=\"#333333\" stroke-width=\"1\"");
    Label(out, x, top + height + 17, TickLabel(t, tt.step), "text-anchor=\"middle\"");
  }
  out += "</g>\n";
}

}  // namespace

std::string RenderQuadrupedMotionSvg(const Plan& plan, const QuadrupedSpec& spec, const SvgOptions& options) {
  if (plan.trajectory.empty()) return EmptySvg(plan, options.title);
  const std::vector<QKnot> knots = ReadKnots(plan);
  const int N = static_cast<int>(knots.size());
  const SingleRigidBodyQuadruped& robot = spec.robot;

  const bool plan_dt = Finite(plan.dt) && plan.dt > 0.0;
  const double h = plan_dt ? plan.dt : spec.dt;
  const bool have_h = Finite(h) && h > 0.0;
  const double mu = Finite(options.mu) && options.mu >= 0.0 ? options.mu : spec.mu;
  const bool have_mu = Finite(mu) && mu >= 0.0;
  double threshold = kPushingFraction * robot.mass * kGravity * (have_h ? h : 1.0);
  if (!(Finite(threshold) && threshold >= 0.0)) threshold = 0.0;
  auto pushing = [&](int i, int k) {
    return k + 1 < N && Finite(knots[k].lambda_n[i]) && knots[k].lambda_n[i] > threshold;
  };
  // Knot times: the plan's, or k h where one is missing.
  auto T = [&](int k) { return Finite(knots[k].t) ? knots[k].t : (have_h ? k * h : static_cast<double>(k)); };
  const double per_step = have_h ? 1.0 / h : 1.0;  // impulse to force

  std::array<std::vector<Stance>, kFeet> stances;
  for (int i = 0; i < kFeet; ++i)
    for (int k = 0; k + 1 < N; ++k) {
      if (!pushing(i, k)) continue;
      if (!stances[i].empty() && stances[i].back().last == k - 1)
        stances[i].back().last = k;
      else
        stances[i].push_back({k, k});
    }

  // ---------------------------------------------------------------- body geometry
  double bx_lo = svg_canvas::kInf, bx_hi = -svg_canvas::kInf, by_lo = svg_canvas::kInf, by_hi = -svg_canvas::kInf;
  for (const V3& p : robot.nominal_feet)
    if (p.allFinite()) {
      bx_lo = std::min(bx_lo, p.x());
      bx_hi = std::max(bx_hi, p.x());
      by_lo = std::min(by_lo, p.y());
      by_hi = std::max(by_hi, p.y());
    }
  const bool have_body = bx_lo <= bx_hi && by_lo <= by_hi;
  // Frames: evenly spaced knots with a pose, first and last included.
  std::vector<int> usable;
  for (int k = 0; k < N; ++k)
    if (knots[k].pose()) usable.push_back(k);
  const std::vector<int> frames = EvenlySpaced(usable, (std::max(0, options.max_frames) + 1) / 2);
  auto body_point = [&](int k, const V3& body) -> V3 {
    const V3 p = knots[k].r + Rotation(knots[k].theta) * body;
    return p.allFinite() ? p : kNaN3;
  };
  // Side outline (the base's x–z plane) and top outline (its x–y plane), world points.
  auto side_outline = [&](int k) {
    std::vector<V3> c;
    if (have_body)
      for (const auto& [x, z] : std::array<std::pair<double, double>, 4>{
               {{bx_lo, -kBodyHalfHeight}, {bx_hi, -kBodyHalfHeight}, {bx_hi, kBodyHalfHeight}, {bx_lo, kBodyHalfHeight}}})
        c.push_back(body_point(k, V3(x, 0.0, z)));
    return c;
  };
  auto top_outline = [&](int k) {
    std::vector<V3> c;
    if (have_body)
      for (const auto& [x, y] :
           std::array<std::pair<double, double>, 4>{{{bx_lo, by_lo}, {bx_hi, by_lo}, {bx_hi, by_hi}, {bx_lo, by_hi}}})
        c.push_back(body_point(k, V3(x, y, 0.0)));
    return c;
  };

  // ---------------------------------------------------------------- world ranges
  Range wx, wy, wz;
  auto add = [&](const V3& p) {
    if (!p.allFinite()) return;
    wx.Add(p.x());
    wy.Add(p.y());
    wz.Add(p.z());
  };
  for (int k = 0; k < N; ++k) {
    add(knots[k].r);
    for (int i = 0; i < kFeet; ++i) add(knots[k].feet[i]);
  }
  for (int k : frames) {
    for (const V3& p : side_outline(k)) add(p);
    for (const V3& p : top_outline(k)) add(p);
  }
  Range tr;
  for (int k = 0; k < N; ++k) tr.Add(T(k));

  // ---------------------------------------------------------------- layout
  const double W = std::max(320, options.width);
  const double ml = 74, mr = 24;
  const double pw = W - ml - mr;
  const double info2_y = 61, info3_y = 78;  // under the heading (y 24) and the summary line (y 44)
  const double legend_y = 100, legend2_y = 117;

  Range sx = wx, sy = wy, sz = wz;
  sz.Add(0.0);
  if (sx.empty()) sx = {-0.5, 0.5};
  if (sy.empty()) sy = {-0.3, 0.3};
  if (sz.empty()) sz = {0.0, 0.5};
  double base = std::max({sx.span(), sy.span(), sz.span()});
  if (!(base > 1e-9)) base = 0.5;
  const double margin = 0.05 * base;
  double x0 = sx.lo - margin, x1 = sx.hi + margin;
  double y0 = sy.lo - margin, y1 = sy.hi + margin;
  const auto& boxes = spec.terrain.boxes();
  auto in_x = [&](const TerrainBox3d& b) { return b.x_max > x0 && b.x_min < x1; };
  Range hz;
  for (const auto& b : boxes)
    if (in_x(b)) hz.Add(b.height);
  const double margin_z = 0.1 * sz.span() + 0.02 * base;
  double z0 = std::min(sz.lo, hz.empty() ? 0.0 : hz.lo) - std::max(margin_z, 0.04 * base);
  double z1 = std::max(sz.hi, hz.empty() ? 0.0 : hz.hi) + margin_z;
  // One scale for both views (their x axes line up); the side view's extra room mostly below
  // the motion, where the ground is.
  ViewExtent side_z{z0, z1, 0.45 * W, 110.0, 0.6, 0.4}, top_y{y0, y1, 0.45 * W, 110.0, 0.5, 0.5};
  const double scale = FitEqualScale(pw, x0, x1, {&side_z, &top_y});
  z0 = side_z.lo;
  z1 = side_z.hi;
  y0 = top_y.lo;
  y1 = top_y.hi;
  const double side_top = legend2_y + 36;
  const double side_h = (z1 - z0) * scale;
  const WorldMap side{ml, side_top, x0, z1, scale};
  const double top_top = side_top + side_h + 36 + 30;
  const double top_h = (y1 - y0) * scale;
  const WorldMap top{ml, top_top, x0, y1, scale};
  auto SideP = [&](const V3& p) { return p.allFinite() ? V2(side.X(p.x()), side.Y(p.z())) : kNaN2; };
  auto TopP = [&](const V3& p) { return p.allFinite() ? V2(top.X(p.x()), top.Y(p.y())) : kNaN2; };

  const double row_h = 14, row_gap = 5;
  const double timeline_top = top_top + top_h + 36 + 30;
  const double timeline_h = kFeet * (row_h + row_gap) - row_gap;
  const double plot_h = std::clamp(0.13 * W, 90.0, 160.0);
  const double caption_h = 22, plot_gap = 10;
  const double force_top = timeline_top + timeline_h + 28 + caption_h;
  const double friction_top = force_top + plot_h + plot_gap + caption_h;
  const double H = friction_top + plot_h + 46;

  Range tplot = tr;
  if (!tr.empty() && !(tr.span() > 0.0)) tplot = {tr.lo - (have_h ? h : 0.5), tr.hi + (have_h ? h : 0.5)};
  if (tplot.empty()) tplot = {0.0, 1.0};
  const TimeAxis ax{tplot.lo, tplot.hi, ml, pw};

  std::string out = SvgOpen(W, H);
  const std::string heading = Heading(plan, options.title);
  out += "<title>" + Xml(heading) + "</title>\n";
  out += "<defs>\n" + ClipRect("footfall-side-clip", ml, side_top, pw, side_h) +
         ClipRect("footfall-top-clip", ml, top_top, pw, top_h);
  out += TimeGradient();
  out += ArrowHeadMarker();
  out += "</defs>\n";
  // The world-to-pixel maps, for tools and tests that read positions back.
  out += "<desc id=\"footfall-side-map\">" + side.Desc("z") + "</desc>\n";
  out += "<desc id=\"footfall-top-map\">" + top.Desc("y") + "</desc>\n";
  out += "<desc id=\"footfall-time-map\">x_px = " + Text(ax.x0 - ax.t0 * pw / (ax.t1 - ax.t0), 12) + " + " +
         Text(pw / (ax.t1 - ax.t0), 12) + " t (t in s)</desc>\n";

  // ---------------------------------------------------------------- header
  HeaderStart(out, W, H, heading, plan, ml);
  {
    const PlanCheck& ck = plan.check;
    std::string line2 = InfoLineOpen(ml, info2_y);
    line2 += Xml("check: complementarity residual " + Text(ck.complementarity_residual, 3) +
                 " \xc2\xb7 dynamics residual " + Text(ck.dynamics_residual, 3) + " \xc2\xb7 penetration " +
                 Text(ck.penetration, 3) + " m \xc2\xb7 friction " + Text(ck.friction_violation, 3) +
                 " \xc2\xb7 kinematic violation " + Text(ck.kinematic_violation, 3) + " m");
    line2 += "</text>\n";
    out += line2;
    int stones = 0;
    for (const auto& b : boxes) stones += in_x(b);
    const std::string terrain = std::string(spec.terrain.has_ground() ? "flat ground" : "no ground") +
                                (boxes.empty() ? std::string()
                                               : " + " + std::to_string(boxes.size()) +
                                                     (spec.terrain.has_ground() ? " box" : " stone") +
                                                     (boxes.size() == 1 ? "" : "s"));
    std::string line3 = InfoLineOpen(ml, info3_y);
    line3 += Xml("stance slip " + Text(ck.stance_slip, 3) + " m \xc2\xb7 ") + ValidityTspan(ck.valid);
    line3 += Xml(" \xc2\xb7 " + std::to_string(N) + " knots, dt " + WithUnit(h, 4, "s") + " \xc2\xb7 mass " +
                 WithUnit(robot.mass, 4, "kg") + " \xc2\xb7 \xce\xbc " + Text(mu) + " \xc2\xb7 terrain: " + terrain +
                 (stones > 0 && static_cast<size_t>(stones) < boxes.size()
                      ? " (" + std::to_string(stones) + " in view)"
                      : ""));
    line3 += "</text>\n";
    out += line3;
  }

  // ---------------------------------------------------------------- legend
  {
    double x = ml;
    const double y = legend_y;
    for (int i = 0; i < kFeet; ++i) {
      out += std::string("<circle cx=\"") + Coord(x + 5) + "\" cy=\"" + Coord(y) + "\" r=\"4.5\" fill=\"" +
             ContactColor(i) + "\" stroke=\"#ffffff\" stroke-width=\"0.8\"/>\n";
      const std::string name = robot.foot_names[i];
      Label(out, x + 13, y + 4, name, "font-size=\"12\" font-weight=\"bold\"");
      x += 13 + TextWidth(name, 12) + 12;
    }
    const std::string feet_text = "feet: footholds while pushing (top), paths, where each impulse acts with its force";
    Label(out, x, y + 4, feet_text, "font-size=\"12\"");
    x = ml;
    const double y2 = legend2_y;
    x = FramesLegend(out, x, y2, "body at t = ", frames.empty() ? kNaN : T(frames.front()),
                     frames.empty() ? kNaN : T(frames.back()), frames.size(), N);
    Line(out, x, y2, x + 22, y2, "stroke=\"#222222\" stroke-width=\"1.8\"");
    x += 26;
    Label(out, x, y2 + 4, "base path", "font-size=\"12\"");
    x += TextWidth("base path", 12) + 16;
    Line(out, x, y2, x + 24, y2, "stroke=\"#333333\" stroke-width=\"1.4\" marker-end=\"url(#footfall-arrow-head)\"");
    x += 30;
    Label(out, x, y2 + 4, have_h ? "force F/dt (x, z)" : "impulse F (x, z)", "font-size=\"12\"");
  }

  // ---------------------------------------------------------------- side view (x–z)
  double y_ref = 0.0;
  {
    std::vector<double> ys;
    for (const QKnot& a : knots)
      if (a.r.allFinite()) ys.push_back(a.r.y());
    if (!ys.empty()) {
      std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
      y_ref = ys[ys.size() / 2];
    }
  }
  const double side_bottom = side_top + side_h;
  Label(out, ml, side_top - 8,
        "side view (x\xe2\x80\x93z, equal scale): terrain at the base path's y = " + Fixed(y_ref, 3) +
            " m (other boxes faint), base path, body and legs, feet paths, impulses",
        "font-size=\"12\" fill=\"#333333\"");
  out += "<g clip-path=\"url(#footfall-side-clip)\">\n";
  if (spec.terrain.has_ground()) {
    Rect(out, ml, side.Y(0.0), pw, std::max(0.0, side_bottom + 2 - side.Y(0.0)), "fill=\"#e4e4e4\"");
    Line(out, ml, side.Y(0.0), ml + pw, side.Y(0.0), "stroke=\"#777777\" stroke-width=\"1.2\"");
  }
  for (int pass = 0; pass < 2; ++pass)  // the boxes off the base's line first, faint
    for (const auto& b : boxes) {
      if (!in_x(b)) continue;
      const bool on_line = b.y_min <= y_ref && y_ref <= b.y_max;
      if (on_line != (pass == 1)) continue;
      const double xa = side.X(std::max(b.x_min, x0)), xb = side.X(std::min(b.x_max, x1));
      const double ya = side.Y(b.height);
      Rect(out, xa, ya, xb - xa, std::max(0.0, side_bottom + 2 - ya),
           on_line ? "class=\"footfall-terrain-box\" fill=\"#c8c8c8\" stroke=\"#666666\" stroke-width=\"1\""
                   : "class=\"footfall-terrain-box\" fill=\"#ececec\" stroke=\"#aaaaaa\" stroke-width=\"0.8\" "
                     "stroke-dasharray=\"4,3\"");
    }
  auto frame_colour = [&](size_t f) { return FrameColor(T(frames[f]), tr, f, frames.size()); };
  // Bodies: the middle ones faint, then first and last strong on top.
  auto draw_side_body = [&](size_t f, bool strong) {
    const int k = frames[f];
    out += "<g class=\"footfall-body\" stroke=\"" + frame_colour(f) + "\" stroke-linecap=\"round\" opacity=\"" +
           (strong ? "1" : "0.45") + "\">\n";
    std::vector<V2> outline;
    for (const V3& p : side_outline(k)) outline.push_back(SideP(p));
    Polygon(out, outline, "fill=\"" + frame_colour(f) + "\" fill-opacity=\"0.12\" stroke-width=\"" +
                              (strong ? "2" : "1.3") + "\"");
    for (int i = 0; i < kFeet; ++i) {
      const V3& nominal = robot.nominal_feet[i];
      const V2 hip = SideP(body_point(k, V3(nominal.x(), nominal.y(), -kBodyHalfHeight)));
      const V2 foot = SideP(knots[k].feet[i]);
      Line(out, hip.x(), hip.y(), foot.x(), foot.y(),
           strong ? "stroke-width=\"1\" stroke-dasharray=\"4,2\"" : "stroke-width=\"0.8\" stroke-dasharray=\"4,2\"");
    }
    out += "</g>\n";
  };
  for (size_t f = 1; f + 1 < frames.size(); ++f) draw_side_body(f, false);
  if (!frames.empty()) draw_side_body(0, true);
  if (frames.size() > 1) draw_side_body(frames.size() - 1, true);
  {
    std::vector<V2> path;
    for (const QKnot& a : knots) path.push_back(SideP(a.r));
    Polylines(out, path, "class=\"footfall-base-path\" fill=\"none\" stroke=\"#222222\" stroke-width=\"1.8\" "
                         "stroke-linejoin=\"round\"");
  }
  double force_max = 0.0;  // largest |(F_x, F_z)| of a pushing foot
  for (int i = 0; i < kFeet; ++i)
    for (int k = 0; k + 1 < N; ++k)
      if (pushing(i, k) && knots[k].impulse[i].allFinite() && knots[k].point[i].allFinite())
        force_max = std::max(force_max, V2(knots[k].impulse[i].x(), knots[k].impulse[i].z()).norm());
  const double arrow_px = std::min(0.3 * side_h, 70.0);
  for (int i = 0; i < kFeet; ++i) {
    std::vector<V2> path;
    for (const QKnot& a : knots) path.push_back(SideP(a.feet[i]));
    Polylines(out, path,
              std::string("class=\"footfall-foot-path\" fill=\"none\" stroke=\"") + ContactColor(i) +
                  "\" stroke-width=\"" + FootWidth(i, 0.8) + "\" stroke-opacity=\"0.9\" stroke-linejoin=\"round\"");
    std::string arrows, dots;
    std::set<std::pair<long, long>> seen;  // one marker per pixel
    for (int k = 0; k + 1 < N; ++k) {
      if (!pushing(i, k)) continue;
      const V2 p = SideP(knots[k].point[i]);
      if (!Finite(p)) continue;
      const V3& F = knots[k].impulse[i];
      ForceArrow(arrows, p, V2(F.x(), F.z()), force_max, arrow_px);
      if (!seen.insert({std::lround(p.x()), std::lround(p.y())}).second) continue;
      dots += "<circle class=\"footfall-impulse-marker\" cx=\"" + Coord(p.x()) + "\" cy=\"" + Coord(p.y()) +
              "\" r=\"3\"><title>" +
              Xml(robot.foot_names[i] + ", step " + std::to_string(k) + " \xe2\x86\x92 " + std::to_string(k + 1) +
                  ": acts at (" + Text(knots[k].point[i].x()) + ", " + Text(knots[k].point[i].y()) + ", " +
                  Text(knots[k].point[i].z()) + ") m" +
                  (F.allFinite() ? ", F/dt = (" + Text(F.x() * per_step) + ", " + Text(F.y() * per_step) + ", " +
                                       Text(F.z() * per_step) + ") N"
                                 : std::string())) +
              "</title></circle>\n";
    }
    ImpulseGroups(out, arrows, dots, ContactColor(i));
  }
  out += "</g>\n";
  WorldAxes(out, side, pw, side_h, x0, x1, z0, z1, 10, "x (m)", "z (m)", 16);

  // ---------------------------------------------------------------- top view (x–y)
  Label(out, ml, top_top - 8,
        "top view (x\xe2\x80\x93y, equal scale): terrain, base path and heading, body, goal \xc3\x97, footholds while "
        "pushing, swing paths" +
            std::string(spec.terrain.has_ground() ? "" : " \xc2\xb7 red: no ground"),
        "font-size=\"12\" fill=\"#333333\"");
  out += "<g clip-path=\"url(#footfall-top-clip)\">\n";
  Rect(out, ml, top_top, pw, top_h, spec.terrain.has_ground() ? "fill=\"#f4f3ee\"" : "fill=\"#f8e6e6\"");
  for (const auto& b : boxes) {
    if (!in_x(b) || b.y_max < y0 || b.y_min > y1) continue;
    const double xa = top.X(std::max(b.x_min, x0)), xb = top.X(std::min(b.x_max, x1));
    const double ya = top.Y(std::min(b.y_max, y1)), yb = top.Y(std::max(b.y_min, y0));
    Rect(out, xa, ya, xb - xa, yb - ya,
         "class=\"footfall-terrain-box\" fill=\"#d2d2d2\" stroke=\"#777777\" stroke-width=\"1\"");
    const std::string label = "h " + Text(b.height, 3) + " m";
    if (xb - xa > TextWidth(label, 10) + 6 && yb - ya > 14)
      Label(out, xa + 3, ya + 11, label, "font-size=\"10\" fill=\"#555555\"");
  }
  // Swing paths thin (the whole path: a pushing foot stands still).
  for (int i = 0; i < kFeet; ++i) {
    std::vector<V2> path;
    for (const QKnot& a : knots) path.push_back(TopP(a.feet[i]));
    Polylines(out, path,
              std::string("class=\"footfall-swing-path\" fill=\"none\" stroke=\"") + ContactColor(i) +
                  "\" stroke-width=\"0.9\" stroke-opacity=\"0.8\" stroke-linejoin=\"round\"");
  }
  auto draw_top_body = [&](size_t f, bool strong) {
    std::vector<V2> outline;
    for (const V3& p : top_outline(frames[f])) outline.push_back(TopP(p));
    Polygon(out, outline,
            "class=\"footfall-body\" fill=\"none\" stroke=\"" + frame_colour(f) + "\" stroke-width=\"" +
                (strong ? "1.8" : "1.1") + "\" opacity=\"" + (strong ? "1" : "0.45") + "\"");
  };
  for (size_t f = 1; f + 1 < frames.size(); ++f) draw_top_body(f, false);
  if (!frames.empty()) draw_top_body(0, true);
  if (frames.size() > 1) draw_top_body(frames.size() - 1, true);
  {
    std::vector<V2> path;
    std::string ticks;
    const int stride = std::max(1, (N + 11) / 12);  // about 12 heading ticks
    for (int k = 0; k < N; ++k) {
      const V2 p = TopP(knots[k].r);
      path.push_back(p);
      if (k % stride != 0 && k != N - 1) continue;
      const V3 x_axis = Rotation(knots[k].theta).col(0);  // the base's forward axis
      const V2 d(x_axis.x(), -x_axis.y());                // screen y points down
      if (Finite(p) && Finite(d) && d.norm() > 1e-6)
        Line(ticks, p.x(), p.y(), p.x() + 16 * d.x() / d.norm(), p.y() + 16 * d.y() / d.norm(), "");
    }
    Polylines(out, path, "class=\"footfall-base-path\" fill=\"none\" stroke=\"#222222\" stroke-width=\"1.8\" "
                         "stroke-linejoin=\"round\"");
    Group(out, "class=\"footfall-heading\" stroke=\"#222222\" stroke-width=\"1.2\" marker-end=\"url(#footfall-arrow-head)\"",
          ticks);
    const V2 goal = TopP(spec.base_final);
    if (Finite(goal)) {
      Line(out, goal.x() - 5, goal.y() - 5, goal.x() + 5, goal.y() + 5, "stroke=\"#c62828\" stroke-width=\"1.6\"");
      Line(out, goal.x() - 5, goal.y() + 5, goal.x() + 5, goal.y() - 5, "stroke=\"#c62828\" stroke-width=\"1.6\"");
    }
  }
  for (int i = 0; i < kFeet; ++i) {
    std::string dots;
    for (const Stance& s : stances[i]) {
      int k = s.first;
      while (k < s.last && !knots[k].point[i].allFinite()) ++k;
      const V3& p = knots[k].point[i];
      const V2 px = TopP(p);
      if (!Finite(px)) continue;
      dots += "<circle class=\"footfall-foothold\" id=\"footfall-foothold-" + Xml(robot.foot_names[i]) + "-" +
              std::to_string(k) + "\" cx=\"" + Coord(px.x()) + "\" cy=\"" + Coord(px.y()) + "\" r=\"4.5\"><title>" +
              Xml(robot.foot_names[i] + " pushes over steps " + std::to_string(s.first) + "\xe2\x80\x93" +
                  std::to_string(s.last) + " at (" + Text(p.x()) + ", " + Text(p.y()) + ", " + Text(p.z()) + ") m") +
              "</title></circle>\n";
    }
    Group(out, std::string("fill=\"") + ContactColor(i) + "\" stroke=\"#ffffff\" stroke-width=\"0.8\"", dots);
  }
  out += "</g>\n";
  WorldAxes(out, top, pw, top_h, x0, x1, y0, y1, 10, "x (m)", "y (m)", 16);

  // ---------------------------------------------------------------- contact timeline
  Label(out, ml, timeline_top - 8,
        "contact timeline: filled over the steps [t_k, t_{k+1}] where the foot pushes (\xce\xbbn_k > " +
            Text(kPushingFraction, 2) + " m g dt = " + WithUnit(threshold, 3, "N s") + ")",
        "font-size=\"12\" fill=\"#333333\"");
  TimeTicks(out, ax, timeline_top, timeline_h);
  for (int i = 0; i < kFeet; ++i) {
    const double y = timeline_top + i * (row_h + row_gap);
    out += "<g class=\"footfall-timeline-row\" id=\"footfall-timeline-" + Xml(robot.foot_names[i]) + "\">\n";
    Rect(out, ml, y, pw, row_h, "fill=\"#f1f1f1\" stroke=\"#cccccc\" stroke-width=\"0.6\"");
    for (const Stance& s : stances[i]) {
      const double xa = ax.X(std::clamp(T(s.first), ax.t0, ax.t1));
      const double xb = ax.X(std::clamp(T(s.last + 1), ax.t0, ax.t1));
      out += std::string("<rect class=\"footfall-stance\" x=\"") + Coord(xa) + "\" y=\"" + Coord(y) + "\" width=\"" +
             Coord(std::max(1.0, xb - xa)) + "\" height=\"" + Coord(row_h) + "\" fill=\"" + ContactColor(i) +
             "\"><title>" +
             Xml(robot.foot_names[i] + " pushes " + Text(T(s.first), 4) + "\xe2\x80\x93" + Text(T(s.last + 1), 4) +
                 " s (steps " + std::to_string(s.first) + "\xe2\x80\x93" + std::to_string(s.last) + ")") +
             "</title></rect>\n";
    }
    out += "</g>\n";
    Label(out, ml - 8, y + row_h - 3, robot.foot_names[i], "font-size=\"12\" font-weight=\"bold\" text-anchor=\"end\"");
  }

  // ---------------------------------------------------------------- forces
  // Step k's impulse is held over [t_k, t_{k+1}]: a step curve per foot.
  auto step_curve = [&](const PlotBox& box, auto value) {
    std::vector<V2> curve;
    for (int k = 0; k + 1 < N; ++k) {
      const double v = value(k), ta = T(k), tb = T(k + 1);
      if (!(Finite(v) && Finite(ta) && Finite(tb))) {
        curve.push_back(kNaN2);
        continue;
      }
      curve.emplace_back(ax.X(ta), box.Y(v));
      curve.emplace_back(ax.X(tb), box.Y(v));
    }
    return curve;
  };
  auto normal = [&](int i, int k) { return knots[k].lambda_n[i] * per_step; };
  auto tangential = [&](int i, int k) { return std::abs(knots[k].lambda_t[i]) * per_step; };
  auto limit = [&](int i, int k) { return have_mu ? mu * knots[k].lambda_n[i] * per_step : kNaN; };
  Range f_r, ft_r;
  f_r.Add(0.0);
  ft_r.Add(0.0);
  for (int i = 0; i < kFeet; ++i)
    for (int k = 0; k + 1 < N; ++k) {
      f_r.Add(normal(i, k));
      ft_r.Add(tangential(i, k));
      ft_r.Add(limit(i, k));
    }
  PlotBox f_box{force_top, plot_h, Padded(f_r, 0.06, -1.0, 1.0)};
  if (f_r.span() == 0.0) f_box.y = {-0.05, 1.0};
  PlotBox ft_box{friction_top, plot_h, Padded(ft_r, 0.06, -1.0, 1.0)};
  if (ft_r.span() == 0.0) ft_box.y = {-0.05, 1.0};
  const std::string per = have_h ? "/dt" : "";
  Label(out, ml, force_top - 7,
        "\xce\xbbn" + per + ": normal " + (have_h ? "force" : "impulse") +
            " per foot, held over each step k \xe2\x86\x92 k+1",
        "font-size=\"12\" fill=\"#333333\"");
  Label(out, ml, friction_top - 7,
        "|F_t|" + per + ": tangential " + (have_h ? "force" : "impulse") + " per foot; dashed: the cone's limit \xce\xbc \xce\xbbn" +
            per + ", \xce\xbc = " + Text(mu),
        "font-size=\"12\" fill=\"#333333\"");
  AxisFrameAndTicks(out, ax, f_box, false, have_h ? "\xce\xbbn/dt (N)" : "\xce\xbbn (N s)", 16);
  AxisFrameAndTicks(out, ax, ft_box, true, have_h ? "|F_t|/dt (N)" : "|F_t| (N s)", 16);
  Label(out, ml + 0.5 * pw, friction_top + plot_h + 34, "time (s)", "font-size=\"12\" text-anchor=\"middle\"");
  for (int i = 0; i < kFeet; ++i) {
    const std::string attrs = std::string("fill=\"none\" stroke=\"") + ContactColor(i) + "\" stroke-width=\"" +
                              FootWidth(i) + "\" stroke-linejoin=\"round\"";
    Polylines(out, step_curve(f_box, [&](int k) { return normal(i, k); }), "class=\"footfall-normal-force\" " + attrs);
    if (have_mu)
      Polylines(out, step_curve(ft_box, [&](int k) { return limit(i, k); }),
                std::string("class=\"footfall-friction-limit\" fill=\"none\" stroke=\"") + ContactColor(i) +
                    "\" stroke-width=\"1\" stroke-dasharray=\"5,3\" stroke-opacity=\"0.8\"");
    Polylines(out, step_curve(ft_box, [&](int k) { return tangential(i, k); }),
              "class=\"footfall-friction-force\" " + attrs);
  }

  out += "</svg>";
  return out;
}

void WriteQuadrupedMotionSvg(const Plan& plan, const QuadrupedSpec& spec, const SvgOptions& options,
                             const std::string& path) {
  WriteFileAtomically(path, RenderQuadrupedMotionSvg(plan, spec, options) + "\n");
}

}  // namespace footfall::cito
