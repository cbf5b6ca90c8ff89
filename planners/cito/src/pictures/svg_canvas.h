#pragma once
/// @file svg_canvas.h
/// @brief The drawing primitives the plan pictures share (svg.cc: the planar models,
/// quadruped_svg.cc: the quadruped): number and text formatting that keeps the SVG valid
/// (never "nan", XML-escaped, UTF-8), colours, ranges and round ticks, polylines broken at
/// non-finite points, lines, rectangles, labels, time-plot axes, equal-scale world maps and
/// their fitting, evenly spaced frames and their legend, force arrows, the header lines and the
/// atomic file write. Private to the library (src/).
///
/// Every number that reaches the SVG text passes through Coord() or Text(), and every
/// point through a finiteness test, so NaN/inf in a plan never produce invalid markup.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "footfall/cito/plan/plan.h"

namespace footfall::cito::svg_canvas {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr const char* kFont = "Helvetica, Arial, sans-serif";

inline bool Finite(double x) { return std::isfinite(x); }
inline bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

/// Fixed-point text of a finite number (locale independent; never "-0").
inline std::string Fixed(double x, int decimals) {
  if (!Finite(x)) return "0";
  if (std::abs(x) < 0.5 * std::pow(10.0, -decimals)) x = 0.0;
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) return "0";
  return std::string(buf, r.ptr);
}

/// A pixel coordinate.
inline std::string Coord(double x) { return Fixed(x, 2); }

/// A value for a person to read: 4 significant digits, "n/a" when not finite.
inline std::string Text(double x, int significant = 4) {
  if (!Finite(x)) return "n/a";
  if (x == 0.0) return "0";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, significant);
  if (r.ec != std::errc()) return "n/a";
  return std::string(buf, r.ptr);
}

/// Text content or attribute value, XML-escaped; control characters XML 1.0 cannot hold
/// become '?'.
inline std::string Escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (u < 0x20 && ch != '\t' && ch != '\n' && ch != '\r')
          out += '?';
        else if (ch == '\n' || ch == '\r' || ch == '\t')
          out += ' ';
        else
          out += ch;
    }
  }
  return out;
}

/// Drops bytes that cannot be UTF-8 so that the SVG stays well-formed.
inline std::string ValidUtf8(const std::string& s) {
  std::string out;
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size();
    for (int k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 0x2;
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

inline std::string Xml(const std::string& s) { return Escape(ValidUtf8(s)); }

struct Rgb {
  double r, g, b;
};

inline std::string Hex(const Rgb& c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0))); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

/// Early (blue) to late (red), through a muted purple.
inline std::string TimeColor(double f) {
  f = Finite(f) ? std::clamp(f, 0.0, 1.0) : 0.0;
  const Rgb a{40, 90, 200}, m{140, 70, 160}, b{205, 40, 35};
  const Rgb& lo = f < 0.5 ? a : m;
  const Rgb& hi = f < 0.5 ? m : b;
  const double s = f < 0.5 ? 2.0 * f : 2.0 * f - 1.0;
  return Hex({lo.r + s * (hi.r - lo.r), lo.g + s * (hi.g - lo.g), lo.b + s * (hi.b - lo.b)});
}

/// Per-contact colours (ColorBrewer Dark2): distinct from the blue-red time gradient.
inline const char* ContactColor(int c) {
  static constexpr std::array<const char*, 8> kColors = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a",
                                                         "#66a61e", "#e6ab02", "#a6761d", "#666666"};
  return kColors[static_cast<size_t>(c) % kColors.size()];
}

