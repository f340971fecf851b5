// Snapshots of the tray and small interface panels (Pica Ciamarra et al. 2005, Figs. 1 and 2).
// The tray [0, Lx) x [0, Ly] is periodic in x; it is cut into `strips` pieces of length Lx/strips
// stacked top to bottom, so each strip is to scale (pixels_per_cm) and a grain or a curve that
// crosses a strip end appears at both ends, as the periodic images it is.
#include "app/report/pictures.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/report/plot.hpp"

namespace granmix {

using namespace plot_detail;

namespace {

// Snapshot geometry (px).
constexpr double kSide = 18, kHeader = 60, kStripLabel = 17, kStripGap = 10, kFooter = 38;
constexpr double kMinWidth = 520;
// Interface panels (px).
constexpr double kPanelWidth = 260, kPanelMargin = 14, kPanelLabel = 20, kPanelGap = 14,
                 kPanelFooter = 26;

double wrap(double x, double L) {
  double r = std::fmod(x, L);
  if (r < 0) r += L;
  if (r >= L) r = 0;  // -tiny + L rounds to L
  return r;
}

std::string time_label(double t) {
  if (!std::isfinite(t)) return "t = ?";
  char buf[64];
  if (t == 0 || std::fabs(t) >= 1)
    std::snprintf(buf, sizeof buf, "t = %.1f s", t);
  else
    std::snprintf(buf, sizeof buf, "t = %.3g s", t);
  return buf;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct Pt {
  double x, y;
};

// Polylines of a periodic curve in x: each step is taken as its minimum image, so a curve given
// wrapped (jumping from near L to near 0) and one given unwrapped both come out continuous.
// Non-finite points break the line.
std::vector<std::vector<Pt>> unwrap_runs(const std::vector<double>& x, const std::vector<double>& y,
                                         double L) {
  if (x.size() != y.size())
    throw PlotError("curve has " + std::to_string(x.size()) + " x values but " +
                    std::to_string(y.size()) + " y values");
  std::vector<std::vector<Pt>> runs(1);
  double prev = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    if (runs.back().empty()) {
      runs.back().push_back({wrap(x[i], L), y[i]});
    } else {
      double dx = x[i] - prev;
      dx -= L * std::ceil(dx / L - 0.5);  // minimum image; a step of exactly L/2 goes forward
      runs.back().push_back({runs.back().back().x + dx, y[i]});
    }
    prev = x[i];
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}

// A run whose net travel is one period, up to a last step no longer than its longest step,
// is a closed periodic curve: `closed` gets it with the closing point (start + L) appended.
bool close_periodic(const std::vector<Pt>& r, double L, std::vector<Pt>& closed) {
  if (r.size() < 2) return false;
  double step = 0;
  for (std::size_t i = 1; i < r.size(); ++i) step = std::max(step, std::fabs(r[i].x - r[i - 1].x));
  const double net = r.back().x - r.front().x, sign = net > 0 ? 1 : -1;
  const double rest = std::fabs(r.front().x + sign * L - r.back().x);
  if (!(std::fabs(net) > 0.5 * L && rest <= std::max(1.5 * step, 1e-9 * L))) return false;
  closed = r;
  if (rest > 1e-9 * L) closed.push_back({r.front().x + sign * L, r.front().y});
  return true;
}

// Shifts m (in units of L) for which the run, moved by m L, overlaps [lo, hi].
std::pair<long, long> image_range(const std::vector<Pt>& run, double L, double lo, double hi) {
  double mn = run.front().x, mx = mn;
  for (const auto& p : run) {
    mn = std::min(mn, p.x);
    mx = std::max(mx, p.x);
  }
  long a = static_cast<long>(std::floor((lo - mx) / L)),
       b = static_cast<long>(std::ceil((hi - mn) / L));
  if (b - a > 1000) b = a + 1000;  // a curve winding more than 1000 periods: draw the first ones
  return {a, b};
}

// Adds the run, moved by `shift` (curve units), to the current path through map.
template <class Map>
void add_run(cairo_t* cr, const std::vector<Pt>& run, double shift, const Map& map) {
  for (std::size_t i = 0; i < run.size(); ++i) {
    const Pixel p = map(run[i].x + shift, run[i].y);
    if (i == 0)
      cairo_move_to(cr, p.x, p.y);
    else
      cairo_line_to(cr, p.x, p.y);
  }
}

void stroke_curve_with_halo(cairo_t* cr) {
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_width(cr, 4.0);
  set_color(cr, Rgb{1, 1, 1}, 0.85);
  cairo_stroke_preserve(cr);
  cairo_set_line_width(cr, 1.8);
  set_color(cr, Rgb{0, 0, 0});
  cairo_stroke(cr);
}

std::vector<Rgb> species_colors(int n, int heavy) {
  // Heavy red, then blue, then the rest of the palette without red and blue.
  const int rest[] = {1, 2, 4, 5, 6, 7, 8, 9};
  std::vector<Rgb> c(n);
  int next = 0;
  for (int s = 0; s < n; ++s) {
    if (s == heavy)
      c[s] = heavy_red();
    else if (next == 0)
      c[s] = light_blue(), ++next;
    else
      c[s] = palette_color(rest[(next++ - 1) % 8]);
  }
  return c;
}

void validate(const Configuration& c, const SnapshotStyle& st) {
  if (!(std::isfinite(c.Lx) && c.Lx > 0 && std::isfinite(c.Ly) && c.Ly > 0))
    throw PlotError("configuration tray size must be finite and positive (Lx = " + number(c.Lx) +
                    ", Ly = " + number(c.Ly) + ")");
  if (st.strips < 1 || st.strips > 64) throw PlotError("snapshot strips must be in 1..64");
  if (!(std::isfinite(st.pixels_per_cm) && st.pixels_per_cm > 0))
    throw PlotError("snapshot pixels_per_cm must be positive");
  const std::size_t n = c.x.size();
  if (c.y.size() != n || c.radius.size() != n || c.species.size() != n)
    throw PlotError("configuration arrays x, y, radius, species differ in length");
  for (int s : c.species)
    if (s >= static_cast<int>(c.species_names.size()) + 256)
      throw PlotError("species id " + std::to_string(s) + " is far beyond the " +
                      std::to_string(c.species_names.size()) + " species names");
}

struct SpeciesInfo {
  std::vector<Rgb> colors;
  std::vector<std::string> legend;  // "name (heavy), N = 12"
};

SpeciesInfo species_info(const Configuration& c, const SnapshotStyle& st) {
  int n = static_cast<int>(c.species_names.size());
  for (int s : c.species) n = std::max(n, s + 1);
  std::vector<std::size_t> count(n, 0);
  for (int s : c.species)
    if (s >= 0) ++count[s];
  SpeciesInfo info{species_colors(n, st.heavy_species), {}};
  for (int s = 0; s < n; ++s) {
    std::string name = s < static_cast<int>(c.species_names.size()) && !c.species_names[s].empty()
                           ? c.species_names[s]
                           : "species " + std::to_string(s);
    if (s == st.heavy_species && name.find("heavy") == std::string::npos) name += " (heavy)";
    info.legend.push_back(name + ", N = " + std::to_string(count[s]));
  }
  return info;
}

std::string snapshot_title(const SnapshotStyle& st) {
  return st.title.empty() ? "Granular mixture" : st.title;
}

std::string snapshot_facts(const Configuration& c, const SnapshotStyle& st) {
  return "N = " + std::to_string(c.size()) + " grains \u00b7 tray " + number(c.Lx) + " \u00d7 " +
         number(c.Ly) + " cm, periodic in x \u00b7 " + std::to_string(st.strips) +
         (st.strips == 1 ? " strip" : " strips of " + number(c.Lx / st.strips) + " cm");
}

// Width the header and the legend need, px.
double text_block_width(const Configuration& c, const SnapshotStyle& st) {
  Canvas scratch(16, 16);
  cairo_t* cr = scratch.cr();
  double legend = 0;
  for (const auto& name : species_info(c, st).legend) legend += 18 + text_width(cr, name, 12) + 24;
  const double header = text_width(cr, snapshot_title(st), 16, true) + 40 +
                        text_width(cr, time_label(c.time), 16, true);
  return 2 * kSide + std::max({legend, header, text_width(cr, snapshot_facts(c, st), 12)});
}

// Median of the finite, positive radii (0 if none), cm.
double median_radius(const Configuration& c) {
  std::vector<double> radii;
  for (double r : c.radius)
    if (std::isfinite(r) && r > 0) radii.push_back(r);
  if (radii.empty()) return 0;
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  return radii[radii.size() / 2];
}

// The grains of strip k, one path per species: fewer fills, and touching disks of a species
// join cleanly. by_species[0] holds the grains with invalid ids, drawn grey.
void draw_strip_grains(cairo_t* cr, const Configuration& c, const SnapshotLayout& lay, int k,
                       const std::vector<std::vector<std::size_t>>& by_species, const std::vector<Rgb>& colors,
                       bool outline) {
  const double ppcm = lay.pixels_per_cm, Ls = lay.strip_length;
  const double x0 = lay.left, y0 = lay.top + k * lay.strip_pitch;
  cairo_save(cr);
  cairo_rectangle(cr, x0, y0, Ls * ppcm, c.Ly * ppcm);
  cairo_clip(cr);
  for (int s = -1; s + 1 < static_cast<int>(by_species.size()); ++s) {
    cairo_new_path(cr);
    bool any = false;
    for (std::size_t i : by_species[s + 1]) {
      const double r = c.radius[i];
      if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i]) || !std::isfinite(r) || r <= 0) continue;
      const double xw = wrap(c.x[i], c.Lx);
      for (int m = -1; m <= 1; ++m) {
        const double xl = xw - k * Ls + m * c.Lx;
        if (xl + r <= 0 || xl - r >= Ls) continue;
        const double px = x0 + xl * ppcm, py = y0 + (c.Ly - c.y[i]) * ppcm;
        cairo_new_sub_path(cr);
        cairo_arc(cr, px, py, std::max(r * ppcm, 0.6), 0, 2 * M_PI);
        any = true;
      }
    }
    if (!any) continue;
    const Rgb col = s >= 0 ? colors[s] : hex_rgb(0x999999);
    set_color(cr, col);
    if (outline) {
      cairo_fill_preserve(cr);
      cairo_set_line_width(cr, 0.6);
      set_color(cr, Rgb{0.55 * col.r, 0.55 * col.g, 0.55 * col.b});
      cairo_stroke(cr);
    } else {
      cairo_fill(cr);
    }
  }
  cairo_restore(cr);
}

