// Plots and pictures: the PNGs are read back with cairo and pixels are checked at positions
// computed from the exposed mappings (PlotFrame, SnapshotLayout, PanelsLayout).
#include <cairo.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include "app/report/pictures.hpp"
#include "app/report/plot.hpp"

namespace fs = std::filesystem;
using namespace granmix;

namespace {

struct Rgb8 {
  int r, g, b;
};

class Png {
 public:
  explicit Png(const std::string& path)
      : s_(cairo_image_surface_create_from_png(path.c_str()), cairo_surface_destroy) {
    REQUIRE(cairo_surface_status(s_.get()) == CAIRO_STATUS_SUCCESS);
    cairo_surface_flush(s_.get());
  }
  int width() const { return cairo_image_surface_get_width(s_.get()); }
  int height() const { return cairo_image_surface_get_height(s_.get()); }
  Rgb8 at(double x, double y) const {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    REQUIRE(ix >= 0);
    REQUIRE(iy >= 0);
    REQUIRE(ix < width());
    REQUIRE(iy < height());
    const unsigned char* row =
        cairo_image_surface_get_data(s_.get()) + iy * cairo_image_surface_get_stride(s_.get());
    const std::uint32_t v = reinterpret_cast<const std::uint32_t*>(row)[ix];
    return {static_cast<int>((v >> 16) & 0xff), static_cast<int>((v >> 8) & 0xff),
            static_cast<int>(v & 0xff)};
  }

 private:
  std::unique_ptr<cairo_surface_t, void (*)(cairo_surface_t*)> s_;
};

// Per-channel closeness; 40/255 allows antialiasing and outlines but separates red, blue, white.
bool near(Rgb8 c, unsigned hex, int tol = 40) {
  return std::abs(c.r - static_cast<int>((hex >> 16) & 0xff)) <= tol &&
         std::abs(c.g - static_cast<int>((hex >> 8) & 0xff)) <= tol &&
         std::abs(c.b - static_cast<int>(hex & 0xff)) <= tol;
}

// True if a pixel within `r` px of (x, y) is close to hex (a 1-2 px line may fall between).
bool near_somewhere(const Png& p, double x, double y, unsigned hex, int r = 1) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (near(p.at(x + dx, y + dy), hex)) return true;
  return false;
}

const unsigned kBlue = 0x1f77b4, kRed = 0xd62728, kWhite = 0xffffff;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("granmix_test_plot_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

Configuration two_species_tray() {
  Configuration c;
  c.time = 12.0;
  c.Lx = 40;
  c.Ly = 10;
  c.species_names = {"heavy", "light"};
  auto add = [&](int s, double x, double y, double r) { c.add_grain(s, x, y, r, 1.0); };
  add(0, 3.0, 2.0, 0.6);   // heavy, strip 0
  add(1, 23.0, 7.0, 0.6);  // light, strip 2
  add(0, 9.8, 5.0, 0.6);   // heavy, crossing the end of strip 0 into strip 1
  add(1, 39.8, 5.0, 0.6);  // light, crossing the periodic end into the start of strip 0
  return c;
}

}  // namespace

TEST_CASE("nice_ticks gives 1-2-5 steps covering the range", "[plot]") {
  auto t = nice_ticks(0, 1, 8);
  REQUIRE(t.size() == 6);  // 0, 0.2, ..., 1
  CHECK(t.front() == Approx(0).margin(1e-12));
  CHECK(t[1] == Approx(0.2));
  CHECK(t.back() == Approx(1));
  t = nice_ticks(-37, 212, 6);  // step 50
  REQUIRE(t.size() == 5);
  CHECK(t.front() == Approx(0));
  CHECK(t[1] - t[0] == Approx(50));
  CHECK(nice_ticks(1, 1).empty());
}

