// Line plots and the (phi_b, phi_s) phase diagram (Pica Ciamarra et al. 2005, Fig. 3a) drawn with
// cairo image surfaces. Axis ranges come from the finite data (positive data on log axes) rounded
// outwards to a 1-2-5 tick or a decade; everything is mapped to pixels once through PlotFrame.
#include "app/report/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <utility>

#include "common/atomic_file.hpp"

namespace granmix {

using namespace plot_detail;

// ---------------------------------------------------------------- axes and frames

double PlotFrame::px(double x) const {
  if (log_x) {
    if (!(x > 0)) return std::numeric_limits<double>::quiet_NaN();
    return left + (std::log10(x) - std::log10(x0)) / (std::log10(x1) - std::log10(x0)) * (right - left);
  }
  return left + (x - x0) / (x1 - x0) * (right - left);
}

double PlotFrame::py(double y) const {
  if (log_y) {
    if (!(y > 0)) return std::numeric_limits<double>::quiet_NaN();
    return bottom - (std::log10(y) - std::log10(y0)) / (std::log10(y1) - std::log10(y0)) * (bottom - top);
  }
  return bottom - (y - y0) / (y1 - y0) * (bottom - top);
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
  std::vector<double> ticks;
  if (!(lo < hi) || !std::isfinite(hi - lo)) return ticks;
  max_ticks = std::max(2, max_ticks);
  const double raw = (hi - lo) / (max_ticks - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1) {
    double v = k * step;
    if (std::fabs(v) < 1e-9 * step) v = 0;
    ticks.push_back(v);
  }
  return ticks;
}

namespace {

constexpr double kLeft = 92, kRight = 26, kBottom = 62, kTopTitled = 48, kTopPlain = 22;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Range {
  double lo, hi;
};

struct Tick {
  double v;
  std::string base, sup;  // label "base" with an optional superscript (10^k)
};

struct Axis {
  std::vector<Tick> major;
  std::vector<double> minor;
};

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string linear_label(double v, double step) {
  if (std::fabs(v) < 1e-9 * step) v = 0;
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::fabs(v) >= 1e6 || decimals > 5) return fmt("%.4g", v);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void check_limit(const std::optional<double>& v, bool log, const char* name) {
  if (!v) return;
  if (!std::isfinite(*v)) throw PlotError(std::string(name) + " is not finite");
  if (log && !(*v > 0)) throw PlotError(std::string(name) + " must be > 0 on a log axis");
}

// Range of an axis from its usable data values and optional limits; unset ends get a 3% margin
// (linear) or are rounded outwards to a decade (log).
Range axis_range(const std::vector<double>& vals, bool log, std::optional<double> gmin,
                 std::optional<double> gmax, const char* axis) {
  const std::string a(axis);
  check_limit(gmin, log, (a + "min").c_str());
  check_limit(gmax, log, (a + "max").c_str());
  if (gmin && gmax && !(*gmin < *gmax)) throw PlotError(a + "min must be below " + a + "max");
  auto tr = [log](double v) { return log ? std::log10(v) : v; };
  auto inv = [log](double v) { return log ? std::pow(10.0, v) : v; };
  double lo, hi;
  if (vals.empty()) {
    lo = gmin ? tr(*gmin) : (gmax ? tr(*gmax) - 1 : 0);
    hi = gmax ? tr(*gmax) : lo + 1;
  } else {
    auto mm = std::minmax_element(vals.begin(), vals.end());
    lo = gmin ? tr(*gmin) : tr(*mm.first);
    hi = gmax ? tr(*gmax) : tr(*mm.second);
  }
  if (!(lo < hi)) {  // degenerate data, or data entirely beyond the one given limit
    const double pad = log ? 1.0 : (lo == 0 ? 1.0 : 0.1 * std::fabs(lo));
    if (!gmin && !gmax) {
      lo -= pad;
      hi += pad;
    } else if (!gmax) {
      hi = lo + pad;
    } else {
      lo = hi - pad;
    }
  }
  if (log) {
    if (!gmin) lo = std::floor(lo + 1e-9);
    if (!gmax) hi = std::ceil(hi - 1e-9);
  } else {
    // A 3% margin keeps markers and lines at the extremes off the frame.
    const double pad = 0.03 * (hi - lo);
    if (!gmin) lo -= pad;
    if (!gmax) hi += pad;
  }
  const Range r{gmin ? *gmin : inv(lo), gmax ? *gmax : inv(hi)};
  if (!std::isfinite(r.hi - r.lo) || !(r.lo < r.hi))
    throw PlotError(a + " range [" + fmt("%g", r.lo) + ", " + fmt("%g", r.hi) + "] cannot be drawn");
  return r;
}

Axis make_axis(double lo, double hi, bool log, int max_ticks) {
  Axis ax;
  if (!log) {
    auto t = nice_ticks(lo, hi, max_ticks);
    const double step = t.size() >= 2 ? t[1] - t[0] : (hi - lo);
    for (double v : t) ax.major.push_back({v, linear_label(v, step), ""});
    return ax;
  }
  const double l0 = std::log10(lo), l1 = std::log10(hi);
  const long k0 = static_cast<long>(std::ceil(l0 - 1e-9)), k1 = static_cast<long>(std::floor(l1 + 1e-9));
  if (k1 - k0 + 1 >= 2) {
    long s = 1;
    const long steps[] = {1, 2, 5, 10, 20, 50, 100};
    for (long c : steps) {
      s = c;
      if ((k1 - k0) / c + 1 <= max_ticks) break;
    }
    // Plain numbers while every label is short (0.001 ... 10000), else all as powers of ten.
    const bool plain = k0 >= -3 && k1 <= 4;
    for (long k = k0; k <= k1; ++k) {
      if (k % s != 0) continue;
      const double v = std::pow(10.0, static_cast<double>(k));
      if (plain)
        ax.major.push_back({v, fmt("%g", v), ""});
      else
        ax.major.push_back({v, "10", (k < 0 ? "\u2212" : "") + std::to_string(std::labs(k))});
    }
    if (s == 1 && k1 - k0 <= 10)
      for (long k = k0 - 1; k <= k1; ++k)
        for (int m = 2; m <= 9; ++m) {
          const double v = m * std::pow(10.0, static_cast<double>(k));
          if (v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) ax.minor.push_back(v);
        }
    return ax;
  }
  // Less than two decades inside the range: 1-2-5 values, else linear ticks.
  for (long k = static_cast<long>(std::floor(l0)); k <= static_cast<long>(std::ceil(l1)); ++k)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, static_cast<double>(k));
      if (v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) ax.major.push_back({v, fmt("%g", v), ""});
    }
  if (ax.major.size() < 2) {
    ax.major.clear();
    for (double v : nice_ticks(lo, hi, 4)) ax.major.push_back({v, fmt("%g", v), ""});
  }
  return ax;
}

