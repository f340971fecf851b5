// Drawing primitives of the report's plots and pictures (see plot.hpp, plot_detail): the canvas
// and its PNG file, colours, plain and rich text, markers.
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "app/report/plot.hpp"
#include "common/atomic_file.hpp"

namespace granmix {
namespace plot_detail {

Rgb hex_rgb(unsigned hex) {
  return {((hex >> 16) & 0xff) / 255.0, ((hex >> 8) & 0xff) / 255.0, (hex & 0xff) / 255.0};
}

Rgb palette_color(int index) {
  static const unsigned tab10[] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                   0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
  const int n = 10;
  return hex_rgb(tab10[((index % n) + n) % n]);
}
Rgb heavy_red() { return hex_rgb(0xd62728); }
Rgb light_blue() { return hex_rgb(0x1f77b4); }

namespace {
cairo_status_t append_png_bytes(void* closure, const unsigned char* data, unsigned int length) {
  try {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  } catch (...) {  // never throw through cairo's C code
    return CAIRO_STATUS_WRITE_ERROR;
  }
}
}  // namespace

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  // cairo image surfaces are limited to 32767 px a side; 16384 a side and 64 Mpx in all keep the
  // memory bounded (256 MiB).
  if (width < 16 || height < 16 || width > 16384 || height > 16384 ||
      static_cast<long long>(width) * height > (64LL << 20))
    throw PlotError("image size " + std::to_string(width) + " x " + std::to_string(height) +
                    " px is outside 16..16384 a side or over 64 Mpx");
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    throw PlotError("cairo image surface: " + why);
  }
  cr_ = cairo_create(surface_);
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    std::string why = cairo_status_to_string(cairo_status(cr_));
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    throw PlotError("cairo context: " + why);
  }
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Canvas::save_png(const std::string& path) const {
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS)
    throw PlotError(std::string("drawing failed: ") + cairo_status_to_string(cairo_status(cr_)));
  cairo_surface_flush(surface_);
  std::string bytes;
  cairo_status_t st = cairo_surface_write_to_png_stream(surface_, append_png_bytes, &bytes);
  if (st != CAIRO_STATUS_SUCCESS)
    throw PlotError(std::string("PNG encoding failed: ") + cairo_status_to_string(st));
  AtomicFile file(path, std::ios::out | std::ios::trunc | std::ios::binary);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
}

void set_color(cairo_t* cr, Rgb c, double alpha) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

static void select_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& text, double size, bool bold) {
  select_font(cr, size, bold);
  cairo_text_extents_t te;
  cairo_text_extents(cr, text.c_str(), &te);
  return te.x_advance;
}

void draw_text(cairo_t* cr, const std::string& text, double x, double y, double size, double halign,
               double valign, bool bold, double angle) {
  if (text.empty()) return;
  select_font(cr, size, bold);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  cairo_text_extents_t te;
  cairo_text_extents(cr, text.c_str(), &te);
  // Baseline offset from the anchor: top of the ascent box at valign 0, below the descent at 1.
  const double box = fe.ascent + fe.descent;
  const double dy = fe.ascent - valign * box;
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -halign * te.x_advance, dy);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

namespace {
struct RichPiece {
  std::string text;
  int level;  // -1 subscript, 0 normal, +1 superscript
};

std::vector<RichPiece> parse_rich(const std::string& t) {
  std::vector<RichPiece> out{{"", 0}};
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if ((c == '_' || c == '^') && i + 1 < t.size()) {
      const int level = c == '_' ? -1 : 1;
      std::string piece;
      if (t[i + 1] == '{') {
        const std::size_t close = t.find('}', i + 2);
        if (close == std::string::npos) {  // unbalanced: keep the text as it is
          out.back().text += c;
          continue;
        }
        piece = t.substr(i + 2, close - i - 2);
        i = close;
      } else {
        // One UTF-8 character.
        std::size_t len = 1;
        const unsigned char u = static_cast<unsigned char>(t[i + 1]);
        if (u >= 0xf0)
          len = 4;
        else if (u >= 0xe0)
          len = 3;
        else if (u >= 0xc0)
          len = 2;
        piece = t.substr(i + 1, len);
        i += len;
      }
      out.push_back({piece, level});
      out.push_back({"", 0});
    } else {
      out.back().text += c;
    }
  }
  return out;
}
}  // namespace

double rich_text_width(cairo_t* cr, const std::string& text, double size, bool bold) {
  double w = 0;
  for (const auto& p : parse_rich(text)) w += text_width(cr, p.text, p.level == 0 ? size : 0.72 * size, bold);
  return w;
}

void draw_rich_text(cairo_t* cr, const std::string& text, double x, double y, double size, double halign,
                    double valign, bool bold, double angle) {
  if (text.empty()) return;
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  const auto pieces = parse_rich(text);
  const double small = 0.72 * size;
  const double w = rich_text_width(cr, text, size, bold);
  select_font(cr, size, bold);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double baseline = fe.ascent - valign * (fe.ascent + fe.descent);
  double cx = -halign * w;
  for (const auto& p : pieces) {
    if (p.text.empty()) continue;
    const double sz = p.level == 0 ? size : small;
    const double dy = p.level < 0 ? 0.22 * size : (p.level > 0 ? -0.4 * size : 0.0);
    select_font(cr, sz, bold);
    cairo_move_to(cr, cx, baseline + dy);
    cairo_show_text(cr, p.text.c_str());
    cx += text_width(cr, p.text, sz, bold);
  }
  cairo_restore(cr);
}

void draw_marker(cairo_t* cr, Marker m, double x, double y, double r, Rgb fill, Rgb stroke, bool open) {
  cairo_new_path(cr);
  switch (m) {
    case Marker::Circle:
      cairo_arc(cr, x, y, r, 0, 2 * M_PI);
      break;
    case Marker::Square: {
      const double h = 0.9 * r;
      cairo_rectangle(cr, x - h, y - h, 2 * h, 2 * h);
      break;
    }
    case Marker::Diamond:
      cairo_move_to(cr, x, y - 1.2 * r);
      cairo_line_to(cr, x + 1.2 * r, y);
      cairo_line_to(cr, x, y + 1.2 * r);
      cairo_line_to(cr, x - 1.2 * r, y);
      cairo_close_path(cr);
      break;
    case Marker::Star: {
      const double ro = 1.3 * r, ri = 0.5 * ro;
      for (int k = 0; k < 10; ++k) {
        const double a = -M_PI / 2 + k * M_PI / 5, rr = (k % 2 == 0) ? ro : ri;
        if (k == 0)
          cairo_move_to(cr, x + rr * std::cos(a), y + rr * std::sin(a));
        else
          cairo_line_to(cr, x + rr * std::cos(a), y + rr * std::sin(a));
      }
      cairo_close_path(cr);
      break;
    }
    case Marker::Cross:
      cairo_move_to(cr, x - r, y - r);
      cairo_line_to(cr, x + r, y + r);
      cairo_move_to(cr, x - r, y + r);
      cairo_line_to(cr, x + r, y - r);
      cairo_set_line_width(cr, 2.0);
      set_color(cr, stroke);
      cairo_stroke(cr);
      return;
  }
  set_color(cr, open ? Rgb{1, 1, 1} : fill);
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, 1.3);
  set_color(cr, stroke);
  cairo_stroke(cr);
}

}  // namespace plot_detail

}  // namespace granmix