TEST_CASE("line plot PNG has the requested size", "[plot]") {
  TempDir d;
  PlotSpec s;
  s.title = "sine";
  s.xlabel = "t (s)";
  s.ylabel = "h (cm)";
  s.width = 640;
  s.height = 420;
  Series a;
  a.label = "sin";
  for (int i = 0; i <= 100; ++i) {
    a.x.push_back(0.1 * i);
    a.y.push_back(std::sin(0.1 * i));
  }
  s.series.push_back(a);
  const std::string path = d.file("sine.png");
  write_line_plot(s, path);
  REQUIRE(fs::exists(path));
  CHECK_FALSE(fs::exists(path + ".part"));
  Png p(path);
  CHECK(p.width() == 640);
  CHECK(p.height() == 420);
}

TEST_CASE("a band series shades y +- y_err and nothing outside it", "[plot]") {
  TempDir d;
  PlotSpec s;
  s.xmin = 0;
  s.xmax = 10;
  s.ymin = 0;
  s.ymax = 10;
  Series a;  // palette colour 0 (blue), y = 5 with a band of +-2
  a.band = true;
  for (int i = 0; i <= 10; ++i) {
    a.x.push_back(i);
    a.y.push_back(5.0);
    a.y_err.push_back(2.0);
  }
  s.series.push_back(a);
  const std::string path = d.file("band.png");
  write_line_plot(s, path);
  const PlotFrame f = plot_frame(s);
  Png p(path);
  // Inside the band (y = 6.5) the pixel is blue at 22 % over white: neither white nor blue.
  const Rgb8 in = p.at(f.px(5.0), f.py(6.5));
  CHECK(!near(in, kWhite, 10));
  CHECK(!near(in, kBlue));
  CHECK(in.b > in.r);
  // Outside it (y = 8.5, away from grid lines) the background is white or a light grid grey.
  const Rgb8 out = p.at(f.px(5.3), f.py(8.3));
  CHECK(near(out, kWhite, 30));
  // The line itself is drawn over the band.
  CHECK(near_somewhere(p, f.px(5.3), f.py(5.0), kBlue, 2));
}

TEST_CASE("log-y plot of y = 10^x is a straight diagonal", "[plot]") {
  TempDir d;
  PlotSpec s;
  s.log_y = true;
  Series a;  // palette colour 0, blue
  for (int i = 0; i <= 40; ++i) {
    a.x.push_back(0.1 * i);
    a.y.push_back(std::pow(10.0, 0.1 * i));
  }
  s.series.push_back(a);
  const std::string path = d.file("exp.png");
  write_line_plot(s, path);
  const PlotFrame f = plot_frame(s);
  CHECK(f.y0 == Approx(1));  // data 1..10^4 rounded to decades
  CHECK(f.y1 == Approx(1e4));
  Png p(path);
  // On a log axis the pixels of 10^x lie on the chord from the first point to the last.
  const double xa = f.px(0), ya = f.py(1), xb = f.px(4), yb = f.py(1e4);
  for (double t : {0.13, 0.37, 0.5, 0.71, 0.9}) {
    const double x = xa + t * (xb - xa), y = ya + t * (yb - ya);
    INFO("t = " << t << " at pixel " << x << ", " << y);
    CHECK(near_somewhere(p, x, y, kBlue));
    // 25 px off the diagonal is background, so the drawn line is not curved.
    CHECK(near(p.at(x, y + 25), kWhite, 30));
  }
  // 100 is two of the four decades up: half way (a linear mapping would put it at 1%).
  CHECK(f.py(100) == Approx(0.5 * (f.top + f.bottom)));
}