// A strip's walls solid; its ends, where the tray continues, dashed.
void draw_strip_edges(cairo_t* cr, double x0, double y0, double sw, double sh) {
  cairo_set_line_width(cr, 1.5);
  set_color(cr, Rgb{0, 0, 0});
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x0 + sw, y0);
  cairo_move_to(cr, x0, y0 + sh);
  cairo_line_to(cr, x0 + sw, y0 + sh);
  cairo_stroke(cr);
  const double dash[2] = {4, 3};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_set_line_width(cr, 1.0);
  set_color(cr, hex_rgb(0x777777));
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x0, y0 + sh);
  cairo_move_to(cr, x0 + sw, y0);
  cairo_line_to(cr, x0 + sw, y0 + sh);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
}

void draw_configuration(cairo_t* cr, const Configuration& c, const SnapshotStyle& st,
                        const SnapshotLayout& lay) {
  const double ppcm = lay.pixels_per_cm, Ls = lay.strip_length;
  const double sw = Ls * ppcm, sh = c.Ly * ppcm;
  const SpeciesInfo info = species_info(c, st);
  const auto& colors = info.colors;
  const int nspecies = static_cast<int>(colors.size());

  // Header: title, time, a line of facts.
  set_color(cr, Rgb{0, 0, 0});
  draw_text(cr, snapshot_title(st), kSide, 12, 16, 0, 0, true);
  draw_text(cr, time_label(c.time), lay.width - kSide, 12, 16, 1, 0, true);
  set_color(cr, hex_rgb(0x555555));
  draw_text(cr, snapshot_facts(c, st), kSide, 36, 12, 0, 0);

  // Outlines only where grains are a few px across.
  const bool outline = median_radius(c) * ppcm >= 2.5;
  std::vector<std::vector<std::size_t>> by_species(nspecies + 1);  // [0]: invalid ids, grey
  for (std::size_t i = 0; i < c.size(); ++i)
    by_species[c.species[i] < 0 ? 0 : c.species[i] + 1].push_back(i);
  for (int k = 0; k < lay.strips; ++k) {
    const double x0 = lay.left, y0 = lay.top + k * lay.strip_pitch;
    set_color(cr, hex_rgb(0x666666));
    draw_text(cr, "x = " + number(k * Ls) + " \u2013 " + number((k + 1) * Ls) + " cm", x0, y0 - 3,
              11, 0, 1);
    set_color(cr, hex_rgb(0xfafafa));
    cairo_rectangle(cr, x0, y0, sw, sh);
    cairo_fill(cr);
    draw_strip_grains(cr, c, lay, k, by_species, colors, outline);
    draw_strip_edges(cr, x0, y0, sw, sh);
  }

  // Species legend.
  double lx = kSide;
  const double ly = lay.height - kFooter / 2;
  for (int s = 0; s < nspecies; ++s) {
    draw_marker(cr, Marker::Circle, lx + 6, ly, 6, colors[s],
                Rgb{0.55 * colors[s].r, 0.55 * colors[s].g, 0.55 * colors[s].b});
    set_color(cr, hex_rgb(0x222222));
    draw_text(cr, info.legend[s], lx + 18, ly, 12, 0, 0.5);
    lx += 18 + text_width(cr, info.legend[s], 12) + 24;
  }
}

