// Plots for case reports: line plots (linear or log axes) and the phase diagram of Pica Ciamarra
// et al., PRL 2005, Fig. 3a (ordering of the late-stage state in the (phi_b, phi_s) plane).
// Plain value types in, one PNG file out (cairo image surface, written atomically: "<png>.part"
// then rename, so a PNG that exists is complete). Non-finite points are skipped, never drawn.
#pragma once
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

// cairo's opaque types (cairo.h: typedef struct _cairo cairo_t, struct _cairo_surface ...), so
// this header does not pull in cairo.h.
struct _cairo;
struct _cairo_surface;

namespace granmix {

// A plot that cannot be drawn as asked (bad size, inverted or non-positive log limits, a cairo
// failure). Failures to write the file are IoError (common/atomic_file.hpp).
struct PlotError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Series {
  std::string label;  // empty: not in the legend
  std::vector<double> x, y;
  enum Style { Line, Points, LinePoints } style = Line;
  int color = -1;  // palette index; -1: the series' index in PlotSpec::series
  bool dashed = false;
  // Error bars: y +- y_err[i] drawn as a vertical bar with caps (empty: none; else one per point,
  // a non-finite or non-positive one draws no bar). They widen the y range like the points.
  std::vector<double> y_err{};
  // With y_err: y ± y_err drawn as a shaded band in the series' colour (behind every line)
  // instead of bars; a point without a usable error interrupts the band.
  bool band = false;
};

// Titles, axis labels and legend labels may use "_b" / "_{ab}" for subscripts and "^2" / "^{-1}"
// for superscripts (a '_' or '^' at the very end is kept as it is).
struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool log_x = false, log_y = false;
  int width = 900, height = 600;  // px
  std::vector<Series> series;
  // Axis limits; unset limits come from the data with a 3% margin (rounded outwards to a decade
  // on a log axis). Points outside the limits are clipped.
  std::optional<double> xmin, xmax, ymin, ymax;
};

// Axes with 1-2-5 ticks (decades on log axes, where non-positive values are skipped), light grid,
// tick labels, axis labels, title and a legend placed in the emptiest corner. A spec without any
// drawable point gives empty axes with a "no data" note. Throws PlotError, IoError.
void write_line_plot(const PlotSpec& spec, const std::string& png_path);

struct PhasePoint {
  double phi_b, phi_s;  // area fractions of the big (heavy) and small (light) grains
  std::string phase;    // "stripes-fluid", "stripes-crystal", "glassy", …; a tie "a / b"
  int agree = 0, seeds = 0;  // of an ensemble: seeds that give `phase`, of how many (drawn when > 1)
};

// Fig. 3a of the paper: phi_b on x, phi_s on y; circles where the big grains are fluid, squares
// where they are crystalline, stars for the glassy (blocked) state; the stripes region (both
// stripes phases) is shaded light grey, one sweep-grid cell per stripes point. An unknown phase
// name is drawn as a cross labelled with its name. A tie between seeds ("a / b") is drawn in
// purple, with the symbol the two labels share (else a cross), in the stripes region when both
// are stripes labels, and spelled out in the legend. A point of several seeds carries
// "agree/seeds" beside its marker. Throws PlotError, IoError.
void write_phase_diagram(const std::vector<PhasePoint>& points, const std::string& png_path);

// ---- Exposed for tests and for pictures.cpp ----

// Pixel geometry of a line plot: the plot area and the axis ranges write_line_plot uses.
struct PlotFrame {
  double left = 0, top = 0, right = 0, bottom = 0;  // plot area in px (y grows downwards)
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;            // axis ranges in data units (> 0 if log)
  bool log_x = false, log_y = false;
  double px(double x) const;  // data -> pixel; NaN for a non-positive value on a log axis
  double py(double y) const;
};
PlotFrame plot_frame(const PlotSpec& spec);
PlotFrame phase_diagram_frame(const std::vector<PhasePoint>& points);  // x = phi_b, y = phi_s

// 1-2-5 tick values covering [lo, hi] with at most max_ticks ticks (lo < hi, both finite).
std::vector<double> nice_ticks(double lo, double hi, int max_ticks = 8);

namespace plot_detail {

struct Rgb {
  double r, g, b;
};
Rgb hex_rgb(unsigned hex);     // 0xRRGGBB
Rgb palette_color(int index);  // 10 colours distinguishable on white (Tableau 10), cycled
Rgb heavy_red();               // #d62728
Rgb light_blue();              // #1f77b4

// A white ARGB canvas; save_png writes it atomically and throws on any failure.
class Canvas {
 public:
  Canvas(int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  _cairo* cr() const { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }
  void save_png(const std::string& path) const;

 private:
  int width_, height_;
  _cairo_surface* surface_ = nullptr;
  _cairo* cr_ = nullptr;
};

void set_color(_cairo* cr, Rgb c, double alpha = 1.0);
// Text anchored at (x, y): halign 0 left, 0.5 centre, 1 right; valign 0 top, 0.5 middle,
// 1 bottom (of the font's ascent box). angle in radians, counter-clockwise rotation is negative.
void draw_text(_cairo* cr, const std::string& text, double x, double y, double size, double halign,
               double valign, bool bold = false, double angle = 0.0);
double text_width(_cairo* cr, const std::string& text, double size, bool bold = false);
// Like draw_text, with "_b" / "_{ab}" subscripts and "^2" / "^{-1}" superscripts.
void draw_rich_text(_cairo* cr, const std::string& text, double x, double y, double size,
                    double halign, double valign, bool bold = false, double angle = 0.0);
double rich_text_width(_cairo* cr, const std::string& text, double size, bool bold = false);

enum class Marker { Circle, Square, Star, Cross, Diamond };
// A marker of the given radius (px); filled with fill unless open, outlined with stroke.
void draw_marker(_cairo* cr, Marker m, double x, double y, double radius, Rgb fill, Rgb stroke,
                 bool open = false);

}  // namespace plot_detail
}  // namespace granmix