double tick_label_width(cairo_t* cr, const Tick& t, double size) {
  return text_width(cr, t.base, size) + (t.sup.empty() ? 0 : text_width(cr, t.sup, 0.72 * size));
}

// Draws a tick label; (x, y) and the alignment as in draw_text.
void draw_tick_label(cairo_t* cr, const Tick& t, double x, double y, double size, double halign,
                     double valign) {
  const double w = tick_label_width(cr, t, size);
  const double x0 = x - halign * w;
  draw_text(cr, t.base, x0, y, size, 0, valign);
  if (!t.sup.empty())
    draw_text(cr, t.sup, x0 + text_width(cr, t.base, size), y - 0.42 * size, 0.72 * size, 0, valign);
}

// Grid, frame, ticks, tick labels, axis labels and title around frame f.
void draw_axes(cairo_t* cr, const PlotFrame& f, const Axis& xa, const Axis& ya, const std::string& title,
               const std::string& xlabel, const std::string& ylabel, double canvas_width,
               bool with_grid = true) {
  const Rgb black{0, 0, 0}, grid = hex_rgb(0xe6e6e6), text = hex_rgb(0x222222);
  cairo_set_line_width(cr, 1.0);
  set_color(cr, grid);
  for (const auto& t : xa.major) {
    if (!with_grid) break;
    const double x = std::round(f.px(t.v)) + 0.5;
    cairo_move_to(cr, x, f.top);
    cairo_line_to(cr, x, f.bottom);
  }
  for (const auto& t : ya.major) {
    if (!with_grid) break;
    const double y = std::round(f.py(t.v)) + 0.5;
    cairo_move_to(cr, f.left, y);
    cairo_line_to(cr, f.right, y);
  }
  cairo_stroke(cr);

  set_color(cr, black);
  cairo_rectangle(cr, f.left + 0.5, f.top + 0.5, f.right - f.left, f.bottom - f.top);
  cairo_stroke(cr);
  for (const auto& t : xa.major) {
    const double x = std::round(f.px(t.v)) + 0.5;
    cairo_move_to(cr, x, f.bottom);
    cairo_line_to(cr, x, f.bottom + 6);
  }
  for (double v : xa.minor) {
    const double x = std::round(f.px(v)) + 0.5;
    cairo_move_to(cr, x, f.bottom);
    cairo_line_to(cr, x, f.bottom + 3);
  }
  for (const auto& t : ya.major) {
    const double y = std::round(f.py(t.v)) + 0.5;
    cairo_move_to(cr, f.left, y);
    cairo_line_to(cr, f.left - 6, y);
  }
  for (double v : ya.minor) {
    const double y = std::round(f.py(v)) + 0.5;
    cairo_move_to(cr, f.left, y);
    cairo_line_to(cr, f.left - 3, y);
  }
  cairo_stroke(cr);

  set_color(cr, text);
  const double ts = 12;
  for (const auto& t : xa.major) draw_tick_label(cr, t, f.px(t.v), f.bottom + 9, ts, 0.5, 0);
  double widest = 0;
  for (const auto& t : ya.major) {
    draw_tick_label(cr, t, f.left - 9, f.py(t.v), ts, 1, 0.5);
    widest = std::max(widest, tick_label_width(cr, t, ts));
  }
  draw_rich_text(cr, xlabel, 0.5 * (f.left + f.right), f.bottom + 32, 14, 0.5, 0);
  const double ylx = std::max(4.0, f.left - 9 - widest - 8 - 17);
  draw_rich_text(cr, ylabel, ylx, 0.5 * (f.top + f.bottom), 14, 0.5, 0, false, -M_PI / 2);
  if (!title.empty()) {
    set_color(cr, black);
    draw_rich_text(cr, title, 0.5 * canvas_width, 14, 16, 0.5, 0, true);
  }
}