void draw_curve_on_tray(cairo_t* cr, const Configuration& c, const SnapshotLayout& lay,
                        const std::vector<double>& cx, const std::vector<double>& cy) {
  auto runs = unwrap_runs(cx, cy, c.Lx);
  std::vector<Pt> closed;
  if (runs.size() == 1 && close_periodic(runs.front(), c.Lx, closed)) runs.front() = closed;
  const double ppcm = lay.pixels_per_cm, Ls = lay.strip_length;
  for (int k = 0; k < lay.strips; ++k) {
    const double x0 = lay.left, y0 = lay.top + k * lay.strip_pitch;
    cairo_save(cr);
    cairo_rectangle(cr, x0, y0, Ls * ppcm, c.Ly * ppcm);
    cairo_clip(cr);
    cairo_new_path(cr);
    // Local strip coordinate: x - k Ls; image m of the curve is x + m Lx.
    auto map = [&](double x, double y) {
      return Pixel{x0 + (x - k * Ls) * ppcm, y0 + (c.Ly - y) * ppcm};
    };
    for (const auto& run : runs) {
      const auto [a, b] = image_range(run, c.Lx, k * Ls, (k + 1) * Ls);
      for (long m = a; m <= b; ++m) add_run(cr, run, m * c.Lx, map);
    }
    stroke_curve_with_halo(cr);
    cairo_restore(cr);
  }
}