struct Range {
  double lo = kInf, hi = -kInf;
  void Add(double x) {
    if (Finite(x)) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  bool empty() const { return !(lo <= hi); }
  double span() const { return empty() ? 0.0 : hi - lo; }
};

/// Widens a range that is empty or a single value so that it can be mapped to pixels.
inline Range Padded(Range r, double rel_pad, double fallback_lo, double fallback_hi) {
  if (r.empty()) return {fallback_lo, fallback_hi};
  double span = r.hi - r.lo;
  if (!(span > 1e-12 * std::max(1.0, std::abs(r.hi)))) {
    const double w = std::max(1e-3, 0.1 * std::abs(r.hi));
    return {r.lo - w, r.hi + w};
  }
  return {r.lo - rel_pad * span, r.hi + rel_pad * span};
}

struct Ticks {
  std::vector<double> values;
  double step = 1.0;
};

/// About `target` round values (1, 2, 5 x 10^k apart) within [lo, hi].
inline Ticks NiceTicks(double lo, double hi, int target = 5) {
  Ticks t;
  if (!(Finite(lo) && Finite(hi) && hi > lo)) return t;
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  t.step = (r < 1.5 ? 1.0 : r < 3.0 ? 2.0 : r < 7.0 ? 5.0 : 10.0) * mag;
  if (!(Finite(t.step) && t.step > 0.0)) return t;
  const double first = std::ceil(lo / t.step - 1e-9);
  for (int i = 0; i < 60; ++i) {
    double v = (first + i) * t.step;
    if (v > hi + 1e-9 * t.step) break;
    if (std::abs(v) < 1e-9 * t.step) v = 0.0;
    t.values.push_back(v);
  }
  return t;
}

/// Tick label: as many decimals as the step needs.
inline std::string TickLabel(double v, double step) {
  const double big = std::max(std::abs(v), step);
  if (big >= 1e5 || step < 1e-4) return Text(v, 3);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return Fixed(v, decimals);
}

/// Appends <polyline>s through the points, broken wherever a point is not finite.
inline void Polylines(std::string& out, const std::vector<Eigen::Vector2d>& pts, const std::string& attrs) {
  std::string run;
  int n = 0;
  auto flush = [&] {
    if (n >= 2) out += "<polyline points=\"" + run + "\" " + attrs + "/>\n";
    run.clear();
    n = 0;
  };
  for (const auto& p : pts) {
    if (!Finite(p)) {
      flush();
      continue;
    }
    if (n > 0) run += ' ';
    run += Coord(p.x()) + "," + Coord(p.y());
    ++n;
  }
  flush();
}

inline void Line(std::string& out, double x1, double y1, double x2, double y2, const std::string& attrs) {
  if (!(Finite(x1) && Finite(y1) && Finite(x2) && Finite(y2))) return;
  out += "<line x1=\"" + Coord(x1) + "\" y1=\"" + Coord(y1) + "\" x2=\"" + Coord(x2) + "\" y2=\"" + Coord(y2) +
         "\" " + attrs + "/>\n";
}

inline void Rect(std::string& out, double x, double y, double w, double h, const std::string& attrs) {
  if (!(Finite(x) && Finite(y) && Finite(w) && Finite(h)) || w < 0 || h < 0) return;
  out += "<rect x=\"" + Coord(x) + "\" y=\"" + Coord(y) + "\" width=\"" + Coord(w) + "\" height=\"" + Coord(h) +
         "\" " + attrs + "/>\n";
}

inline void Label(std::string& out, double x, double y, const std::string& text, const std::string& attrs = "") {
  if (!(Finite(x) && Finite(y))) return;
  out += "<text x=\"" + Coord(x) + "\" y=\"" + Coord(y) + "\"" + (attrs.empty() ? "" : " " + attrs) + ">" +
         Xml(text) + "</text>\n";
}

/// Rotated (reading upwards) axis label centred at (x, y).
inline void VerticalLabel(std::string& out, double x, double y, const std::string& text) {
  out += "<text transform=\"translate(" + Coord(x) + "," + Coord(y) +
         ") rotate(-90)\" text-anchor=\"middle\" font-size=\"12\">" + Xml(text) + "</text>\n";
}

/// Rough width of a text in px at the given font size (for laying out legends).
inline double TextWidth(const std::string& s, double font_size) {
  size_t chars = 0;
  for (unsigned char c : s) chars += (c & 0xC0) != 0x80;  // count UTF-8 code points
  return 0.56 * font_size * static_cast<double>(chars);
}

inline std::string SvgOpen(double w, double h) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + Fixed(w, 0) + "\" height=\"" +
         Fixed(h, 0) + "\" viewBox=\"0 0 " + Fixed(w, 0) + " " + Fixed(h, 0) + "\" font-family=\"" + kFont +
         "\">\n";
}