// Liang-Barsky: clips the segment to the rectangle; false if nothing is left.
bool clip_segment(double& x0, double& y0, double& x1, double& y1, double xmin, double ymin, double xmax,
                  double ymax) {
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - xmin, xmax - x0, y0 - ymin, ymax - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
    } else {
      const double t = q[i] / p[i];
      if (p[i] < 0)
        t0 = std::max(t0, t);
      else
        t1 = std::min(t1, t);
    }
  }
  if (t0 > t1) return false;
  const double ax = x0 + t0 * dx, ay = y0 + t0 * dy;
  x1 = x0 + t1 * dx;
  y1 = y0 + t1 * dy;
  x0 = ax;
  y0 = ay;
  return true;
}

struct Pt {
  double x, y;
};

// Pixel polylines of a series: broken at every point that cannot be drawn (non-finite, or
// non-positive on a log axis).
std::vector<std::vector<Pt>> pixel_runs(const Series& s, const PlotFrame& f) {
  std::vector<std::vector<Pt>> runs(1);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const bool ok = usable(s.x[i], f.log_x) && usable(s.y[i], f.log_y);
    const double px = ok ? f.px(s.x[i]) : kNaN, py = ok ? f.py(s.y[i]) : kNaN;
    if (std::isfinite(px) && std::isfinite(py)) {
      runs.back().push_back({px, py});
    } else if (!runs.back().empty()) {
      runs.emplace_back();
    }
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}

void stroke_runs(cairo_t* cr, const std::vector<std::vector<Pt>>& runs, const PlotFrame& f) {
  const double pad = 4;
  const double xmin = f.left - pad, xmax = f.right + pad, ymin = f.top - pad, ymax = f.bottom + pad;
  for (const auto& run : runs) {
    bool pen = false;
    double penx = 0, peny = 0;
    if (run.size() == 1) continue;  // a lone point has no line; Points/LinePoints show it
    for (std::size_t i = 0; i + 1 < run.size(); ++i) {
      double x0 = run[i].x, y0 = run[i].y, x1 = run[i + 1].x, y1 = run[i + 1].y;
      if (!clip_segment(x0, y0, x1, y1, xmin, ymin, xmax, ymax)) {
        pen = false;
        continue;
      }
      if (!pen || x0 != penx || y0 != peny) cairo_move_to(cr, x0, y0);
      cairo_line_to(cr, x1, y1);
      pen = true;
      penx = x1;
      peny = y1;
    }
  }
  cairo_stroke(cr);
}