void write_snapshot(const Configuration& c, const SnapshotStyle& st, const std::vector<double>* cx,
                    const std::vector<double>* cy, const std::string& png) {
  const SnapshotLayout lay = snapshot_layout(c, st);
  Canvas canvas(lay.width, lay.height);
  draw_configuration(canvas.cr(), c, st, lay);
  if (cx) draw_curve_on_tray(canvas.cr(), c, lay, *cx, *cy);
  canvas.save_png(png);
}

}  // namespace

Pixel SnapshotLayout::to_pixel(double x, double y) const {
  const double xw = wrap(x, Lx);
  const int k = std::min(strips - 1, static_cast<int>(xw / strip_length));
  return {left + (xw - k * strip_length) * pixels_per_cm,
          top + k * strip_pitch + (Ly - y) * pixels_per_cm};
}

SnapshotLayout snapshot_layout(const Configuration& c, const SnapshotStyle& st) {
  validate(c, st);
  SnapshotLayout l;
  l.strips = st.strips;
  l.Lx = c.Lx;
  l.Ly = c.Ly;
  l.strip_length = c.Lx / st.strips;
  l.pixels_per_cm = st.pixels_per_cm;
  const double sw = l.strip_length * st.pixels_per_cm, sh = c.Ly * st.pixels_per_cm;
  const double w =
      std::max({kMinWidth, std::ceil(sw) + 2 * kSide, std::ceil(text_block_width(c, st))});
  const double h = kHeader + st.strips * (kStripLabel + sh) + (st.strips - 1) * kStripGap + kFooter;
  if (w > 16384 || h > 16384)
    throw PlotError("snapshot would be " + number(std::ceil(w)) + " x " + number(std::ceil(h)) +
                    " px; lower pixels_per_cm or change strips");
  l.width = static_cast<int>(std::ceil(w));
  l.height = static_cast<int>(std::ceil(h));
  l.left = std::floor(0.5 * (l.width - sw));
  l.top = kHeader + kStripLabel;
  l.strip_pitch = sh + kStripLabel + kStripGap;
  return l;
}

