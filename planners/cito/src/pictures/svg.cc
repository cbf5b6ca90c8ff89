/// @file svg.cc
/// @brief The motion picture of a plan (svg.h): scene with stick frames, contact paths, the
/// contacts where the impulses act (q_{k+1}) with their forces and the swept motion near the
/// terrain; phi(t), lambda_n/dt, lambda_t/dt and the slip speed with the contact phases shaded.
///
/// Every number that reaches the SVG text passes through Coord() or Text(), and every
/// point through a finiteness test, so NaN/inf in a plan never produce invalid markup
/// (the primitives are svg_canvas.h's, shared with the quadruped's picture).

#include "footfall/cito/pictures/svg.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <string>
#include <vector>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/terrain/contact_geometry.h"
#include "svg_canvas.h"

namespace footfall::cito {
namespace {

using namespace svg_canvas;  // NOLINT(google-build-using-namespace): the shared primitives

constexpr int kMaxContactsDrawn = 64;

}  // namespace

std::string RenderMotionSvg(const Plan& plan, const ContactModel& model, const Terrain& terrain,
                            const SvgOptions& options) {
  const auto& traj = plan.trajectory;
  if (traj.empty()) return EmptySvg(plan, options.title);
  const int N = static_cast<int>(traj.size());
  const int nq = model.nq();

  int nc = std::max(0, model.num_contacts());
  for (const auto& k : traj) nc = std::max({nc, static_cast<int>(k.lambda_n.size()), static_cast<int>(k.phi.size())});
  nc = std::min(nc, kMaxContactsDrawn);
  const int nc_model = std::clamp(model.num_contacts(), 0, nc);

  // ---------------------------------------------------------------- data in world units
  std::vector<bool> q_ok(N, false);
  for (int k = 0; k < N; ++k) q_ok[k] = traj[k].q.size() == nq && nq > 0 && traj[k].q.allFinite();

  // Contact points p[c][k] (NaN where unavailable).
  const Eigen::Vector2d nan2(kNaN, kNaN);
  std::vector<std::vector<Eigen::Vector2d>> cp(nc, std::vector<Eigen::Vector2d>(N, nan2));
  std::vector<std::vector<double>> cphi(nc, std::vector<double>(N, kNaN));
  Range wx, wz;
  for (int k = 0; k < N; ++k) {
    if (!q_ok[k]) continue;
    for (int c = 0; c < nc_model; ++c) {
      ContactGeometry g;
      try {
        g = EvaluateContact(model, terrain, traj[k].q.data(), c);
      } catch (...) {
        continue;
      }
      cp[c][k] = g.point;
      cphi[c][k] = g.phi;
      if (Finite(cp[c][k])) {
        wx.Add(g.point.x());
        wz.Add(g.point.y());
      }
    }
  }

  // Stick frames at evenly spaced knots that have a usable q.
  std::vector<int> usable;
  for (int k = 0; k < N; ++k)
    if (q_ok[k]) usable.push_back(k);
  const std::vector<int> frames = EvenlySpaced(usable, options.max_frames);
  std::vector<std::vector<Segment>> frame_segments(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    try {
      frame_segments[i] = model.Draw(traj[frames[i]].q.data());
    } catch (...) {
      frame_segments[i].clear();
    }
    for (const auto& s : frame_segments[i])
      if (Finite(s.from) && Finite(s.to)) {
        wx.Add(s.from.x());
        wx.Add(s.to.x());
        wz.Add(s.from.y());
        wz.Add(s.to.y());
      }
  }

  // Times.
  Range tr;
  for (const auto& k : traj) tr.Add(k.t);
  const double dt = plan.dt;
  const bool have_dt = Finite(dt) && dt > 0.0;
  Range tplot = tr;
  if (!tr.empty() && !(tr.span() > 0.0)) tplot = {tr.lo - (have_dt ? dt : 0.5), tr.hi + (have_dt ? dt : 0.5)};
  if (tplot.empty()) tplot = {0.0, 1.0};

  // Impulses, forces and contact phases.
  double lambda_max = 0.0;
  for (const auto& k : traj)
    for (Eigen::Index c = 0; c < std::min<Eigen::Index>(k.lambda_n.size(), nc); ++c)
      if (Finite(k.lambda_n[c])) lambda_max = std::max(lambda_max, k.lambda_n[c]);
  const double threshold = 1e-6 * lambda_max;
  auto active = [&](int c, int k) {
    const auto& ln = traj[k].lambda_n;
    return lambda_max > 0.0 && c < ln.size() && Finite(ln[c]) && ln[c] > threshold;
  };
  auto force = [&](int c, int k) {
    const auto& ln = traj[k].lambda_n;
    if (c >= ln.size() || !Finite(ln[c])) return kNaN;
    return have_dt ? ln[c] / dt : ln[c];
  };
  // phi from the plan, or recomputed from q and the terrain where the plan has none.
  auto phi = [&](int c, int k) {
    const auto& ph = traj[k].phi;
    if (c < ph.size()) return Finite(ph[c]) ? ph[c] : kNaN;
    if (c < nc_model && Finite(cphi[c][k])) return cphi[c][k];
    return kNaN;
  };

  // Where step k's impulse acts (59.4.1): the contact frame at q_{k+1}. Indexed by the step k
  // (0..N-2): the point, the impulse n lambda_n + t lambda_t (world, N s) and the slip speed
  // |t . J(q_{k+1}) v_slip|. The plan's contact fields when they have one entry per contact,
  // else EvaluateContact at q_{k+1}.
  std::vector<std::vector<Eigen::Vector2d>> act_point(nc, std::vector<Eigen::Vector2d>(N, nan2));
  std::vector<std::vector<Eigen::Vector2d>> act_impulse(nc, std::vector<Eigen::Vector2d>(N, nan2));
  std::vector<std::vector<double>> slip(nc, std::vector<double>(N, kNaN));
  auto entry = [](const Eigen::VectorXd& v, int c) { return c < v.size() && Finite(v[c]) ? v[c] : kNaN; };
  for (int k = 0; k + 1 < N; ++k) {
    const Knot& kn = traj[k];
    const Knot& next = traj[k + 1];
    const bool plan_fields = nc_model > 0 && static_cast<int>(kn.contact_point.size()) == nc_model &&
                             static_cast<int>(kn.contact_impulse.size()) == nc_model &&
                             kn.contact_point[0].size() == 2 && kn.contact_impulse[0].size() == 2;
    // The slip over the step (SlipVelocity, plan/validation.h) needs v_{k+1}, or q_k for the
    // variational integrator.
    const bool v_ok = q_ok[k + 1] && q_ok[k] && next.v.size() == nq && next.v.allFinite() && plan.dt > 0.0;
    for (int c = 0; c < nc_model; ++c) {
      ContactGeometry g;
      bool have_g = false;
      if (q_ok[k + 1]) {
        try {
          g = EvaluateContact(model, terrain, next.q.data(), c);
          have_g = Finite(g.point) && Finite(g.tangent);
        } catch (...) {
          have_g = false;
        }
      }
      if (plan_fields && Finite(kn.contact_point[c].head<2>())) {
        act_point[c][k] = kn.contact_point[c].head<2>();
        if (Finite(kn.contact_impulse[c].head<2>())) act_impulse[c][k] = kn.contact_impulse[c].head<2>();
      } else if (have_g) {
        act_point[c][k] = g.point;
        const double ln = entry(kn.lambda_n, c), lt = c < kn.lambda_t.size() ? entry(kn.lambda_t, c) : 0.0;
        if (Finite(ln) && Finite(lt)) act_impulse[c][k] = ln * g.normal + lt * g.tangent;
      }
      if (have_g && v_ok) {
        try {
          const double vt = SlipVelocity(plan, model, terrain, k, c);
          if (Finite(vt)) slip[c][k] = std::abs(vt);
        } catch (...) {
        }
      }
    }
  }
  // Slip beyond this while lambda_n > 0 is a sliding contact, drawn in the warning colour.
  constexpr double kSlidingSpeed = 0.01;  // m/s
  auto sliding = [&](int c, int k) { return k + 1 < N && active(c, k) && Finite(slip[c][k]) && slip[c][k] > kSlidingSpeed; };

  // The swept motion (as validation's swept check samples it): q linear between knots,
  // kSweptSubsteps configurations per step; the contacts' points and the collision segments'
  // points, with their distance to the terrain.
  constexpr int kSweptSubsteps = 10;
  constexpr int kPointsPerSegment = 16;
  constexpr double kNearTerrain = 0.05;  // m: swept points closer than this are drawn
  std::vector<std::vector<Eigen::Vector2d>> swept_path(nc_model);  // NaN breaks the path
  struct SweptPoint {
    Eigen::Vector2d p;
    double distance;
  };
  std::vector<SweptPoint> swept_near;
  {
    Eigen::VectorXd q;
    auto sample = [&](const Eigen::VectorXd& qs) {
      for (int c = 0; c < nc_model; ++c) {
        try {
          const ContactGeometry g = EvaluateContact(model, terrain, qs.data(), c);
          swept_path[c].push_back(Finite(g.point) ? g.point : nan2);
          if (Finite(g.point) && Finite(g.phi) && g.phi < kNearTerrain) swept_near.push_back({g.point, g.phi});
        } catch (...) {
          swept_path[c].push_back(nan2);
        }
      }
      std::vector<Segment> segments;
      try {
        segments = model.CollisionSegments(qs.data());
      } catch (...) {
        segments.clear();
      }
      for (const Segment& s : segments)
        for (int i = 0; i <= kPointsPerSegment; ++i) {
          const Eigen::Vector2d p = s.from + (static_cast<double>(i) / kPointsPerSegment) * (s.to - s.from);
          if (!Finite(p)) continue;
          const double d = terrain.Distance(p.x(), p.y());
          if (Finite(d) && d < kNearTerrain) swept_near.push_back({p, d});
        }
    };
    for (int k = 0; k < N; ++k) {
      if (!q_ok[k]) {
        for (auto& path : swept_path) path.push_back(nan2);
        continue;
      }
      if (k + 1 < N && q_ok[k + 1]) {
        for (int j = 0; j < kSweptSubsteps; ++j) {
          q = traj[k].q + (static_cast<double>(j) / kSweptSubsteps) * (traj[k + 1].q - traj[k].q);
          sample(q);
        }
      } else {
        sample(traj[k].q);
      }
    }
  }

  // ---------------------------------------------------------------- layout
  const double W = std::max(320, options.width);
  const double ml = 74, mr = 24;
  const double pw = W - ml - mr;
  const double info2_y = 61;  // under the heading (y 24) and the summary line (y 44)
  const double scene_legend_y = 84, scene_legend2_y = 101;
  const double scene_top = 113;

  // Scene range in metres, equal scale.
  Range sx = wx, sz = wz;
  sz.Add(0.0);
  if (sx.empty()) sx = {-0.5, 0.5};
  if (sz.empty()) sz = {0.0, 0.5};
  double base = std::max(sx.span(), sz.span());
  if (!(base > 1e-9)) base = 0.5;
  const double margin = 0.05 * base;
  const double margin_z = 0.1 * sz.span() + 0.02 * base;
  double x0 = sx.lo - margin, x1 = sx.hi + margin;
  // Terrain heights over the motion (and a little beyond).
  auto height = [&](double x) { return terrain.Height(x); };
  Range hz;
  for (int i = 0; i <= 200; ++i) hz.Add(height(x0 + (x1 - x0) * i / 200.0));
  for (const auto& b : terrain.boxes())
    if (b.x_max > x0 && b.x_min < x1) hz.Add(height(0.5 * (std::max(b.x_min, x0) + std::min(b.x_max, x1))));
  double z0 = std::min(sz.lo, hz.empty() ? 0.0 : hz.lo) - std::max(margin_z, 0.04 * base);
  double z1 = std::max(sz.hi, hz.empty() ? 0.0 : hz.hi) + margin_z;
  // Fill the width (centred) and at least the minimum height (mostly below the motion,
  // where the ground is).
  ViewExtent scene_z{z0, z1, 0.5 * W, 130.0, 0.6, 0.4};
  const double scale = FitEqualScale(pw, x0, x1, {&scene_z});
  z0 = scene_z.lo;
  z1 = scene_z.hi;
  const double scene_h = (z1 - z0) * scale;
  const WorldMap scene_map{ml, scene_top, x0, z1, scale};
  auto SX = [&](double x) { return scene_map.X(x); };
  auto SZ = [&](double z) { return scene_map.Y(z); };
  auto SP = [&](const Eigen::Vector2d& p) { return Eigen::Vector2d(SX(p.x()), SZ(p.y())); };
  const double scene_bottom = scene_top + scene_h;

  // Four time plots, each with a caption line above it.
  const double plot_h = std::clamp(0.13 * W, 90.0, 160.0);
  const double caption_h = 22, plot_gap = 10;
  const double legend_y = scene_bottom + 48;
  const double phi_top = legend_y + 14 + caption_h;
  const double force_top = phi_top + plot_h + plot_gap + caption_h;
  const double friction_top = force_top + plot_h + plot_gap + caption_h;
  const double slip_top = friction_top + plot_h + plot_gap + caption_h;
  const double H = slip_top + plot_h + 46;

  std::string out = SvgOpen(W, H);
  const std::string heading = Heading(plan, options.title);
  out += "<title>" + Xml(heading) + "</title>\n";
  out += "<defs>\n" + ClipRect("footfall-scene-clip", ml, scene_top, pw, scene_h);
  out += TimeGradient();
  out += ArrowHeadMarker();
  out += "</defs>\n";
  // The scene's world-to-pixel map, for tools and tests that read positions back.
  out += "<desc id=\"footfall-scene-map\">" + scene_map.Desc("z") + "</desc>\n";

  // ---------------------------------------------------------------- header
  HeaderStart(out, W, H, heading, plan, ml);
  {
    const auto& ck = plan.check;
    std::string line2 = InfoLineOpen(ml, info2_y);
    line2 += Xml("check: complementarity violation " + Text(ck.complementarity_violation, 3) +
                 " \xc2\xb7 dynamics residual " + Text(ck.dynamics_residual, 3) + " \xc2\xb7 penetration " +
                 Text(ck.penetration, 3) + " \xc2\xb7 friction " + Text(ck.friction_violation, 3) + " \xc2\xb7 ");
    line2 += ValidityTspan(ck.valid);
    line2 += Xml(" \xc2\xb7 " + std::to_string(N) + " knots, dt " + WithUnit(dt, 4, "s"));
    line2 += "</text>\n";
    out += line2;
  }

  // ---------------------------------------------------------------- scene legend
  {
    double x = ml;
    const double y = scene_legend_y;
    x = FramesLegend(out, x, y, "frames: t = ", frames.empty() ? kNaN : traj[frames.front()].t,
                     frames.empty() ? kNaN : traj[frames.back()].t, frames.size(), N);
    Line(out, x, y, x + 22, y, "stroke=\"#555555\" stroke-width=\"1.2\"");
    x += 26;
    const std::string path_text = "contact path (" + std::to_string(kSweptSubsteps) + " samples a step, q linear)";
    Label(out, x, y + 4, path_text, "font-size=\"12\"");

    // Second line: where the impulses act, and the swept motion near the terrain.
    x = ml;
    const double y2 = scene_legend2_y;
    out += "<circle cx=\"" + Coord(x + 4) + "\" cy=\"" + Coord(y2) + "\" r=\"3.2\" fill=\"#555555\" "
           "stroke=\"#ffffff\" stroke-width=\"0.6\"/>\n";
    x += 12;
    const std::string marker_text = "contact where \xce\xbb_k acts: at q_{k+1}";
    Label(out, x, y2 + 4, marker_text, "font-size=\"12\"");
    x += TextWidth(marker_text, 12) + 16;
    Line(out, x, y2, x + 24, y2, "stroke=\"#333333\" stroke-width=\"1.4\" marker-end=\"url(#footfall-arrow-head)\"");
    x += 30;
    const std::string arrow_text = have_dt ? "force \xce\xbb/dt (n \xce\xbbn + t \xce\xbbt)" : "impulse n \xce\xbbn + t \xce\xbbt";
    Label(out, x, y2 + 4, arrow_text, "font-size=\"12\"");
    x += TextWidth(arrow_text, 12) + 16;
    out += "<circle cx=\"" + Coord(x + 3) + "\" cy=\"" + Coord(y2) + "\" r=\"1.6\" fill=\"#e08a00\"/>\n";
    x += 10;
    const std::string near_text = "swept point < 5 cm from the terrain";
    Label(out, x, y2 + 4, near_text, "font-size=\"12\"");
    x += TextWidth(near_text, 12) + 16;
    out += "<circle cx=\"" + Coord(x + 3) + "\" cy=\"" + Coord(y2) + "\" r=\"2.2\" fill=\"#d00000\"/>\n";
    x += 10;
    Label(out, x, y2 + 4, "inside the terrain", "font-size=\"12\"");
  }

  // ---------------------------------------------------------------- scene
  out += "<g clip-path=\"url(#footfall-scene-clip)\">\n";
  {
    // Terrain: its exact outline (vertical walls, rounded edges) between uniform samples.
    std::vector<Eigen::Vector2d> outline = terrain.Outline(x0, x1);
    for (int i = 0; i <= 400; ++i) {
      const double x = x0 + (x1 - x0) * i / 400.0;
      outline.emplace_back(x, terrain.Height(x));
    }
    std::stable_sort(outline.begin(), outline.end(), [](const auto& a, const auto& b) { return a.x() < b.x(); });
    std::vector<Eigen::Vector2d> profile;
    std::string poly;
    for (const auto& o : outline) {
      if (!Finite(o)) continue;
      const Eigen::Vector2d p(SX(o.x()), SZ(o.y()));
      if (!Finite(p)) continue;
      profile.push_back(p);
      poly += Coord(p.x()) + "," + Coord(p.y()) + " ";
    }
    if (profile.size() >= 2) {
      const double bottom = scene_bottom + 2;
      out += "<polygon points=\"" + Coord(profile.front().x()) + "," + Coord(bottom) + " " + poly +
             Coord(profile.back().x()) + "," + Coord(bottom) + "\" fill=\"#dddddd\" stroke=\"none\"/>\n";
      Polylines(out, profile, "fill=\"none\" stroke=\"#777777\" stroke-width=\"1.2\"");
    }
  }
  // Stick frames: the middle ones faint, then first and last strong on top.
  auto draw_frame = [&](size_t i, bool strong) {
    const int k = frames[i];
    out += "<g stroke=\"" + FrameColor(traj[k].t, tr, i, frames.size()) + "\" stroke-linecap=\"round\" opacity=\"" +
           (strong ? "1" : "0.45") + "\">\n";
    for (const auto& s : frame_segments[i]) {
      if (!(Finite(s.from) && Finite(s.to))) continue;
      const double rel = Finite(s.width) && s.width > 0.0 ? std::min(s.width, 20.0) : 2.0;
      const Eigen::Vector2d a = SP(s.from), b = SP(s.to);
      Line(out, a.x(), a.y(), b.x(), b.y(), "stroke-width=\"" + Fixed(rel * (strong ? 1.6 : 1.0), 2) + "\"");
    }
    out += "</g>\n";
  };
  for (size_t i = 1; i + 1 < frames.size(); ++i) draw_frame(i, false);
  if (!frames.empty()) draw_frame(0, true);
  if (frames.size() > 1) draw_frame(frames.size() - 1, true);

  // The swept motion near the terrain: one dot per pixel, the points inside the terrain red
  // on top (inside: distance below -1e-9 m, against round-off at a resting contact).
  {
    std::set<std::pair<long, long>> seen_near, seen_inside;
    std::string near_d, inside_d;
    for (const SweptPoint& sp : swept_near) {
      const Eigen::Vector2d p = SP(sp.p);
      if (!Finite(p)) continue;
      const bool inside = sp.distance < -1e-9;
      auto& seen = inside ? seen_inside : seen_near;
      const std::pair<long, long> cell(std::lround(p.x()), std::lround(p.y()));
      if (!seen.insert(cell).second) continue;
      (inside ? inside_d : near_d) += "M" + Coord(p.x()) + "," + Coord(p.y()) + "h0";
    }
    if (!near_d.empty())
      out += "<path class=\"footfall-swept-near\" d=\"" + near_d +
             "\" fill=\"none\" stroke=\"#e08a00\" stroke-width=\"3.2\" stroke-linecap=\"round\" "
             "stroke-opacity=\"0.55\"/>\n";
    if (!inside_d.empty())
      out += "<path class=\"footfall-swept-inside\" d=\"" + inside_d +
             "\" fill=\"none\" stroke=\"#d00000\" stroke-width=\"4.4\" stroke-linecap=\"round\"/>\n";
  }
  // Contact paths (the swept samples), the contacts where each impulse acts (q_{k+1}) and
  // the force arrows there.
  double force_max = 0.0;
  for (int c = 0; c < nc_model; ++c)
    for (int k = 0; k + 1 < N; ++k)
      if (active(c, k) && Finite(act_impulse[c][k]) && Finite(act_point[c][k]))
        force_max = std::max(force_max, act_impulse[c][k].norm());
  const double arrow_px = std::min(0.3 * scene_h, 90.0);  // the largest force's arrow
  for (int c = 0; c < nc_model; ++c) {
    std::vector<Eigen::Vector2d> pts;
    pts.reserve(swept_path[c].size());
    for (const auto& w : swept_path[c]) pts.push_back(Finite(w) ? SP(w) : nan2);
    Polylines(out, pts,
              std::string("class=\"footfall-contact-path\" fill=\"none\" stroke=\"") + ContactColor(c) +
                  "\" stroke-width=\"1.1\" stroke-opacity=\"0.9\" stroke-linejoin=\"round\"");
    std::string arrows, dots;
    for (int k = 0; k + 1 < N; ++k) {
      if (!active(c, k) || !Finite(act_point[c][k])) continue;
      const Eigen::Vector2d p = SP(act_point[c][k]);
      if (!Finite(p)) continue;
      dots += "<circle class=\"footfall-contact-marker\" cx=\"" + Coord(p.x()) + "\" cy=\"" + Coord(p.y()) +
              "\" r=\"3.2\"><title>" +
              Xml("contact " + std::to_string(c) + ", step " + std::to_string(k) + " \xe2\x86\x92 " +
                  std::to_string(k + 1) + ": acts at (" + Text(act_point[c][k].x()) + ", " +
                  Text(act_point[c][k].y()) + ") m") +
              "</title></circle>\n";
      ForceArrow(arrows, p, act_impulse[c][k], force_max, arrow_px);
    }
    ImpulseGroups(out, arrows, dots, ContactColor(c));
  }
  out += "</g>\n";
  // Scene axes (metres).
  WorldAxes(out, scene_map, pw, scene_h, x0, x1, z0, z1, 10, "x (m)", "z (m)", 16);

  // ---------------------------------------------------------------- time plots
  // Knot k's phi is phi(q_k), at t_k. Step k's impulse acts at q_{k+1} (the contact frame and
  // the complementarity with phi(q_{k+1})), so it is plotted at t_{k+1}: a landing's force
  // appears where its phi reaches zero.
  auto knot_end = [&](int k) {
    if (k + 1 < N && Finite(traj[k + 1].t)) return traj[k + 1].t;
    return Finite(traj[k].t) ? traj[k].t + (have_dt ? dt : 0.0) : kNaN;
  };
  const bool have_mu = Finite(options.mu) && options.mu >= 0.0;
  auto friction_force = [&](int c, int k) {
    const double lt = entry(traj[k].lambda_t, c);
    return have_dt ? lt / dt : lt;
  };
  auto friction_limit = [&](int c, int k) { return have_mu ? options.mu * force(c, k) : kNaN; };
  const TimeAxis ax{tplot.lo, tplot.hi, ml, pw};
  Range phi_r, f_r, ft_r, slip_r;
  phi_r.Add(0.0);
  f_r.Add(0.0);
  ft_r.Add(0.0);
  for (int c = 0; c < nc; ++c)
    for (int k = 0; k < N; ++k) {
      phi_r.Add(phi(c, k));
      if (k + 1 < N || N == 1) {
        f_r.Add(force(c, k));
        ft_r.Add(friction_force(c, k));
        ft_r.Add(friction_limit(c, k));
        ft_r.Add(-friction_limit(c, k));
      }
      if (Finite(slip[c][k]) && slip[c][k] > 0.0) slip_r.Add(std::log10(slip[c][k]));
    }
  PlotBox phi_box{phi_top, plot_h, Padded(phi_r, 0.06, -0.01, 0.01)};
  // Room at the top of the phi plot for one schedule lane per contact.
  const double lane_h = 4.0, lane_gap = 1.5;
  const double lanes_px = std::min(0.4 * plot_h, nc * (lane_h + lane_gap) + 3.0);
  {
    const double span = phi_box.y.hi - phi_box.y.lo;
    phi_box.y.hi += span * lanes_px / (plot_h - lanes_px);
  }
  PlotBox f_box{force_top, plot_h, Padded(f_r, 0.06, -1.0, 1.0)};
  if (f_r.span() == 0.0) f_box.y = {-0.05, 1.0};  // all-zero forces: show the zero line near the bottom
  PlotBox ft_box{friction_top, plot_h, Padded(ft_r, 0.06, -1.0, 1.0)};
  if (ft_r.span() == 0.0) ft_box.y = {-1.0, 1.0};
  // Slip speed on a log scale from 0.1 mm/s (slower is drawn there) to the fastest decade.
  constexpr double kSlipFloor = -4.0;
  PlotBox slip_box{slip_top, plot_h, {kSlipFloor, std::max(0.0, slip_r.empty() ? 0.0 : std::ceil(slip_r.hi - 1e-9))}};
  auto slip_y = [&](double v) { return slip_box.Y(std::max(kSlipFloor, std::log10(std::max(v, 1e-300)))); };

  // Contact phases: the knots t_{k+1} where an impulse acts (a phase of one step gets a
  // narrow band centred on its knot).
  std::string bands, lanes;
  for (int c = 0; c < nc; ++c) {
    int k = 0;
    while (k < N) {
      if (!active(c, k) || !Finite(knot_end(k))) {
        ++k;
        continue;
      }
      int e = k;
      while (e + 1 < N && active(c, e + 1) && Finite(knot_end(e + 1))) ++e;
      double xa = ax.X(std::clamp(knot_end(k), ax.t0, ax.t1)), xb = ax.X(std::clamp(knot_end(e), ax.t0, ax.t1));
      if (xb - xa < 3.0) {
        const double mid = 0.5 * (xa + xb);
        xa = mid - 1.5;
        xb = mid + 1.5;
      }
      const std::string attrs = std::string("class=\"footfall-contact-phase\" fill=\"") + ContactColor(c) +
                                "\" fill-opacity=\"0.14\"";
      for (const PlotBox* box : {&phi_box, &f_box, &ft_box, &slip_box})
        Rect(bands, xa, box->top, xb - xa, box->height, attrs);
      if ((c + 1) * (lane_h + lane_gap) <= lanes_px)
        Rect(lanes, xa, phi_box.top + 1.5 + c * (lane_h + lane_gap), xb - xa, lane_h,
             std::string("fill=\"") + ContactColor(c) + "\"");
      k = e + 1;
    }
  }
  out += "<g stroke=\"none\">\n" + bands + "</g>\n";

  AxisFrameAndTicks(out, ax, phi_box, false, "\xcf\x86 (m)", 16);
  AxisFrameAndTicks(out, ax, f_box, false, have_dt ? "\xce\xbbn/dt (N)" : "\xce\xbbn (N s)", 16);
  AxisFrameAndTicks(out, ax, ft_box, false, have_dt ? "\xce\xbbt/dt (N)" : "\xce\xbbt (N s)", 16);
  AxisFrameAndTicks(out, ax, slip_box, true, "|v_t| (m/s)", 16, true);
  Label(out, ml + 0.5 * pw, slip_top + plot_h + 34, "time (s)", "font-size=\"12\" text-anchor=\"middle\"");
  if (!lanes.empty()) out += "<g stroke=\"none\">\n" + lanes + "</g>\n";

  // Captions: what each plot shows and at which time.
  const std::string per = have_dt ? "/dt" : "";
  Label(out, ml, phi_top - 7, "\xcf\x86(q_k): signed distance of each contact to the terrain, at t_k",
        "font-size=\"12\" fill=\"#333333\"");
  Label(out, ml, force_top - 7,
        "\xce\xbbn_k" + per + ": normal " + (have_dt ? "force" : "impulse") +
            " of step k \xe2\x86\x92 k+1, plotted at t_{k+1} (it acts at q_{k+1}, where \xcf\x86 = 0)",
        "font-size=\"12\" fill=\"#333333\"");
  Label(out, ml, friction_top - 7,
        "\xce\xbbt_k" + per + ": friction of step k \xe2\x86\x92 k+1 at t_{k+1} (along t at q_{k+1}); " +
            (have_mu ? "dashed: \xc2\xb1\xce\xbc \xce\xbbn" + per + ", \xce\xbc = " + Text(options.mu)
                     : std::string("friction limit not drawn (\xce\xbc not given)")),
        "font-size=\"12\" fill=\"#333333\" class=\"footfall-friction-caption\"");
  int sliding_steps = 0;
  double sliding_max = 0.0;
  for (int c = 0; c < nc; ++c)
    for (int k = 0; k + 1 < N; ++k)
      if (sliding(c, k)) {
        ++sliding_steps;
        sliding_max = std::max(sliding_max, slip[c][k]);
      }
  {
    std::string cap = "<text x=\"" + Coord(ml) + "\" y=\"" + Coord(slip_top - 7) +
                      "\" font-size=\"12\" fill=\"#333333\">" +
                      Xml("slip speed |t \xc2\xb7 J(q_{k+1}) v_{k+1}| at t_{k+1} (log scale) \xc2\xb7 ");
    if (sliding_steps > 0)
      cap += "<tspan class=\"footfall-sliding-warning\" font-weight=\"bold\" fill=\"#d00000\">" +
             Xml("sliding in contact (> 1 cm/s, \xce\xbbn > 0): " + std::to_string(sliding_steps) +
                 " steps, up to " + Text(sliding_max, 3) + " m/s") +
             "</tspan>";
    else
      cap += "<tspan fill=\"#1a7f37\">" + Xml("no sliding in contact (\xe2\x89\xa4 1 cm/s while \xce\xbbn > 0)") +
             "</tspan>";
    out += cap + "</text>\n";
  }
  // The sliding threshold on the slip plot.
  Line(out, ax.x0, slip_y(kSlidingSpeed), ax.x0 + ax.width, slip_y(kSlidingSpeed),
       "stroke=\"#d00000\" stroke-width=\"1\" stroke-dasharray=\"2,3\" stroke-opacity=\"0.7\"");

  for (int c = 0; c < nc; ++c) {
    const std::string attrs = std::string("fill=\"none\" stroke=\"") + ContactColor(c) +
                              "\" stroke-width=\"1.6\" stroke-linejoin=\"round\"";
    std::vector<Eigen::Vector2d> pts;
    for (int k = 0; k < N; ++k) {
      const double v = phi(c, k);
      pts.push_back(Finite(v) && Finite(traj[k].t) ? Eigen::Vector2d(ax.X(traj[k].t), phi_box.Y(v)) : nan2);
    }
    Polylines(out, pts, attrs);
    // Step values at t_{k+1}.
    auto step_curve = [&](const PlotBox& box, auto value) {
      std::vector<Eigen::Vector2d> curve;
      for (int k = 0; k + 1 < N; ++k) {
        const double v = value(k), t = knot_end(k);
        curve.push_back(Finite(v) && Finite(t) ? Eigen::Vector2d(ax.X(t), box.Y(v)) : nan2);
      }
      return curve;
    };
    Polylines(out, step_curve(f_box, [&](int k) { return force(c, k); }), "class=\"footfall-normal-force\" " + attrs);
    if (have_mu) {
      const std::string dashed = std::string("class=\"footfall-friction-limit\" fill=\"none\" stroke=\"") +
                                 ContactColor(c) + "\" stroke-width=\"1.1\" stroke-dasharray=\"5,3\"";
      Polylines(out, step_curve(ft_box, [&](int k) { return friction_limit(c, k); }), dashed);
      Polylines(out, step_curve(ft_box, [&](int k) { return -friction_limit(c, k); }), dashed);
    }
    Polylines(out, step_curve(ft_box, [&](int k) { return friction_force(c, k); }),
              "class=\"footfall-friction-force\" " + attrs);
    // Slip: faint in flight, strong in contact, sliding knots as warning dots.
    std::vector<Eigen::Vector2d> all, in_contact;
    for (int k = 0; k + 1 < N; ++k) {
      const double t = knot_end(k);
      const bool ok = Finite(slip[c][k]) && Finite(t);
      const Eigen::Vector2d p = ok ? Eigen::Vector2d(ax.X(t), slip_y(slip[c][k])) : nan2;
      all.push_back(p);
      in_contact.push_back(active(c, k) ? p : nan2);
    }
    Polylines(out, all, "class=\"footfall-slip\" " + attrs + " stroke-opacity=\"0.35\"");
    Polylines(out, in_contact, "class=\"footfall-slip-in-contact\" " + attrs);
    std::string dots;
    for (int k = 0; k + 1 < N; ++k)
      if (sliding(c, k) && Finite(all[k]))
        dots += "<circle class=\"footfall-sliding\" cx=\"" + Coord(all[k].x()) + "\" cy=\"" + Coord(all[k].y()) +
                "\" r=\"3.2\"/>\n";
    if (!dots.empty()) out += "<g fill=\"#d00000\" stroke=\"#ffffff\" stroke-width=\"0.6\">\n" + dots + "</g>\n";
  }

  // Legend for the time plots.
  {
    double x = ml;
    const double y = legend_y;
    for (int c = 0; c < nc; ++c) {
      Line(out, x, y, x + 22, y, std::string("stroke=\"") + ContactColor(c) + "\" stroke-width=\"2\"");
      const std::string name = "contact " + std::to_string(c);
      Label(out, x + 26, y + 4, name, "font-size=\"12\"");
      x += 26 + TextWidth(name, 12) + 14;
    }
    Rect(out, x, y - 6, 22, 12, std::string("fill=\"") + ContactColor(0) + "\" fill-opacity=\"0.25\"");
    Rect(out, x, y - 6, 22, 3, std::string("fill=\"") + ContactColor(0) + "\"");
    const std::string phase =
        lambda_max > 0.0
            ? "contact phase: the knots t_{k+1} where \xce\xbbn_k > 1e-6 max \xce\xbbn (shaded; bar in the contact's colour)"
            : "no contact phase (all \xce\xbbn zero)";
    Label(out, x + 26, y + 4, phase, "font-size=\"12\"");
  }

  out += "</svg>";
  return out;
}

void WriteMotionSvg(const Plan& plan, const ContactModel& model, const Terrain& terrain, const SvgOptions& options,
                    const std::string& path) {
  const std::string text = RenderMotionSvg(plan, model, terrain, options) + "\n";
  WriteFileAtomically(path, text);
}

void WriteMotionSvg(const Plan& plan, const ContactModel& model, const Terrain& terrain, const std::string& path) {
  WriteMotionSvg(plan, model, terrain, SvgOptions{}, path);
}

}  // namespace footfall::cito