bool inside(const Pt& p, const PlotFrame& f, double pad) {
  return p.x >= f.left - pad && p.x <= f.right + pad && p.y >= f.top - pad && p.y <= f.bottom + pad;
}

void draw_no_data(cairo_t* cr, const PlotFrame& f) {
  set_color(cr, hex_rgb(0x888888));
  draw_text(cr, "no data", 0.5 * (f.left + f.right), 0.5 * (f.top + f.bottom), 20, 0.5, 0.5);
}

struct Box {
  double x, y, w, h;
};

// The corner of the plot area (top-right, top-left, bottom-right, bottom-left) whose box covers
// the fewest data pixels.
Box emptiest_corner(const PlotFrame& f, double w, double h, const std::vector<Pt>& pts) {
  const double m = 10;
  const Box c[4] = {{f.right - m - w, f.top + m, w, h},
                    {f.left + m, f.top + m, w, h},
                    {f.right - m - w, f.bottom - m - h, w, h},
                    {f.left + m, f.bottom - m - h, w, h}};
  int best = 0;
  std::size_t best_n = std::numeric_limits<std::size_t>::max();
  for (int k = 0; k < 4; ++k) {
    std::size_t n = 0;
    for (const auto& p : pts)
      if (p.x >= c[k].x && p.x <= c[k].x + w && p.y >= c[k].y && p.y <= c[k].y + h) ++n;
    if (n < best_n) {
      best_n = n;
      best = k;
    }
  }
  return c[best];
}

void legend_frame(cairo_t* cr, const Box& b) {
  cairo_rectangle(cr, b.x + 0.5, b.y + 0.5, b.w, b.h);
  set_color(cr, Rgb{1, 1, 1}, 0.9);
  cairo_fill_preserve(cr);
  set_color(cr, hex_rgb(0xb0b0b0));
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
}

void apply_series_stroke(cairo_t* cr, const Series& s, Rgb c) {
  set_color(cr, c);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  if (s.dashed) {
    const double dash[2] = {8, 5};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  } else {
    cairo_set_dash(cr, nullptr, 0, 0);
  }
}

Rgb darker(Rgb c) { return {0.6 * c.r, 0.6 * c.g, 0.6 * c.b}; }

// y +- y_err as a vertical bar with 4 px caps; on a log axis the lower end stops at the axis.
void draw_error_bars(cairo_t* cr, const Series& s, const PlotFrame& f, Rgb c) {
  if (s.y_err.empty() || s.band) return;
  set_color(cr, darker(c));
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_set_line_width(cr, 1.2);
  for (std::size_t i = 0; i < s.y.size(); ++i) {
    const double e = s.y_err[i];
    if (!(std::isfinite(e) && e > 0.0) || !usable(s.x[i], f.log_x) || !usable(s.y[i], f.log_y)) continue;
    const double x = f.px(s.x[i]), hi = f.py(s.y[i] + e);
    const double lo = usable(s.y[i] - e, f.log_y) ? f.py(s.y[i] - e) : f.bottom;
    cairo_move_to(cr, x, lo);
    cairo_line_to(cr, x, hi);
    for (double y : {lo, hi}) {
      cairo_move_to(cr, x - 4, y);
      cairo_line_to(cr, x + 4, y);
    }
    cairo_stroke(cr);
  }
}

