// Pictures of the granular mixture for reports, in the manner of Pica Ciamarra et al., PRL 2005:
// Fig. 1 / Fig. 2 snapshots (the long periodic tray cut into stacked strips, heavy grains red,
// light grains blue, disks to scale) and the small upper panels showing the model interface
// h(X) of Eq. (1). PNG files are written atomically (see app/report/plot.hpp).
#pragma once
#include <string>
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

struct SnapshotStyle {
  int strips = 4;  // the tray length Lx cut into this many stacked strips (Fig. 1: a quarter each)
  double pixels_per_cm = 8;
  std::string title;
  int heavy_species = 0;  // drawn red; the first other species blue, further ones palette colours
};

// Snapshot: every grain a disk to scale, coloured by species; disks that cross a strip end are
// drawn on both sides (the tray is periodic in x); tray outline, "t = 12.0 s", species legend.
// Throws PlotError (bad geometry or style, inconsistent arrays, image too large), IoError.
void write_configuration_png(const Configuration& c, const SnapshotStyle& style,
                             const std::string& png_path);

// The same with a black polyline over it (the model interface, cm in the tray frame). The
// curve is unwrapped step by step (minimum image in x) and drawn with all its periodic images,
// so it may extend beyond [0, Lx) or jump across it; non-finite points break the line.
void write_configuration_with_curve_png(const Configuration& c, const std::vector<double>& curve_x,
                                        const std::vector<double>& curve_y,
                                        const SnapshotStyle& style, const std::string& png_path);

struct CurvePanel {
  std::string label;  // e.g. "t = 4 s"
  std::vector<double> x, y;
};

// Small panels of the interface h(X), X in [0, L) periodic, y in [ymin, ymax] (as Fig. 1a's and
// Fig. 2's upper panels), up to 4 per row. A curve that closes over one period has the region
// below it tinted blue and above it red; any other curve is just a line.
void write_interface_panels_png(const std::vector<CurvePanel>& panels, double L, double ymin,
                                double ymax, const std::string& png_path);

// ---- Pixel mappings, exposed for tests ----

struct Pixel {
  double x, y;
};

struct SnapshotLayout {
  int width = 0, height = 0;  // image size, px
  int strips = 1;
  double Lx = 0, Ly = 0;    // cm
  double strip_length = 0;  // cm, Lx / strips
  double pixels_per_cm = 8;
  double left = 0, top = 0;  // px, top-left corner of strip 0
  double strip_pitch = 0;    // px from the top of one strip to the next
  // Pixel of tray point (x, y); x is wrapped into [0, Lx) and placed in the strip that holds it.
  Pixel to_pixel(double x, double y) const;
};
SnapshotLayout snapshot_layout(const Configuration& c, const SnapshotStyle& style);

struct PanelsLayout {
  int width = 0, height = 0;
  int columns = 1;
  double panel_width = 0, panel_height = 0;  // px
  double L = 1, ymin = 0, ymax = 1;
  double margin = 0, label_height = 0, gap = 0;
  // Pixel of (X, y) in panel k (row-major), X wrapped into [0, L).
  Pixel to_pixel(int panel, double X, double y) const;
};
PanelsLayout interface_panels_layout(int panels, double L, double ymin, double ymax);

}  // namespace granmix
