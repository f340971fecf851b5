// Case-file mapping for the kinematic interface model (paper Eq. 1): [model] numbers, initial
// interface and integrator; [model.shear] the protocol Δv(t) = constant | U sin(2πνt + φ) | table |
// measured by the DEM | sum of named terms [model.shear.terms.<name>].
#include "app/schema/section_model.hpp"

#include <cmath>
#include <filesystem>

#include "interface/interface_curve.hpp"

namespace granmix {

namespace {
using schema::InputError;
using schema::Range;
using schema::Section;

std::string resolve(const Section& s, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  return (std::filesystem::path(s.file()).parent_path() / p).string();
}

double required(Section& s, const std::string& key, Range range, const std::string& why) {
  auto v = s.optional_number(key, range);
  if (!v) s.fail(key, "missing " + s.key_path(key) + ": " + why);
  return *v;
}

ShearProtocol parse_term(Section& s, const std::string& protocol, const TrayDefaults& tray) {
  if (protocol == "constant")
    return ShearProtocol::constant(
        required(s, "dv0", Range::any(), "protocol = \"constant\" needs dv0 (cm/s)"));
  if (protocol == "oscillating") {
    // [model.shear] nu is always in Hz (Δv = U sin(2πνt + phase)); the tray's ν follows its
    // sine_argument, while the default U = 2πAν uses the tray's number as written.
    double nu = tray.angular_nu ? tray.nu / (2 * M_PI) : tray.nu;
    if (s.has("nu") || !(tray.nu > 0))
      nu = required(s, "nu", Range::positive(), "protocol = \"oscillating\" needs nu (Hz) here or in [tray]");
    double U = 2 * M_PI * tray.A * (s.has("nu") ? nu : tray.nu);
    if (s.has("U") || !(tray.A > 0))
      U = required(s, "U", Range::any(),
                   "protocol = \"oscillating\" needs U (cm/s) here or A in [tray] (U = 2 pi A nu)");
    const double phase = s.number("phase", 0.0, Range::any());
    return ShearProtocol::oscillating(U, nu, phase);
  }
  if (protocol == "table") {
    if (!s.has("table")) s.fail("table", "missing " + s.key_path("table") + ": a CSV path");
    const std::string path = resolve(s, s.string("table", ""));
    const std::string column = s.string("column", "delta_v");
    const std::string interp = s.choice("interp", "linear", {"linear", "steffen"});
    // A device or FIFO (e.g. /dev/zero) would be read forever.
    // Non-throwing overloads: a path the OS rejects (too long, ...) is bad input, not a crash.
    std::error_code ec;
    const auto st = std::filesystem::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
      s.fail("table", "cannot use " + path + ": " + ec.message());
    if (std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
      s.fail("table", path + " is not a regular file");
    try {
      return ShearProtocol::from_csv(path, column,
                                     interp == "steffen" ? TableInterp::steffen : TableInterp::linear);
    } catch (const std::invalid_argument& e) {
      throw InputError(s.location("table") + ": " + s.key_path("table") + ": " + e.what());
    }
  }
  throw InputError(s.location("protocol") + ": " + s.key_path("protocol") + ": protocol \"" + protocol +
                   "\" is not allowed here");
}
// [model.work_precision]: the methods and tolerances of the ladder.
void parse_work_precision(Section& m, ModelParams& p) {
  Section wp = m.table("work_precision");
  if (wp.present()) {
    p.wp_methods = wp.strings("methods", {"bdf", "adams", "rk8pd"});
    for (const auto& name : p.wp_methods)
      if (name != "bdf" && name != "adams" && name != "rk8pd" && name != "msbdf")
        wp.fail("methods", "methods are bdf, adams, rk8pd or msbdf, found \"" + name + "\"");
    p.wp_rtols = wp.numbers("rtols", {1e-4, 1e-6, 1e-8, 1e-10}, Range::open(0.0, 1.0));
    if (p.wp_methods.empty() || p.wp_rtols.empty())
      wp.fail("rtols", "work_precision needs at least one method and one rtol");
    wp.finish();
  }
}

// [model.shear]: Δv(t), one protocol or a sum of terms, or the DEM's measured series.
void parse_shear(Section& m, const TrayDefaults& tray, ModelParams& p) {
  Section s = m.table("shear");
  const std::string fallback = (tray.A > 0 && tray.nu > 0) ? "oscillating" : "constant";
  const std::string protocol =
      s.choice("protocol", fallback, {"constant", "oscillating", "table", "dem", "sum"});
  if (protocol == "dem") {
    p.shear_from_dem = true;
    p.shear_column = s.string("column", "delta_v");
  } else if (protocol == "sum") {
    Section terms = s.table("terms");
    const auto names = terms.table_keys();
    if (names.empty()) s.fail("terms", "protocol = \"sum\" needs terms: [model.shear.terms.<name>] tables");
    for (const auto& name : names) {
      Section t = terms.table(name);
      const std::string kind = t.choice("protocol", "constant", {"constant", "oscillating", "table"});
      p.shear += parse_term(t, kind, tray);
      t.finish();
    }
    terms.finish();
  } else {
    p.shear = parse_term(s, protocol, tray);
  }
  s.finish();
}
}  // namespace

ModelParams parse_model(schema::Section& root, const TrayDefaults& tray) {
  ModelParams p;
  Section m = root.table("model");
  if (!m.present()) return p;

  p.t_end = m.number("t_end", p.t_end, Range::positive());
  p.k = m.number("k", p.k, Range::positive());
  p.c = m.number("c", p.c, Range::nonnegative());
  p.delta = m.number("delta", p.delta, Range::positive());
  p.periods = static_cast<int>(m.integer("periods", p.periods, 1, 100000));
  p.L = m.number("L", 0.0, Range::nonnegative());
  p.markers = static_cast<int>(m.integer("markers", p.markers, 8, 10000000));
  p.init = m.choice("init", p.init, {"flat", "sine", "file"});
  p.init_amplitude = m.number("init_amplitude", p.init_amplitude, Range::any());
  p.init_wavenumber = m.number("init_wavenumber", p.init_wavenumber, Range::nonnegative());
  if (p.init == "file") {
    if (!m.has("init_file"))
      m.fail("init_file", "missing " + m.key_path("init_file") + ": init = \"file\" needs a CSV");
    p.init_file = resolve(m, m.string("init_file", ""));
    try {
      InterfaceCurve::from_file(p.init_file, p.box_length());
    } catch (const std::invalid_argument& e) {
      throw InputError(m.location("init_file") + ": " + m.key_path("init_file") + ": " + e.what());
    }
  } else if (m.has("init_file")) {
    m.fail("init_file", "init_file is only read with init = \"file\"");
  }
  p.rtol = m.number("rtol", p.rtol, Range::open(0.0, 1.0));
  p.atol = m.number("atol", p.atol, Range::positive());
  p.method = m.choice("method", p.method, {"bdf", "adams", "rk8pd", "msbdf"});
  p.output_every = m.number("output_every", p.output_every, Range::positive());
  p.snapshots = m.numbers("snapshots", {}, Range::closed(0.0, p.t_end));
  p.h_max = m.number("h_max", 0.0, Range::nonnegative());
  p.h_min = m.number("h_min", 0.0, Range::nonnegative());
  if (p.h_min > 0 && p.resolved_h_min() > p.resolved_h_max() / 3)
    m.fail("h_min", "h_min must be at most h_max/3 (h_max = " + std::to_string(p.resolved_h_max()) + " cm)");
  p.max_markers = static_cast<int>(m.integer("max_markers", p.max_markers, 8, 100000000));
  if (p.max_markers < p.markers)
    m.fail("max_markers", "max_markers must be at least markers (" + std::to_string(p.markers) + ")");
  p.remesh = m.boolean("remesh", true);
  const bool insert_given = m.has("insert");
  p.insert = m.choice("insert", p.insert, {"spline", "label"});
  p.remesh_every = m.number("remesh_every", 0.0, Range::nonnegative());
  p.max_steps = m.integer("max_steps", p.max_steps, 100, std::int64_t(1) << 40);

  parse_work_precision(m, p);
  parse_shear(m, tray, p);
  // Constant shear: by label by default (the spline crosses the separatrix); elsewhere the
  // spline, as fast and (oscillating scene) 2.4× quicker.
  if (!insert_given && !p.shear_from_dem && p.shear.is_constant()) p.insert = "label";
  m.finish();
  return p;
}

}  // namespace granmix