TEST_CASE("non-finite and non-positive values are skipped", "[plot]") {
  TempDir d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PlotSpec s;
  s.log_y = true;
  Series a;
  a.x = {0, 1, 2, 3, nan, 5, 6};
  a.y = {1, -1, inf, 10, 100, 0, 1000};
  a.style = Series::LinePoints;
  a.label = "mixed";
  s.series.push_back(a);
  Series empty;
  empty.label = "nothing";
  s.series.push_back(empty);
  REQUIRE_NOTHROW(write_line_plot(s, d.file("nonfinite.png")));
  CHECK(fs::exists(d.file("nonfinite.png")));
  const PlotFrame f = plot_frame(s);
  CHECK(std::isfinite(f.y0));
  CHECK(f.y0 == Approx(1));
  CHECK(f.y1 == Approx(1000));

  PlotSpec none;  // nothing drawable at all: empty axes and a note
  none.series.push_back(Series{"nan", {nan, inf}, {1, 2}});
  REQUIRE_NOTHROW(write_line_plot(none, d.file("nodata.png")));
  CHECK(fs::exists(d.file("nodata.png")));

  std::vector<PhasePoint> pts = {{0.3, 0.28, "stripes-fluid"}, {nan, 0.1, "glassy"}};
  REQUIRE_NOTHROW(write_phase_diagram(pts, d.file("phase.png")));
  REQUIRE_NOTHROW(write_phase_diagram({}, d.file("phase_empty.png")));

  Configuration c = two_species_tray();
  c.x[1] = nan;
  SnapshotStyle st;
  REQUIRE_NOTHROW(write_configuration_with_curve_png(c, {0, 10, nan, 30, inf}, {5, 6, 5, 4, 5}, st,
                                                     d.file("snap_nan.png")));
  REQUIRE_NOTHROW(
      write_interface_panels_png({{"t = 1 s", {0, nan, 2}, {0, 1, inf}}, {"empty", {}, {}}}, 6.0,
                                 -1, 1, d.file("panels_nan.png")));
  CHECK(fs::exists(d.file("panels_nan.png")));
}

TEST_CASE("an unwritable path throws and leaves no file", "[plot]") {
  TempDir d;
  const std::string path = d.file("no_such_dir/plot.png");
  PlotSpec s;
  s.series.push_back(Series{"a", {0, 1}, {0, 1}});
  CHECK_THROWS_AS(write_line_plot(s, path), std::runtime_error);
  CHECK_THROWS_AS(write_phase_diagram({{0.3, 0.3, "glassy"}}, path), std::runtime_error);
  CHECK_THROWS_AS(write_configuration_png(two_species_tray(), SnapshotStyle{}, path),
                  std::runtime_error);
  CHECK_THROWS_AS(write_interface_panels_png({{"t", {0, 1}, {0, 0}}}, 2, -1, 1, path),
                  std::runtime_error);
  CHECK_FALSE(fs::exists(path));
  CHECK_FALSE(fs::exists(path + ".part"));
}

TEST_CASE("bad plot input throws PlotError", "[plot]") {
  TempDir d;
  PlotSpec s;
  s.log_y = true;
  s.ymin = -1.0;
  CHECK_THROWS_AS(write_line_plot(s, d.file("bad.png")), PlotError);
  PlotSpec m;
  m.series.push_back(Series{"a", {0, 1, 2}, {0, 1}});
  CHECK_THROWS_AS(write_line_plot(m, d.file("bad.png")), PlotError);
  CHECK_FALSE(fs::exists(d.file("bad.png")));
}

TEST_CASE("snapshot shows heavy grains red, light blue, periodic images at strip ends", "[plot]") {
  TempDir d;
  const Configuration c = two_species_tray();
  SnapshotStyle st;
  st.strips = 4;
  st.pixels_per_cm = 10;
  st.title = "test tray";
  const std::string path = d.file("snap.png");
  write_configuration_png(c, st, path);
  const SnapshotLayout lay = snapshot_layout(c, st);
  Png p(path);
  CHECK(p.width() == lay.width);
  CHECK(p.height() == lay.height);
  const Pixel heavy = lay.to_pixel(c.x[0], c.y[0]), light = lay.to_pixel(c.x[1], c.y[1]);
  CHECK(near(p.at(heavy.x, heavy.y), kRed));
  CHECK(near(p.at(light.x, light.y), kBlue));
  // Grain 2 (x = 9.8, r = 0.6) sticks 0.4 cm into strip 1: its image is there.
  const Pixel img = lay.to_pixel(10.15, 5.0);
  CHECK(near(p.at(img.x, img.y), kRed));
  // Grain 3 (x = 39.8) wraps across x = Lx to the start of strip 0.
  const Pixel wrapped = lay.to_pixel(0.15, 5.0);
  CHECK(near(p.at(wrapped.x, wrapped.y), kBlue));
  // Empty tray floor stays light.
  const Pixel floor = lay.to_pixel(15.0, 5.0);
  CHECK(near(p.at(floor.x, floor.y), kWhite, 20));
}