void write_configuration_png(const Configuration& c, const SnapshotStyle& style,
                             const std::string& png_path) {
  write_snapshot(c, style, nullptr, nullptr, png_path);
}

void write_configuration_with_curve_png(const Configuration& c, const std::vector<double>& curve_x,
                                        const std::vector<double>& curve_y,
                                        const SnapshotStyle& style, const std::string& png_path) {
  if (curve_x.size() != curve_y.size())
    throw PlotError("curve has " + std::to_string(curve_x.size()) + " x values but " +
                    std::to_string(curve_y.size()) + " y values");
  write_snapshot(c, style, &curve_x, &curve_y, png_path);
}

// ---------------------------------------------------------------- interface panels

Pixel PanelsLayout::to_pixel(int panel, double X, double y) const {
  const int col = panel % columns, row = panel / columns;
  const double x0 = margin + col * (panel_width + gap);
  const double y0 = margin + row * (label_height + panel_height + gap) + label_height;
  return {x0 + wrap(X, L) / L * panel_width, y0 + (ymax - y) / (ymax - ymin) * panel_height};
}

PanelsLayout interface_panels_layout(int panels, double L, double ymin, double ymax) {
  if (!(std::isfinite(L) && L > 0)) throw PlotError("interface panels need a period L > 0");
  if (!(std::isfinite(ymin) && std::isfinite(ymax) && ymin < ymax))
    throw PlotError("interface panels need finite ymin < ymax");
  PanelsLayout l;
  const int n = std::max(1, panels);
  l.columns = std::min(n, 4);
  const int rows = (n + l.columns - 1) / l.columns;
  l.panel_width = kPanelWidth;
  // To scale where that gives a readable panel, else clamped.
  l.panel_height = std::round(std::clamp(kPanelWidth * (ymax - ymin) / L, 60.0, 220.0));
  l.L = L;
  l.ymin = ymin;
  l.ymax = ymax;
  l.margin = kPanelMargin;
  l.label_height = kPanelLabel;
  l.gap = kPanelGap;
  const double w = 2 * kPanelMargin + l.columns * kPanelWidth + (l.columns - 1) * kPanelGap;
  const double h =
      kPanelMargin + rows * (kPanelLabel + l.panel_height) + (rows - 1) * kPanelGap + kPanelFooter;
  if (h > 16384) throw PlotError("too many interface panels for one image");
  l.width = static_cast<int>(w);
  l.height = static_cast<int>(h);
  return l;
}