// y ± y_err as filled polygons, one per stretch of points whose band is drawable.
void draw_band(cairo_t* cr, const Series& s, const PlotFrame& f, Rgb c) {
  if (s.y_err.empty() || !s.band) return;
  set_color(cr, c, 0.22);
  std::vector<std::size_t> run;
  auto flush = [&] {
    if (run.size() >= 2) {
      cairo_move_to(cr, f.px(s.x[run[0]]), f.py(s.y[run[0]] + s.y_err[run[0]]));
      for (std::size_t j = 1; j < run.size(); ++j) cairo_line_to(cr, f.px(s.x[run[j]]), f.py(s.y[run[j]] + s.y_err[run[j]]));
      for (std::size_t j = run.size(); j-- > 0;) {
        const double lo = s.y[run[j]] - s.y_err[run[j]];
        cairo_line_to(cr, f.px(s.x[run[j]]), usable(lo, f.log_y) ? f.py(lo) : f.bottom);
      }
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    run.clear();
  };
  for (std::size_t i = 0; i < s.y.size(); ++i) {
    const double e = s.y_err[i];
    if (std::isfinite(e) && e >= 0.0 && usable(s.x[i], f.log_x) && usable(s.y[i] + e, f.log_y))
      run.push_back(i);
    else
      flush();
  }
  flush();
}

}  // namespace

PlotFrame plot_frame(const PlotSpec& spec) {
  if (spec.width < 200 || spec.height < 150 || spec.width > 16384 || spec.height > 16384)
    throw PlotError("plot size " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                    " px is outside 200x150..16384");
  std::vector<double> xs, ys;
  for (const auto& s : spec.series) {
    if (s.x.size() != s.y.size())
      throw PlotError("series '" + s.label + "': " + std::to_string(s.x.size()) + " x values but " +
                      std::to_string(s.y.size()) + " y values");
    if (!s.y_err.empty() && s.y_err.size() != s.y.size())
      throw PlotError("series '" + s.label + "': " + std::to_string(s.y_err.size()) + " error bars for " +
                      std::to_string(s.y.size()) + " points");
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (usable(s.x[i], spec.log_x) && usable(s.y[i], spec.log_y)) {
        xs.push_back(s.x[i]);
        ys.push_back(s.y[i]);
        const double e = s.y_err.empty() ? 0.0 : s.y_err[i];
        if (std::isfinite(e) && e > 0.0)
          for (double y : {s.y[i] - e, s.y[i] + e})
            if (usable(y, spec.log_y)) ys.push_back(y);
      }
  }
  // Points outside a given limit of the other axis still set this axis' range; that keeps the
  // ranges independent and predictable.
  const Range xr = axis_range(xs, spec.log_x, spec.xmin, spec.xmax, "x");
  const Range yr = axis_range(ys, spec.log_y, spec.ymin, spec.ymax, "y");
  PlotFrame f;
  f.left = kLeft;
  f.right = spec.width - kRight;
  f.top = spec.title.empty() ? kTopPlain : kTopTitled;
  f.bottom = spec.height - kBottom;
  f.x0 = xr.lo;
  f.x1 = xr.hi;
  f.y0 = yr.lo;
  f.y1 = yr.hi;
  f.log_x = spec.log_x;
  f.log_y = spec.log_y;
  return f;
}