/// Text(x) followed by a unit, or just "n/a".
inline std::string WithUnit(double x, int significant, const std::string& unit) {
  return Finite(x) ? Text(x, significant) + " " + unit : std::string("n/a");
}

inline std::string OrDash(const std::string& s) { return s.empty() ? std::string("-") : s; }

/// A time plot: value(c, k) per contact as a line (steps: piecewise constant over k -> k+1).
struct TimeAxis {
  double t0, t1, x0, width;
  double X(double t) const { return x0 + (t - t0) / (t1 - t0) * width; }
};

struct PlotBox {
  double top, height;
  Range y;
  double Y(double v) const { return top + (y.hi - v) / (y.hi - y.lo) * height; }
};

/// Frame, grid and ticks of a time plot. With `log10_values` the plot's values are log10 of
/// the quantity: ticks at the decades, labelled with the quantity (0.001, 0.01, ...).
inline void AxisFrameAndTicks(std::string& out, const TimeAxis& ax, const PlotBox& box, bool time_labels,
                       const std::string& y_label, double y_label_x, bool log10_values = false) {
  // Grid and y ticks.
  out += "<g font-size=\"11\" fill=\"#333333\">\n";
  Ticks yt;
  if (log10_values) {
    for (double v = std::ceil(box.y.lo - 1e-9); v <= box.y.hi + 1e-9 && yt.values.size() < 30; v += 1.0)
      yt.values.push_back(v);
  } else {
    yt = NiceTicks(box.y.lo, box.y.hi, 4);
  }
  for (double v : yt.values) {
    const double y = box.Y(v);
    const bool zero_line = !log10_values && v == 0.0;
    Line(out, ax.x0, y, ax.x0 + ax.width, y,
         zero_line ? "stroke=\"#888888\" stroke-width=\"1\"" : "stroke=\"#e4e4e4\" stroke-width=\"1\"");
    Line(out, ax.x0 - 4, y, ax.x0, y, "stroke=\"#333333\" stroke-width=\"1\"");
    Label(out, ax.x0 - 7, y + 4,
          log10_values ? Fixed(std::pow(10.0, v), std::max(0, static_cast<int>(-v))) : TickLabel(v, yt.step),
          "text-anchor=\"end\"");
  }
  const Ticks tt = NiceTicks(ax.t0, ax.t1, 8);
  for (double t : tt.values) {
    const double x = ax.X(t);
    Line(out, x, box.top, x, box.top + box.height, "stroke=\"#eeeeee\" stroke-width=\"1\"");
    Line(out, x, box.top + box.height, x, box.top + box.height + 4, "stroke=\"#333333\" stroke-width=\"1\"");
    if (time_labels) Label(out, x, box.top + box.height + 17, TickLabel(t, tt.step), "text-anchor=\"middle\"");
  }
  out += "</g>\n";
  Rect(out, ax.x0, box.top, ax.width, box.height, "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"");
  VerticalLabel(out, y_label_x, box.top + 0.5 * box.height, y_label);
}


/// The picture of a plan with no knots: its model (or `title`) and status.
inline std::string EmptySvg(const Plan& plan, const std::string& title) {
  const std::string head = title.empty() ? (plan.model.empty() ? std::string("plan") : plan.model) : title;
  std::string out = SvgOpen(360, 64);
  out += "<title>" + Xml(head + ": empty plan") + "</title>\n";
  out += "<rect x=\"0\" y=\"0\" width=\"360\" height=\"64\" fill=\"#ffffff\"/>\n";
  Label(out, 12, 26, head, "font-size=\"14\" font-weight=\"bold\"");
  Label(out, 12, 48, "empty plan (no knots); status " + (plan.status.empty() ? std::string("-") : plan.status),
        "font-size=\"12\" fill=\"#555555\"");
  out += "</svg>";
  return out;
}

/// The picture's heading: `title`, or "<model>: <status>".
inline std::string Heading(const Plan& plan, const std::string& title) {
  return title.empty() ? OrDash(plan.model) + ": " + OrDash(plan.status) : title;
}

/// The opening of a header line's <text> at (x, y), for content with <tspan>s (close it with
/// "</text>\n").
inline std::string InfoLineOpen(double x, double y) {
  return "<text x=\"" + Coord(x) + "\" y=\"" + Coord(y) + "\" font-size=\"12\" fill=\"#333333\">";
}

/// The first header line: model, status (green when solved or acceptable), strategy, solver,
/// cost, iterations, solve time.
inline void SummaryLine(std::string& out, const Plan& plan, double x, double y) {
  const bool good = plan.status == "solved" || plan.status == "acceptable";
  std::string line1 = InfoLineOpen(x, y);
  line1 += "model " + Xml(OrDash(plan.model)) + " \xc2\xb7 status <tspan font-weight=\"bold\" fill=\"" +
           std::string(good ? "#1a7f37" : "#c62828") + "\">" + Xml(OrDash(plan.status)) + "</tspan>";
  line1 += Xml(" \xc2\xb7 strategy " + OrDash(plan.strategy) + " \xc2\xb7 solver " + OrDash(plan.solver) +
               " \xc2\xb7 cost " + Text(plan.cost, 6) + " \xc2\xb7 " + std::to_string(plan.iterations) +
               " iterations \xc2\xb7 solve time " + WithUnit(plan.solve_time_s, 3, "s"));
  line1 += "</text>\n";
  out += line1;
}

/// The picture's white background (W x H) and the header's start at x: the heading (bold, at
/// y 24) and SummaryLine (at y 44).
inline void HeaderStart(std::string& out, double W, double H, const std::string& heading, const Plan& plan, double x) {
  Rect(out, 0, 0, W, H, "fill=\"#ffffff\"");
  Label(out, x, 24, heading, "font-size=\"17\" font-weight=\"bold\"");
  SummaryLine(out, plan, x, 44);
}

/// "valid" in green or "not valid" in red, bold (inside a <text>).
inline std::string ValidityTspan(bool valid) {
  return std::string("<tspan font-weight=\"bold\" fill=\"") + (valid ? "#1a7f37\">valid" : "#c62828\">not valid") +
         "</tspan>";
}

/// The <marker> of the force arrows' heads (for <defs>; used as url(#footfall-arrow-head)).
inline std::string ArrowHeadMarker() {
  return "<marker id=\"footfall-arrow-head\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" "
         "markerHeight=\"7\" markerUnits=\"userSpaceOnUse\" orient=\"auto\"><path d=\"M0,1 L10,5 L0,9 z\" "
         "fill=\"#333333\"/></marker>\n";
}

/// A <clipPath> of one rectangle (for <defs>).
inline std::string ClipRect(const std::string& id, double x, double y, double w, double h) {
  return "<clipPath id=\"" + id + "\"><rect x=\"" + Coord(x) + "\" y=\"" + Coord(y) + "\" width=\"" + Coord(w) +
         "\" height=\"" + Coord(h) + "\"/></clipPath>\n";
}

/// World (m) to pixels at one scale for both axes: x to the right from `left`, the vertical
/// world axis up from the pixel row `top` (where it is y1).
struct WorldMap {
  double left, top, x0, y1, scale;
  double X(double x) const { return left + (x - x0) * scale; }
  double Y(double y) const { return top + (y1 - y) * scale; }
  /// The map's text for <desc>: "x_px = a + s x; y_px = b - s z (x, z in m)" with the
  /// vertical axis named `vertical`.
  std::string Desc(const std::string& vertical) const {
    return "x_px = " + Text(left - x0 * scale, 12) + " + " + Text(scale, 12) + " x; y_px = " +
           Text(top + y1 * scale, 12) + " - " + Text(scale, 12) + " " + vertical + " (x, " + vertical + " in m)";
  }
};

/// Frame, ticks and axis labels of a world view of width x height px over [x0, x1] x [y0, y1]:
/// about `x_ticks` ticks along x, one per 60 px (at least 2) vertically.
inline void WorldAxes(std::string& out, const WorldMap& map, double width, double height, double x0, double x1,
                      double y0, double y1, int x_ticks, const std::string& x_label, const std::string& y_label,
                      double y_label_x) {
  const double bottom = map.top + height;
  Rect(out, map.left, map.top, width, height, "fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"");
  out += "<g font-size=\"11\" fill=\"#333333\">\n";
  const Ticks xt = NiceTicks(x0, x1, x_ticks);
  for (double v : xt.values) {
    const double x = map.X(v);
    Line(out, x, bottom, x, bottom + 4, "stroke=\"#333333\" stroke-width=\"1\"");
    Label(out, x, bottom + 16, TickLabel(v, xt.step), "text-anchor=\"middle\"");
  }
  const Ticks yt = NiceTicks(y0, y1, std::max(2, static_cast<int>(height / 60.0)));
  for (double v : yt.values) {
    const double y = map.Y(v);
    Line(out, map.left - 4, y, map.left, y, "stroke=\"#333333\" stroke-width=\"1\"");
    Label(out, map.left - 7, y + 4, TickLabel(v, yt.step), "text-anchor=\"end\"");
  }
  out += "</g>\n";
  Label(out, map.left + 0.5 * width, bottom + 31, x_label, "font-size=\"12\" text-anchor=\"middle\"");
  VerticalLabel(out, y_label_x, map.top + 0.5 * height, y_label);
}

/// The early (blue) to late (red) gradient of TimeColor, for <defs> (url(#footfall-time-gradient)).
inline std::string TimeGradient() {
  std::string out = "<linearGradient id=\"footfall-time-gradient\" x1=\"0\" y1=\"0\" x2=\"1\" y2=\"0\">";
  for (int i = 0; i <= 4; ++i)
    out += "<stop offset=\"" + Fixed(i / 4.0, 2) + "\" stop-color=\"" + TimeColor(i / 4.0) + "\"/>";
  out += "</linearGradient>\n";
  return out;
}

/// At most `most` of `knots` (ascending), evenly spaced, the first and the last included.
inline std::vector<int> EvenlySpaced(const std::vector<int>& knots, int most) {
  std::vector<int> frames;
  most = std::max(0, most);
  if (!knots.empty() && most > 0) {
    const int n = std::min<int>(most, static_cast<int>(knots.size()));
    for (int i = 0; i < n; ++i) {
      const size_t idx = n == 1 ? 0 : static_cast<size_t>(std::lround(i * (knots.size() - 1.0) / (n - 1.0)));
      if (frames.empty() || frames.back() != knots[idx]) frames.push_back(knots[idx]);
    }
  }
  return frames;
}

/// The colour of frame i of n at time t: TimeColor of t within `times`, or of i / (n - 1)
/// where the times do not tell.
inline std::string FrameColor(double t, const Range& times, size_t i, size_t n) {
  const double f = times.span() > 0.0 && Finite(t) ? (t - times.lo) / times.span()
                   : n > 1                         ? static_cast<double>(i) / (n - 1.0)
                                                   : 0.0;
  return TimeColor(f);
}

/// The frames' legend at (x, y): "<label> <first time>", the time gradient, "<last time> (n of
/// N knots)". Returns the x after it.
inline double FramesLegend(std::string& out, double x, double y, const std::string& label, double t_first,
                           double t_last, size_t frames, size_t knots) {
  const std::string t0s = label + WithUnit(t_first, 4, "s");
  Label(out, x, y + 4, t0s, "font-size=\"12\"");
  x += TextWidth(t0s, 12) + 6;
  Rect(out, x, y - 5, 70, 10, "fill=\"url(#footfall-time-gradient)\" stroke=\"#999999\" stroke-width=\"0.5\"");
  x += 76;
  const std::string t1s = WithUnit(t_last, 4, "s") + " (" + std::to_string(frames) + " of " + std::to_string(knots) +
                          " knots)";
  Label(out, x, y + 4, t1s, "font-size=\"12\"");
  return x + TextWidth(t1s, 12) + 18;
}

/// The vertical extent of a world view for FitEqualScale: [lo, hi] (m), at most max_px and at
/// least min_px high; the room added to reach min_px goes `below` under the motion and `above`
/// over it (fractions that add up to 1).
struct ViewExtent {
  double lo, hi;
  double max_px, min_px;
  double below, above;
};

/// One scale (px/m) for x and the vertical axis of every view: the largest at which [x0, x1]
/// fits `width` and no view is higher than its max_px (100 where that is not finite); then
/// [x0, x1] widened, centred, to fill the width, and every view to its min_px.
inline double FitEqualScale(double width, double& x0, double& x1, const std::vector<ViewExtent*>& views) {
  double scale = width / (x1 - x0);
  for (const ViewExtent* v : views) scale = std::min(scale, v->max_px / (v->hi - v->lo));
  if (!(Finite(scale) && scale > 0.0)) scale = 100.0;
  const double extra_x = width / scale - (x1 - x0);
  x0 -= 0.5 * extra_x;
  x1 += 0.5 * extra_x;
  for (ViewExtent* v : views) {
    const double extra = v->min_px / scale - (v->hi - v->lo);
    if (extra > 0.0) {
      v->lo -= v->below * extra;
      v->hi += v->above * extra;
    }
  }
  return scale;
}

/// Appends the <line> of a force arrow (for a group with the arrow-head marker) from the pixel
/// p along the world vector f (horizontal, vertical): arrow_px long for the largest force
/// force_max, at least 6 px; nothing for a force below 1e-3 force_max or one not finite.
inline void ForceArrow(std::string& out, const Eigen::Vector2d& p, const Eigen::Vector2d& f, double force_max,
                       double arrow_px) {
  if (!(force_max > 0.0 && Finite(f) && f.norm() > 1e-3 * force_max)) return;
  const double len = arrow_px * f.norm() / force_max;
  const Eigen::Vector2d d(f.x() / f.norm(), -f.y() / f.norm());  // screen y points down
  const Eigen::Vector2d e = p + std::max(len, 6.0) * d;
  Line(out, p.x(), p.y(), e.x(), e.y(), "");
}

/// Appends <g attrs> body </g> when the body is not empty.
inline void Group(std::string& out, const std::string& attrs, const std::string& body) {
  if (!body.empty()) out += "<g " + attrs + ">\n" + body + "</g>\n";
}

/// Appends a contact's force arrows (ForceArrow lines: grey, with the arrow head) and over them
/// its markers where the impulses act (circles, filled in `colour`).
inline void ImpulseGroups(std::string& out, const std::string& arrows, const std::string& markers,
                          const std::string& colour) {
  Group(out,
        "class=\"footfall-force-arrows\" stroke=\"#333333\" stroke-width=\"1.3\" stroke-opacity=\"0.7\" "
        "marker-end=\"url(#footfall-arrow-head)\"",
        arrows);
  Group(out, "fill=\"" + colour + "\" stroke=\"#ffffff\" stroke-width=\"0.6\"", markers);
}

/// Writes `text` to `path` atomically (path + ".tmp", then rename); throws std::runtime_error
/// naming the file.
inline void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write SVG file '" + path + "': cannot open '" + tmp +
                               "': " + std::strerror(errno));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      const std::string err = std::strerror(errno);
      out.close();
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write SVG file '" + path + "': write to '" + tmp + "' failed: " + err);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write SVG file '" + path + "': rename from '" + tmp + "' failed: " + err);
  }
}

}  // namespace footfall::cito::svg_canvas