TEST_CASE("curve overlay is wrapped periodically onto the tray", "[plot]") {
  TempDir d;
  const Configuration c = two_species_tray();
  SnapshotStyle st;
  st.pixels_per_cm = 10;
  // A horizontal line at y = 8.5 given from x = 30 to x = 50: the part beyond Lx = 40 is drawn at
  // x = 0..10, and the part 10..30 is absent.
  std::vector<double> cx, cy;
  for (int i = 0; i <= 40; ++i) {
    cx.push_back(30 + 0.5 * i);
    cy.push_back(8.5);
  }
  const std::string path = d.file("curve.png");
  write_configuration_with_curve_png(c, cx, cy, st, path);
  const SnapshotLayout lay = snapshot_layout(c, st);
  Png p(path);
  for (double x : {35.0, 5.0, 9.5}) {
    const Pixel q = lay.to_pixel(x, 8.5);
    INFO("x = " << x);
    CHECK(near_somewhere(p, q.x, q.y, 0x000000));
  }
  const Pixel gap = lay.to_pixel(17.0, 8.5);
  CHECK(near(p.at(gap.x, gap.y), kWhite, 20));
}

TEST_CASE("interface panels: line, tints, periodic wrap", "[plot]") {
  TempDir d;
  const double L = 6.0;
  CurvePanel flat{"t = 0 s", {0, 3, 6}, {0.2, 0.2, 0.2}};
  CurvePanel shifted{"t = 4 s", {}, {}};  // a sine given over [L/2, 3L/2)
  for (int i = 0; i < 60; ++i) {
    const double X = 0.5 * L + L * i / 60.0;
    shifted.x.push_back(X);
    shifted.y.push_back(0.5 * std::sin(2 * M_PI * X / L));
  }
  const std::string path = d.file("panels.png");
  write_interface_panels_png({flat, shifted}, L, -1, 1, path);
  const PanelsLayout lay = interface_panels_layout(2, L, -1, 1);
  Png p(path);
  CHECK(p.width() == lay.width);
  CHECK(p.height() == lay.height);
  const Pixel on = lay.to_pixel(0, 1.5, 0.2), below = lay.to_pixel(0, 1.5, -0.5),
              above = lay.to_pixel(0, 1.5, 0.7);
  CHECK(near_somewhere(p, on.x, on.y, 0x000000));
  CHECK(near(p.at(below.x, below.y), 0xcfe2f3, 12));  // blue tint below
  CHECK(near(p.at(above.x, above.y), 0xfbd6d5, 12));  // red tint above
  // The wrapped part of the shifted sine, X in [0, L/2), is drawn.
  for (double X : {0.4, 1.5, 2.6}) {
    const Pixel q = lay.to_pixel(1, X, 0.5 * std::sin(2 * M_PI * X / L));
    INFO("X = " << X);
    CHECK(near_somewhere(p, q.x, q.y, 0x000000));
  }
}

TEST_CASE("phase diagram shades the stripes cells and marks the phases", "[plot]") {
  TempDir d;
  std::vector<PhasePoint> pts;
  for (int i = 1; i <= 4; ++i)
    for (int j = 1; j <= 4; ++j)
      pts.push_back({0.1 * i, 0.1 * j,
                     i + j <= 4 ? "mixed-fluid" : (i >= 3 ? "stripes-crystal" : "stripes-fluid")});
  const std::string path = d.file("phase.png");
  write_phase_diagram(pts, path);
  const PlotFrame f = phase_diagram_frame(pts);
  Png p(path);
  // A quarter cell away from a point: shaded for stripes, white otherwise.
  auto off = [&](double b, double s) { return Pixel{f.px(b + 0.025), f.py(s + 0.025)}; };
  const Pixel stripes = off(0.2, 0.4), mixed = off(0.1, 0.1), crystal = off(0.4, 0.4);
  CHECK(near(p.at(stripes.x, stripes.y), 0xd4d4d4, 10));
  CHECK(near(p.at(crystal.x, crystal.y), 0xd4d4d4, 10));
  CHECK(near(p.at(mixed.x, mixed.y), kWhite, 10));
  // Squares (crystal) are filled dark at their centre, circles (fluid) are open.
  CHECK(near(p.at(f.px(0.4), f.py(0.4)), 0x111111, 30));
  CHECK(near(p.at(f.px(0.1), f.py(0.1)), kWhite, 10));
}