void write_line_plot(const PlotSpec& spec, const std::string& png_path) {
  const PlotFrame f = plot_frame(spec);
  Canvas canvas(spec.width, spec.height);
  cairo_t* cr = canvas.cr();
  const int xt = std::max(3, static_cast<int>((f.right - f.left) / 90));
  const int yt = std::max(3, static_cast<int>((f.bottom - f.top) / 60));
  const Axis xa = make_axis(f.x0, f.x1, f.log_x, xt), ya = make_axis(f.y0, f.y1, f.log_y, yt);
  draw_axes(cr, f, xa, ya, spec.title, spec.xlabel, spec.ylabel, spec.width);

  // `all`: the drawn pixels (points, and samples every ~8 px along lines) for placing the legend.
  std::vector<std::vector<std::vector<Pt>>> runs;
  std::vector<Pt> all;
  for (const auto& s : spec.series) {
    runs.push_back(pixel_runs(s, f));
    for (const auto& r : runs.back())
      for (std::size_t i = 0; i < r.size(); ++i) {
        if (inside(r[i], f, 0)) all.push_back(r[i]);
        if (s.style == Series::Points || i + 1 == r.size()) continue;
        const double len = std::hypot(r[i + 1].x - r[i].x, r[i + 1].y - r[i].y);
        const int n = static_cast<int>(std::min(200.0, len / 8));
        for (int j = 1; j <= n; ++j) {
          const double t = j / (n + 1.0);
          const Pt q{r[i].x + t * (r[i + 1].x - r[i].x), r[i].y + t * (r[i + 1].y - r[i].y)};
          if (inside(q, f, 0)) all.push_back(q);
        }
      }
  }

  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left + 1, f.bottom - f.top + 1);
  cairo_clip(cr);
  for (std::size_t k = 0; k < spec.series.size(); ++k)
    draw_band(cr, spec.series[k], f, palette_color(spec.series[k].color >= 0 ? spec.series[k].color : static_cast<int>(k)));
  for (std::size_t k = 0; k < spec.series.size(); ++k) {
    const Series& s = spec.series[k];
    const Rgb c = palette_color(s.color >= 0 ? s.color : static_cast<int>(k));
    if (s.style != Series::Points) {
      apply_series_stroke(cr, s, c);
      stroke_runs(cr, runs[k], f);
    }
    draw_error_bars(cr, s, f, c);
    if (s.style != Series::Line)
      for (const auto& r : runs[k])
        for (const auto& p : r)
          if (inside(p, f, 6)) draw_marker(cr, Marker::Circle, p.x, p.y, 3.5, c, darker(c));
  }
  cairo_restore(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  if (all.empty()) draw_no_data(cr, f);

  // Legend.
  std::vector<std::size_t> entries;
  for (std::size_t k = 0; k < spec.series.size(); ++k)
    if (!spec.series[k].label.empty()) entries.push_back(k);
  if (entries.empty()) return canvas.save_png(png_path);
  const double fs = 12, row = 20, swatch = 30;
  auto entry_text = [&](std::size_t k) {
    return spec.series[k].label + (runs[k].empty() ? " (no data)" : "");
  };
  double tw = 0;
  for (auto k : entries) tw = std::max(tw, rich_text_width(cr, entry_text(k), fs));
  const Box b = emptiest_corner(f, swatch + tw + 24, row * entries.size() + 10, all);
  legend_frame(cr, b);
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const Series& s = spec.series[entries[e]];
    const Rgb c = palette_color(s.color >= 0 ? s.color : static_cast<int>(entries[e]));
    const double y = b.y + 5 + row * (e + 0.5), x = b.x + 8;
    if (s.style != Series::Points) {
      apply_series_stroke(cr, s, c);
      cairo_move_to(cr, x, y);
      cairo_line_to(cr, x + swatch - 6, y);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    if (s.style != Series::Line) draw_marker(cr, Marker::Circle, x + (swatch - 6) / 2, y, 3.5, c, darker(c));
    set_color(cr, hex_rgb(0x222222));
    draw_rich_text(cr, entry_text(entries[e]), x + swatch, y, fs, 0, 0.5);
  }
  canvas.save_png(png_path);
}

// ---------------------------------------------------------------- phase diagram

namespace {

// Median spacing between the distinct sorted values (the sweep grid step); fallback if fewer
// than two distinct values.
double grid_step(std::vector<double> v, double fallback) {
  std::sort(v.begin(), v.end());
  std::vector<double> gaps;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] - v[i - 1] > 1e-9) gaps.push_back(v[i] - v[i - 1]);
  if (gaps.empty()) return fallback;
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  return gaps[gaps.size() / 2];
}

Range padded_range(const std::vector<double>& v, double step) {
  if (v.empty()) return {0, 0.6};
  auto mm = std::minmax_element(v.begin(), v.end());
  double lo = *mm.first - 0.75 * step, hi = *mm.second + 0.75 * step;
  auto t = nice_ticks(lo, hi, 8);
  if (t.size() >= 2) {
    const double s = t[1] - t[0];
    lo = std::floor(lo / s + 1e-9) * s;
    hi = std::ceil(hi / s - 1e-9) * s;
  }
  if (lo < 0 && *mm.first - 0.5 * step >= 0) lo = 0;
  return {lo, hi};
}

enum class PhaseKind { Fluid, Crystal, Glassy, Other };

struct PhaseStyle {
  PhaseKind kind;
  bool stripes;
  bool tie = false;  // seeds tie between labels: drawn in purple
};