void write_interface_panels_png(const std::vector<CurvePanel>& panels, double L, double ymin,
                                double ymax, const std::string& png_path) {
  const PanelsLayout lay = interface_panels_layout(static_cast<int>(panels.size()), L, ymin, ymax);
  std::vector<std::vector<std::vector<Pt>>> curves;
  for (const auto& p : panels) curves.push_back(unwrap_runs(p.x, p.y, L));

  Canvas canvas(lay.width, lay.height);
  cairo_t* cr = canvas.cr();
  const Rgb upper{0.984, 0.839, 0.835}, lower{0.812, 0.886, 0.953};  // tints of red and blue
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  for (int k = 0; k < n; ++k) {
    const Pixel o = lay.to_pixel(k, 0, ymax);  // top-left corner of the panel
    const double pw = lay.panel_width, ph = lay.panel_height;
    set_color(cr, hex_rgb(0x222222));
    if (k < static_cast<int>(panels.size())) draw_text(cr, panels[k].label, o.x, o.y - 4, 12, 0, 1);
    // Panel coordinates are unwrapped here (X not reduced), the clip keeps [0, L).
    auto map = [&](double X, double y) {
      return Pixel{o.x + X / L * pw, o.y + (ymax - y) / (ymax - ymin) * ph};
    };
    cairo_save(cr);
    cairo_rectangle(cr, o.x, o.y, pw, ph);
    cairo_clip(cr);
    const auto* runs = k < static_cast<int>(curves.size()) ? &curves[k] : nullptr;
    // A single run that closes over one period: tint both sides.
    std::vector<Pt> closed;
    const bool closes = runs && runs->size() == 1 && close_periodic(runs->front(), L, closed);
    if (closes) {
      set_color(cr, upper);
      cairo_paint(cr);
      cairo_new_path(cr);
      const double below = ymin - (ymax - ymin);  // under the panel, so the fill covers it
      for (long m = -2; m <= 2; ++m) {
        const double s = m * L;
        const Pixel a = map(closed.front().x + s, below), b = map(closed.back().x + s, below);
        cairo_move_to(cr, a.x, a.y);
        for (const auto& p : closed) {
          const Pixel q = map(p.x + s, p.y);
          cairo_line_to(cr, q.x, q.y);
        }
        cairo_line_to(cr, b.x, b.y);
        cairo_close_path(cr);
      }
      cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
      set_color(cr, lower);
      cairo_fill(cr);
    }
    cairo_new_path(cr);
    if (closes) {  // with its closing step, so the line has no gap where it meets itself
      const auto [a, b] = image_range(closed, L, 0, L);
      for (long m = a; m <= b; ++m) add_run(cr, closed, m * L, map);
    } else if (runs)
      for (const auto& run : *runs) {
        const auto [a, b] = image_range(run, L, 0, L);
        for (long m = a; m <= b; ++m) add_run(cr, run, m * L, map);
      }
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_width(cr, 1.6);
    set_color(cr, Rgb{0, 0, 0});
    cairo_stroke(cr);
    if (!runs || runs->empty()) {
      set_color(cr, hex_rgb(0x888888));
      draw_text(cr, "no data", o.x + pw / 2, o.y + ph / 2, 14, 0.5, 0.5);
    }
    cairo_restore(cr);
    cairo_set_line_width(cr, 1.0);
    set_color(cr, hex_rgb(0x444444));
    cairo_rectangle(cr, o.x + 0.5, o.y + 0.5, pw - 1, ph - 1);
    cairo_stroke(cr);
  }
  set_color(cr, hex_rgb(0x555555));
  draw_text(cr,
            "interface h(X): X \u2208 [0, " + number(L) + ") cm, periodic;  y from " +
                number(ymin) + " to " + number(ymax) + " cm",
            lay.margin, lay.height - kPanelFooter / 2, 11, 0, 0.5);
  canvas.save_png(png_path);
}

}  // namespace granmix