TEST_CASE("phase diagram draws two seeds that disagree as a tie, unshaded", "[plot]") {
  TempDir d;
  std::vector<PhasePoint> pts;
  for (int i = 1; i <= 3; ++i)
    for (int j = 1; j <= 3; ++j) pts.push_back({0.1 * i, 0.1 * j, "stripes-fluid", 2, 2});
  pts[4] = {0.2, 0.2, "clusters-fluid / stripes-fluid", 1, 2};   // the centre point
  pts[8] = {0.3, 0.3, "stripes-crystal / stripes-fluid", 1, 2};  // both seeds have stripes
  const std::string path = d.file("tie.png");
  write_phase_diagram(pts, path);
  const PlotFrame f = phase_diagram_frame(pts);
  Png p(path);
  // The centre is not a stripes cell (one seed of two has none), its neighbours are; its marker
  // is purple (a tie), a circle (fluid big grains in both seeds). A tie of two stripes labels is
  // in the stripes region, its marker a purple cross (fluid in one seed, crystal in the other).
  CHECK(near(p.at(f.px(0.225), f.py(0.225)), kWhite, 10));
  CHECK(near(p.at(f.px(0.125), f.py(0.125)), 0xd4d4d4, 10));
  CHECK(near_somewhere(p, f.px(0.2), f.py(0.2), 0x9467bd, 12));
  CHECK(near(p.at(f.px(0.2), f.py(0.2)), kWhite, 10));  // open, as a fluid circle
  CHECK_FALSE(near_somewhere(p, f.px(0.1), f.py(0.1), 0x9467bd, 12));
  CHECK(near(p.at(f.px(0.325), f.py(0.325)), 0xd4d4d4, 10));
  CHECK(near_somewhere(p, f.px(0.3), f.py(0.3), 0x9467bd));
}

TEST_CASE("the legend goes to a corner the data leave empty", "[plot]") {
  TempDir d;
  PlotSpec s;
  s.width = 600;
  s.height = 400;
  s.xmax = 1.0;
  s.ymax = 1.2;
  Series a;  // a line along the top, its end off the plot: the legend must go to a bottom corner
  a.label = "top line";
  a.x = {0, 3};
  a.y = {1.1, 1.1};
  s.series.push_back(a);
  Series b;  // the bottom-left point keeps the range down to 0
  b.x = {0};
  b.y = {0};
  b.style = Series::Points;
  s.series.push_back(b);
  const std::string path = d.file("legend.png");
  write_line_plot(s, path);
  const PlotFrame f = plot_frame(s);
  Png p(path);
  // The line is drawn unbroken across the top right, where a legend box would have hidden it.
  for (double x : {0.6, 0.8, 0.95}) CHECK(near_somewhere(p, f.px(x), f.py(1.1), kBlue));
}

TEST_CASE("error bars widen the y range and must match the points", "[plot]") {
  PlotSpec spec;
  Series s{"mean", {1.0, 2.0}, {1.0, 2.0}, Series::LinePoints};
  s.y_err = {0.0, 5.0};  // the second point's bar reaches 7 and -3
  spec.series = {s};
  const PlotFrame f = plot_frame(spec);
  CHECK(f.y1 >= 7.0);
  CHECK(f.y0 <= -3.0);
  spec.series[0].y_err = {1.0};  // one bar for two points
  CHECK_THROWS_AS(plot_frame(spec), PlotError);
}