// The symbol says what the big grains' structure is, the shading whether there are stripes: the
// states outside the paper's diagram (segregated without stripes, a crystal without segregation)
// keep their structure's symbol, unshaded.
PhaseStyle phase_style(const std::string& p) {
  // A tie between seeds ("a / b"): purple, with the symbol both labels share (a cross if they do
  // not), in the stripes region if both are stripes labels.
  if (const std::size_t cut = p.find(" / "); cut != std::string::npos) {
    const PhaseStyle a = phase_style(p.substr(0, cut)), b = phase_style(p.substr(cut + 3));
    return {a.kind == b.kind ? a.kind : PhaseKind::Other, a.stripes && b.stripes, true};
  }
  if (p == "mixed-fluid" || p == "bands-fluid" || p == "clusters-fluid") return {PhaseKind::Fluid, false};
  if (p == "mixed-crystal" || p == "bands-crystal" || p == "clusters-crystal") return {PhaseKind::Crystal, false};
  if (p == "stripes-fluid") return {PhaseKind::Fluid, true};
  if (p == "stripes-crystal") return {PhaseKind::Crystal, true};
  if (p == "glassy") return {PhaseKind::Glassy, false};
  return {PhaseKind::Other, false};
}

void phase_marker(cairo_t* cr, const PhaseStyle& st, double x, double y, double r) {
  const Rgb ink = st.tie ? hex_rgb(0x9467bd) : hex_rgb(0x111111);
  switch (st.kind) {
    case PhaseKind::Fluid:
      return draw_marker(cr, Marker::Circle, x, y, r, ink, ink, true);
    case PhaseKind::Crystal:
      return draw_marker(cr, Marker::Square, x, y, r, ink, ink);
    case PhaseKind::Glassy:
      return draw_marker(cr, Marker::Star, x, y, r, ink, ink);
    case PhaseKind::Other:
      return draw_marker(cr, Marker::Cross, x, y, 0.8 * r, ink, hex_rgb(0x9467bd));
  }
}

}  // namespace

namespace {
constexpr int kPhaseWidth = 880, kPhaseHeight = 660;

struct PhaseGeometry {
  PlotFrame frame;
  std::vector<const PhasePoint*> pts;  // the finite ones
  double db, ds;                       // sweep grid steps in phi_b, phi_s
};

PhaseGeometry phase_geometry(const std::vector<PhasePoint>& points) {
  PhaseGeometry g;
  std::vector<double> bs, ss;
  for (const auto& p : points)
    if (std::isfinite(p.phi_b) && std::isfinite(p.phi_s)) {
      g.pts.push_back(&p);
      bs.push_back(p.phi_b);
      ss.push_back(p.phi_s);
    }
  g.db = grid_step(bs, 0.05);
  g.ds = grid_step(ss, 0.05);
  const Range xr = padded_range(bs, g.db), yr = padded_range(ss, g.ds);
  PlotFrame& f = g.frame;
  f.left = kLeft;
  f.right = kPhaseWidth - 250;
  f.top = kTopTitled;
  f.bottom = kPhaseHeight - kBottom;
  f.x0 = xr.lo;
  f.x1 = xr.hi;
  f.y0 = yr.lo;
  f.y1 = yr.hi;
  return g;
}
// The phase diagram's legend at (lx, y): the symbols, the shaded region, the labels outside the
// paper's (others: their counts) and the axes. Returns the y below it.
double draw_phase_legend(cairo_t* cr, double lx, double y, const Rgb& shade, const std::map<std::string, int>& others) {
  const double fs = 13, row = 26;
  set_color(cr, hex_rgb(0x111111));
  draw_text(cr, "Legend", lx, y, fs, 0, 0, true);
  y += row;
  cairo_rectangle(cr, lx, y - 9, 22, 18);
  set_color(cr, shade);
  cairo_fill(cr);
  set_color(cr, hex_rgb(0x222222));
  draw_text(cr, "stripes (segregated across x)", lx + 32, y, fs, 0, 0.5);
  y += row;
  const std::pair<PhaseKind, const char*> keys[] = {{PhaseKind::Fluid, "big grains fluid"},
                                                    {PhaseKind::Crystal, "big grains crystal"},
                                                    {PhaseKind::Glassy, "glassy (blocked)"}};
  for (const auto& k : keys) {
    phase_marker(cr, {k.first, false}, lx + 11, y, 6);
    set_color(cr, hex_rgb(0x222222));
    draw_text(cr, k.second, lx + 32, y, fs, 0, 0.5);
    y += row;
  }
  // Other labels, and ties between seeds ("a / b", one label a line: two fit no legend row).
  for (const auto& o : others) {
    phase_marker(cr, phase_style(o.first), lx + 11, y, 6);
    set_color(cr, hex_rgb(0x222222));
    std::string rest = o.first;
    for (std::size_t cut; (cut = rest.find(" / ")) != std::string::npos; rest = rest.substr(cut + 3)) {
      draw_text(cr, "\"" + rest.substr(0, cut) + "\" or", lx + 32, y, fs, 0, 0.5);
      y += 0.7 * row;
    }
    draw_text(cr, "\"" + rest + "\"", lx + 32, y, fs, 0, 0.5);
    y += row;
  }
  y += 0.5 * row;
  set_color(cr, hex_rgb(0x555555));
  const char* notes[] = {"unshaded: mixed, clustered, or", "in bands along x (no stripes)",
                         "n/m: n of the m seeds give",      "the label drawn (ties: each)",
                         "x: \u03c6_b, big (heavy) grains", "y: \u03c6_s, small (light) grains",
                         "as in Pica Ciamarra et al.,",     "PRL 2005, Fig. 3a"};
  for (const char* n : notes) {
    draw_rich_text(cr, n, lx, y, 12, 0, 0.5);
    y += 18;
  }
  return y;
}

}  // namespace

PlotFrame phase_diagram_frame(const std::vector<PhasePoint>& points) { return phase_geometry(points).frame; }

void write_phase_diagram(const std::vector<PhasePoint>& points, const std::string& png_path) {
  const int width = kPhaseWidth, height = kPhaseHeight;
  const PhaseGeometry g = phase_geometry(points);
  const PlotFrame& f = g.frame;
  const auto& pts = g.pts;
  const double db = g.db, ds = g.ds;
  Canvas canvas(width, height);
  cairo_t* cr = canvas.cr();
  const Rgb shade = hex_rgb(0xd4d4d4);

  // Stripes region first, under the grid: one sweep cell per stripes point, filled as one path
  // so that neighbouring cells join without seams.
  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_clip(cr);
  cairo_new_path(cr);
  for (const auto* p : pts)
    if (phase_style(p->phase).stripes) {
      const double x0 = f.px(p->phi_b - 0.5 * db), x1 = f.px(p->phi_b + 0.5 * db);
      const double y0 = f.py(p->phi_s + 0.5 * ds), y1 = f.py(p->phi_s - 0.5 * ds);
      cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    }
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
  set_color(cr, shade);
  cairo_fill(cr);
  cairo_restore(cr);

  const Axis xa = make_axis(f.x0, f.x1, false, 7), ya = make_axis(f.y0, f.y1, false, 8);
  draw_axes(cr, f, xa, ya, "Late-stage ordering of the mixture", "\u03c6_b  (area fraction of big grains)",
            "\u03c6_s  (area fraction of small grains)", width, false);

  const double cell =
      std::min(std::fabs(f.px(f.x0 + db) - f.px(f.x0)), std::fabs(f.py(f.y0 + ds) - f.py(f.y0)));
  const double r = std::clamp(cell / 3.2, 4.0, 10.0);
  std::map<std::string, int> others;
  for (const auto* p : pts) {
    const PhaseStyle st = phase_style(p->phase);
    if (st.kind == PhaseKind::Other || st.tie) ++others[p->phase];
    phase_marker(cr, st, f.px(p->phi_b), f.py(p->phi_s), r);
    if (p->seeds > 1) {
      set_color(cr, hex_rgb(0x333333));
      draw_text(cr, std::to_string(p->agree) + "/" + std::to_string(p->seeds), f.px(p->phi_b) + r + 2,
                f.py(p->phi_s) + r, 10, 0, 0.5);
    }
  }
  if (pts.empty()) draw_no_data(cr, f);

  const double lx = f.right + 22, y = draw_phase_legend(cr, lx, f.top + 4, shade, others);
  const std::string count = std::to_string(pts.size()) + " state point" + (pts.size() == 1 ? "" : "s");
  draw_text(cr, count, lx, y + 8, 12, 0, 0.5);
  canvas.save_png(png_path);
}

}  // namespace granmix
