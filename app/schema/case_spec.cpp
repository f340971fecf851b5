// Case loading: TOML → overrides → per-module sections → validated CaseSpec. See case_spec.hpp.
#include "app/schema/case_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "app/report/report.hpp"

namespace granmix {

namespace fs = std::filesystem;
using schema::InputError;
using schema::Range;
using schema::Section;

namespace {

std::string toml_text(const toml::table& t) {
  std::ostringstream s;
  s << t;
  return s.str();
}

std::string value_text(const toml::node& n) {
  // TOML spelling of a scalar, so "key=value" overrides reparse to the same value.
  std::ostringstream s;
  s.precision(15);
  if (auto str = n.as_string()) return "\"" + str->get() + "\"";
  if (auto f = n.as_floating_point()) {
    s << f->get();
    std::string t = s.str();
    if (t.find_first_of(".eE") == std::string::npos) t += ".0";
    return t;
  }
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  return "?";
}

// The DEM writes a frame at its first step and then at the steps next_frame_step (particles/
// dem_run.cpp) gives: multiples of dump_every, and of dump_early_every up to dump_early_until.
// The frames with t0 <= t <= t1, counted up to `need` (so dense frames cost nothing).
int dem_frames_in(const DemParams& p, double t0, double t1, int need) {
  const double dt = resolved_dt(p);
  auto steps = [dt](double t) { return static_cast<std::int64_t>(std::llround(t / dt)); };
  const std::int64_t every = p.dump_every > 0 ? std::max<std::int64_t>(1, steps(p.dump_every)) : 0;
  const std::int64_t early =
      p.dump_early_every > 0 ? std::max<std::int64_t>(1, steps(p.dump_early_every)) : 0;
  if (every == 0 && early == 0) return 0;
  const std::int64_t early_until = early > 0 ? steps(p.dump_early_until) : -1;
  const std::int64_t end = steps(p.t_end);
  auto next_multiple = [](std::int64_t step, std::int64_t e) {
    return e <= 0 ? std::numeric_limits<std::int64_t>::max() : (step / e + 1) * e;
  };
  // Frame times are compared with the window as the analysis compares them (slack for rounding).
  const double slack = 1e-9 * std::max(1.0, t1);
  auto inside = [&](std::int64_t st) {
    const double t = static_cast<double>(st) * dt;
    return t >= t0 - slack && t <= t1 + slack;
  };
  int n = inside(0) ? 1 : 0;
  std::int64_t st = std::max<std::int64_t>(0, steps(t0) - 2);
  while (n < need) {
    std::int64_t next = next_multiple(st, every);
    const std::int64_t e = next_multiple(st, early);
    if (e <= early_until) next = std::min(next, e);
    if (next > end || static_cast<double>(next) * dt > t1 + slack) break;
    if (inside(next)) ++n;
    st = next;
  }
  return n;
}

// Everything the case fixes about the frames is checked before the DEM starts: the given
// [analysis] window and the [compare] window must each hold at least 3 frames.
void check_frame_windows(const CaseSpec& spec) {
  if (!spec.dem) return;
  const DemParams& p = *spec.dem;
  std::ostringstream sched;
  sched.precision(6);
  sched << "the frames (dem.dump_every = " << p.dump_every << " s";
  if (p.dump_early_every > 0)
    sched << ", dem.dump_early_every = " << p.dump_early_every
          << " s until dem.dump_early_until = " << p.dump_early_until << " s";
  sched << ", dem.t_end = " << p.t_end << " s)";
  auto window_text = [](double a, double b) {
    std::ostringstream w;
    w.precision(6);
    w << "[" << a << ", " << b << "] s";
    return w.str();
  };
  if (spec.analysis && spec.analysis->window == "given") {
    const AnalysisParams& a = *spec.analysis;
    const int n = dem_frames_in(p, a.t0, a.t1, 3);
    if (n < 3)
      throw InputError(spec.file + ": analysis.window = " + window_text(a.t0, a.t1) + " holds " +
                       std::to_string(n) + " of " + sched.str() + "; it needs at least 3 (more frames: " +
                       "lower dem.dump_every or set dem.dump_early_every)");
  }
  if (spec.compare && spec.compare->dem_run.empty()) {
    const CompareParams& c = *spec.compare;
    const double t1 = c.t1 > 0 ? std::min(c.t1, p.t_end) : p.t_end;
    const int n = dem_frames_in(p, c.t0, t1, 3);
    if (n < 3)
      throw InputError(spec.file + ": compare.window = " + window_text(c.t0, t1) + " holds " +
                       std::to_string(n) + " of " + sched.str() + "; it needs at least 3 (more frames: " +
                       "lower dem.dump_every or set dem.dump_early_every)");
  }
}

// The model's Δv(t) from the DEM and the comparison's measured shear read this run's series.csv,
// which needs two rows at least (rows at t = 0 and every series_every).
void check_series_needed(const CaseSpec& spec, Section& root) {
  const bool reads_series =
      (spec.model && spec.model->shear_from_dem) || (spec.compare && spec.compare->dem_run.empty());
  if (!spec.dem || !reads_series || (spec.dem->series_every > 0 && spec.dem->series_every <= spec.dem->t_end))
    return;
  std::ostringstream what;
  what << "must be > 0 and at most t_end = " << spec.dem->t_end
       << " s: the model's Δv(t) from the DEM or the comparison reads the DEM's series, found "
       << spec.dem->series_every;
  root.table("dem").fail("series_every", what.str());
}

// analysis_modes: the modes the analysis measures (the compared mode must be one of them);
// has_dem: the case runs its own DEM (then no stored run is read).
CompareParams parse_compare(Section& root, int analysis_modes, bool has_dem) {
  Section sec = root.table("compare");
  CompareParams p;
  p.dem_run = sec.string("dem_run", "");
  if (!p.dem_run.empty()) {
    if (has_dem) sec.fail("dem_run", "is for a case without [dem]; this case compares against its own DEM");
    const std::filesystem::path run(p.dem_run);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(run / "dem" / "frames.xyz", ec) ||
        !std::filesystem::is_regular_file(run / "case.toml", ec) ||
        !std::filesystem::is_regular_file(run / "summary.json", ec))
      sec.fail("dem_run", "a finished run folder (with case.toml, dem/frames.xyz and summary.json)",
               "\"" + p.dem_run + "\"");
  }
  p.shear = sec.choice("shear", "both", {"measured", "prescribed", "both"});
  std::vector<double> window = sec.numbers("window", {}, Range::nonnegative());
  if (!window.empty()) {
    if (window.size() != 2 || !(window[1] > window[0]))
      sec.fail("window", "[t0, t1] with t1 > t0 (s)", std::to_string(window.size()) + " values");
    p.t0 = window[0];
    p.t1 = window[1];
  }
  const std::vector<std::string> fit = sec.strings("fit", {"c"});
  p.fit_c = p.fit_k = p.fit_delta = false;
  for (const auto& f : fit) {
    if (f == "c")
      p.fit_c = true;
    else if (f == "k")
      p.fit_k = true;
    else if (f == "delta")
      p.fit_delta = true;
    else {
      const std::string near = schema::nearest(f, {"c", "k", "delta"});
      sec.fail("fit", "a list of \"c\", \"k\", \"delta\"",
               "\"" + f + "\"" + (near.empty() ? "" : " (did you mean \"" + near + "\"?)"));
    }
  }
  p.fit_t1 = sec.number("fit_until", 0.0, Range::nonnegative());
  p.mode = static_cast<int>(sec.integer("mode", 0, 0, 4096));
  if (p.mode > analysis_modes)
    sec.fail("mode", "0 (the largest) or a mode the analysis measures, 1 … analysis.modes = " +
                         std::to_string(analysis_modes),
             std::to_string(p.mode));
  sec.finish();
  return p;
}

DemWorkPrecisionParams parse_dem_work_precision(Section& root, const DemParams& dem) {
  Section sec = root.table("dem_work_precision");
  DemWorkPrecisionParams p;
  const double tc = min_contact_time(dem);
  const toml::node* n = sec.raw("dt");
  if (!n) {
    p.dts = {6e-6, 1.2e-5, 2.4e-5, 0.0};
  } else {
    auto arr = n->as_array();
    if (!arr || arr->empty()) sec.fail("dt", "an array of time steps (s) or \"auto\"", "something else");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = *arr->get(i);
      if (auto w = e.as_string(); w && w->get() == "auto") {
        p.dts.push_back(0.0);
        continue;
      }
      double v = std::nan("");
      if (auto f = e.as_floating_point()) v = f->get();
      if (auto iv = e.as_integer()) v = static_cast<double>(iv->get());
      if (!(v > 0) || !std::isfinite(v))
        sec.fail("dt", "positive time steps (s) or \"auto\"",
                 "an invalid entry at index " + std::to_string(i));
      if (v > tc / 10)
        sec.fail("dt", "time steps <= t_c,min/10 = " + std::to_string(tc / 10) + " s",
                 std::to_string(v) + " s");
      p.dts.push_back(v);
    }
  }
  p.reference_dt = sec.number("reference_dt", 0.0, Range::nonnegative());
  p.t_end = sec.number("t_end", 0.0, Range::nonnegative());
  sec.finish();
  return p;
}

// One axis: a list of values, or {from, to, steps[, log]} (inclusive ends).
SweepAxis parse_axis(Section& values, const std::string& key) {
  SweepAxis axis;
  axis.key = key;
  const toml::node* n = values.raw(key);
  auto add = [&](const toml::node& v) {
    if (v.is_table() || v.is_array())
      values.fail(key, "a list of numbers, strings or booleans", "a nested table or array");
    if (auto f = v.as_floating_point(); f && !std::isfinite(f->get()))
      values.fail(key, "finite values", "NaN or Inf");
    toml::table t;
    t.insert("v", v);
    axis.values.push_back(std::move(t));
    axis.labels.push_back(value_text(v));
  };
  if (auto arr = n->as_array()) {
    for (std::size_t i = 0; i < arr->size(); ++i) add(*arr->get(i));
  } else if (auto tab = n->as_table()) {
    Section r(tab, values.key_path(key), std::make_shared<const std::string>(values.file()));
    const double from = r.number("from", 0.0);
    const double to = r.number("to", 0.0);
    const auto steps = r.integer("steps", 2, 1, 100000);
    const bool log = r.boolean("log", false);
    const bool integer = r.boolean("integer", false);
    if (!r.has("from") || !r.has("to"))
      values.fail(key, "{from = .., to = .., steps = ..}", "a range without from/to");
    if (log && !(from > 0 && to > 0))
      values.fail(key, "positive from and to for a log range", "non-positive ends");
    r.finish();
    for (std::int64_t i = 0; i < steps; ++i) {
      const double f = steps == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(steps - 1);
      const double v = log ? from * std::pow(to / from, f) : from + (to - from) * f;
      if (integer)
        add(toml::value<std::int64_t>(static_cast<std::int64_t>(std::llround(v))));
      else
        add(toml::value<double>(v));
    }
  } else {
    add(*n);
  }
  if (axis.values.empty()) values.fail(key, "at least one value", "an empty list");
  return axis;
}

SweepSpec parse_sweep(Section& root) {
  Section sec = root.table("sweep");
  SweepSpec s;
  s.combine = sec.choice("combine", "grid", {"grid", "zip"});
  s.parallel = static_cast<int>(sec.integer("parallel", 0, 0, 1024));
  s.plot = sec.choice("plot", "none", {"none", "phase_diagram", "lambda"});
  s.plot_x = sec.string("plot_x", "");
  Section values = sec.table("values");
  if (!values.present() || values.keys().empty())
    sec.fail("values", "a table [sweep.values] of \"dotted.key\" = [values] or {from, to, steps}", "nothing");
  for (const auto& key : values.keys()) {
    if (key.find('.') == std::string::npos && key != "seed" && key != "name")
      values.fail(key, "a dotted case key such as \"tray.nu\" (quote it)", "\"" + key + "\"");
    if (key.rfind("sweep.", 0) == 0) values.fail(key, "a key outside [sweep]", "a sweep key");
    s.axes.push_back(parse_axis(values, key));
  }
  if (s.combine == "zip")
    for (const auto& a : s.axes)
      if (a.values.size() != s.axes.front().values.size())
        sec.fail("combine", "lists of equal length for combine = \"zip\"", "lists of different lengths");
  double total = s.combine == "zip" ? static_cast<double>(s.axes.front().values.size()) : 1.0;
  if (s.combine == "grid")
    for (const auto& a : s.axes) total *= static_cast<double>(a.values.size());
  if (total > 10000)  // a typo like steps = 1e5 on two axes would otherwise plan 1e10 runs
    sec.fail("values", "at most 10000 points", std::to_string(static_cast<long long>(total)) + " points");
  if (s.plot == "lambda" && s.plot_x.empty()) s.plot_x = s.axes.front().key;
  // The plots read their axes from the swept keys: check them here, not after the runs (the
  // phase diagram's in check_phase_diagram_axes, which needs [analysis]).
  if (!s.plot_x.empty() && !s.swept(s.plot_x))
    sec.fail("plot_x", "one of the swept keys", "\"" + s.plot_x + "\", which is not swept");
  // Every point is a run of its own: a repeated one (seed = [1, 1]) would count twice in the
  // ensembles' means and errors.
  const auto points = sweep_points(s);
  std::map<std::vector<std::string>, std::size_t> seen;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto [it, fresh] = seen.emplace(points[i], i);
    if (!fresh) {
      std::string values_text;
      for (const auto& v : points[i]) values_text += (values_text.empty() ? "" : ", ") + v;
      sec.fail("values", "distinct points", "point " + std::to_string(i) + " repeats point " +
                                               std::to_string(it->second) + " (" + values_text + ")");
    }
  }
  values.finish();
  sec.finish();
  return s;
}

}  // namespace

std::vector<std::vector<std::string>> sweep_points(const SweepSpec& sweep) {
  std::vector<std::vector<std::string>> points;
  auto assignment = [](const SweepAxis& a, std::size_t i) { return a.key + "=" + a.labels[i]; };
  if (sweep.combine == "zip") {
    for (std::size_t i = 0; i < sweep.axes.front().values.size(); ++i) {
      std::vector<std::string> p;
      for (const auto& a : sweep.axes) p.push_back(assignment(a, i));
      points.push_back(p);
    }
    return points;
  }
  // Grid: the last axis varies fastest; the axes are in key order (toml keeps no file order).
  std::vector<std::size_t> idx(sweep.axes.size(), 0);
  while (true) {
    std::vector<std::string> p;
    for (std::size_t a = 0; a < sweep.axes.size(); ++a) p.push_back(assignment(sweep.axes[a], idx[a]));
    points.push_back(p);
    std::size_t a = sweep.axes.size();
    while (a > 0) {
      --a;
      if (++idx[a] < sweep.axes[a].values.size()) break;
      idx[a] = 0;
      if (a == 0) return points;
    }
    if (sweep.axes.empty()) return points;
  }
}

std::pair<int, int> parse_shard(const std::string& spec) {
  const auto slash = spec.find('/');
  auto bad = [&](const std::string& why) {
    throw InputError("--shard " + spec + ": expected i/n with 0 <= i < n (e.g. 0/4), " + why);
  };
  if (slash == std::string::npos) bad("found no '/'");
  int i = 0, n = 0;
  try {
    std::size_t pos_i = 0, pos_n = 0;
    i = std::stoi(spec.substr(0, slash), &pos_i);
    n = std::stoi(spec.substr(slash + 1), &pos_n);
    if (pos_i != slash || pos_n != spec.size() - slash - 1) bad("found extra characters");
  } catch (const std::logic_error&) {
    bad("found non-numbers");
  }
  if (n < 1) bad("found n < 1");
  if (i < 0 || i >= n) bad("found i outside [0, n)");
  return {i, n};
}

namespace {
CaseSpec load_case_document(toml::table doc, const std::string& path, const std::string& dir,
                            const std::vector<std::string>& overrides, bool ignore_sweep);
}

CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides, bool ignore_sweep) {
  std::string dir = fs::path(path).parent_path().string();
  return load_case_document(schema::parse_toml_file(path), path, dir.empty() ? "." : dir, overrides,
                            ignore_sweep);
}

CaseSpec load_case_text(const std::string& text, const std::string& name, const std::string& dir,
                        const std::vector<std::string>& overrides, bool ignore_sweep) {
  return load_case_document(schema::parse_toml_string(text, name), name, dir, overrides, ignore_sweep);
}

namespace {
// The files a case names relative to its own folder (dem.init_file, model.init_file,
// model.shear.table) become absolute, and compare.dem_run (relative to the working directory)
// too: the resolved case.toml in a report folder then reads the same files (a sweep re-reads it
// to gather its points, `granmix analyze` to redo a run).
void anchor_file_keys(toml::table& doc, const std::string& dir) {
  auto anchor = [](toml::node* n, const fs::path& base) {
    if (!n || !n->is_string()) return;  // wrong types are refused by the sections, with a location
    std::string& v = n->as_string()->get();
    if (v.empty() || fs::path(v).is_absolute()) return;
    std::error_code ec;
    const fs::path a = fs::absolute(base / v, ec);
    if (!ec) v = a.lexically_normal().string();
  };
  anchor(doc.at_path("dem.init_file").node(), dir);
  anchor(doc.at_path("model.init_file").node(), dir);
  anchor(doc.at_path("model.shear.table").node(), dir);
  anchor(doc.at_path("compare.dem_run").node(), fs::path());
}

// The phase diagram needs two swept area fractions and puts the big grains (the species whose
// g(r) the label reads, analysis.gr_species) on x: theirs must be one of them.
void check_phase_diagram_axes(const CaseSpec& spec, Section& root) {
  if (spec.sweep->plot != "phase_diagram") return;
  Section sweep = root.table("sweep");
  const auto& axes = spec.sweep->axes;
  const auto fractions = std::count_if(axes.begin(), axes.end(), [](const SweepAxis& a) {
    return a.key.find("area_fraction") != std::string::npos;
  });
  if (fractions < 2)
    sweep.fail("plot", "\"phase_diagram\" over two swept area fractions (species.<b>.area_fraction, "
                       "species.<s>.area_fraction)",
               std::to_string(fractions) + " swept");
  if (!spec.analysis) sweep.fail("plot", "\"phase_diagram\" draws the analysis' labels: the case needs [analysis]");
  const std::string big = spec.species_names.at(static_cast<std::size_t>(spec.analysis->gr_species));
  const std::string key = "species." + big + ".area_fraction";
  if (!spec.sweep->swept(key))
    sweep.fail("plot", "\"phase_diagram\" with the big grains' area fraction (" + key +
                           ", analysis.gr_species) among [sweep.values]");
}

CaseSpec load_case_document(toml::table doc, const std::string& path, const std::string& dir,
                            const std::vector<std::string>& overrides, bool ignore_sweep) {
  CaseSpec spec;
  spec.file = path;
  spec.dir = dir;
  spec.doc = std::move(doc);
  for (const auto& o : overrides) schema::apply_override(spec.doc, o);
  if (ignore_sweep) spec.doc.erase("sweep");
  // The run's identity (a resumed folder's and a checkpoint's): every key but sweep.parallel,
  // which sets how many points run at once and changes no result, so that a sweep carried to a
  // machine with more or fewer cores resumes. The file keys count as written (before they are
  // made absolute below), so the same case in another checkout is the same run.
  toml::table identity = spec.doc;
  if (toml::table* sweep = identity["sweep"].as_table()) sweep->erase("parallel");
  spec.hash = fnv1a64(toml_text(identity));
  anchor_file_keys(spec.doc, dir);
  spec.resolved_text = toml_text(spec.doc);

  Section root(&spec.doc, "", std::make_shared<const std::string>(path));
  spec.name = root.string("name", fs::path(path).stem().string());
  if (spec.name.empty() || spec.name.find_first_of("/\\") != std::string::npos)
    root.fail("name", "a non-empty name without slashes", "\"" + spec.name + "\"");
  spec.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0));
  root.string("description", "");  // free text shown in the report

  Section species = root.table("species");
  spec.species_names = species.table_keys();

  const bool has_dem = root.has("dem");
  const bool has_model = root.has("model");
  const bool has_analysis = root.has("analysis");
  const bool has_compare = root.has("compare");
  const bool has_sweep = root.has("sweep");
  if (root.has("dem_work_precision") && !has_dem)
    throw InputError(path + ": [dem_work_precision] needs a [dem] section");
  if (!has_dem && !has_model && !has_analysis && !has_compare && !has_sweep)
    throw InputError(path +
                     ": the case has none of [dem], [model], [analysis], [compare], [sweep]: nothing to run");

  const bool needs_particles = has_dem;
  if (needs_particles) {
    spec.dem = parse_dem(root);
    spec.dem->seed = spec.seed;
  } else {
    root.table("species");  // species/contact belong to the DEM: allowed (shared scenes) but unused
    root.table("contact");
  }
  // [tray] is shared by the DEM and the model (which takes the drive U = 2 pi A nu from it): read
  // and validated by one function, also in model-only cases.
  Section tray = root.table("tray");
  const TrayParams tray_params = parse_tray(tray);
  TrayDefaults tray_defaults;
  tray_defaults.A = tray_params.A;
  tray_defaults.nu = tray_params.nu;
  tray_defaults.angular_nu = tray_params.angular_nu;
  if (has_model) {
    spec.model = parse_model(root, tray_defaults);
  }
  if (has_analysis) {
    // The heavy species starts below unless dem.band_order puts it above the others (the
    // analysis reads the heavy species by name; its default is the first species).
    bool heavy_below = true;
    double Lx = 0.0;
    if (spec.dem) {
      Lx = spec.dem->tray.Lx;
      const auto& order = spec.dem->band_order;
      if (!order.empty() && !spec.dem->species.empty()) {
        const std::string heavy = spec.dem->species.front().name;
        const auto pos = std::find(order.begin(), order.end(), heavy);
        heavy_below = pos == order.begin();
      }
    }
    spec.analysis = parse_analysis(root, spec.species_names, heavy_below, Lx);
    Section a = root.table("analysis");
    (void)a;
  }
  if (has_compare)
    spec.compare = parse_compare(root, spec.analysis ? spec.analysis->modes : AnalysisParams{}.modes, spec.dem.has_value());
  check_series_needed(spec, root);
  if (root.has("dem_work_precision")) {
    if (!spec.dem) throw InputError(path + ": [dem_work_precision] needs a [dem] section");
    spec.dem_work_precision = parse_dem_work_precision(root, *spec.dem);
  }
  if (has_sweep && !ignore_sweep) {
    spec.sweep = parse_sweep(root);
    check_phase_diagram_axes(spec, root);
  }
  tray.finish();
  root.finish();
  check_frame_windows(spec);
  return spec;
}
}  // namespace

}  // namespace granmix

namespace granmix {

namespace {
// The plan of the [dem] section: tray, drive, species, contacts, time step, run and outputs.
void describe_dem(std::ostream& s, const DemParams& p) {
  s << "\n[dem] particles\n";
  s << "  tray: Lx = " << p.tray.Lx << " cm, Ly = " << p.tray.Ly
    << " cm (periodic in x, elastic walls at y = 0, Ly)\n";
  s << "  drive: A = " << p.tray.A << " cm, nu = " << p.tray.nu
    << (p.tray.angular_nu ? " rad/s (v_tray = 2 pi A nu sin(nu t), period "
                          : " Hz (v_tray = 2 pi A nu sin(2 pi nu t), period ")
    << (p.tray.nu > 0 ? 1.0 / p.tray.frequency_hz() : 0.0) << " s, peak " << p.tray.peak_speed()
    << " cm/s, displacement amplitude " << (p.tray.omega() > 0 ? p.tray.peak_speed() / p.tray.omega() : 0.0)
    << " cm), theta = " << p.tray.theta_deg << " deg, g = " << p.tray.g << " cm/s^2\n";
  for (std::size_t i = 0; i < p.species.size(); ++i) {
    const auto& sp = p.species[i];
    s << "  species " << sp.name << ": mass " << sp.mass << " g, D = " << sp.diameter
      << " cm, polydispersity " << sp.polydispersity << ", mu = " << sp.mu
      << " g/s (tau = m/mu = " << (sp.mu > 0 ? sp.mass / sp.mu : INFINITY) << " s), ";
    if (sp.count > 0)
      s << "count " << sp.count << "\n";
    else
      s << "area fraction " << sp.area_fraction << "\n";
  }
  s << "  contact: kn = " << p.contact.kn << " g/s^2, restitution";
  for (std::size_t a = 0; a < p.species.size(); ++a)
    for (std::size_t b = a; b < p.species.size(); ++b)
      s << " " << p.species[a].name << "-" << p.species[b].name << " = " << restitution(p, a, b);
  s << (p.contact.clip_attractive ? ", attractive dashpot clipped"
                                  : ", force law as in the paper (no clipping)")
    << "\n";
  const double tc = min_contact_time(p), dt = resolved_dt(p);
  s << "  time step: dt = " << dt << " s";
  if (p.dt_auto) s << " (auto = t_c,min/" << p.steps_per_collision << ")";
  s << ", t_c,min = " << tc
    << " s (dt = t_c,min/" << tc / dt << "), Verlet skin " << resolved_skin(p) << " x largest D"
    << (p.skin > 0 ? "" : " (auto)") << ", outer skin " << resolved_outer_skin(p)
    << (p.outer_skin > 0 ? "" : " (auto)") << "\n";
  s << "  run: t_end = " << p.t_end << " s = " << static_cast<long long>(std::llround(p.t_end / dt))
    << " steps, init " << to_string(p.init)
    << (p.init == InitialState::file ? " (" + p.init_file + ")" : std::string())
    << ", noise Gamma = " << p.noise_gamma << " g^2 cm^2 s^-3 (" << to_string(p.noise) << "), integrator "
    << to_string(p.integrator) << "\n";
  s << "  output: frames every " << p.dump_every << " s";
  if (p.dump_early_every > 0)
    s << " (and every " << p.dump_early_every << " s up to t = " << p.dump_early_until << " s)";
  s << ", series every " << p.series_every << " s, checkpoint "
    << (p.checkpoint_every > 0 ? "every " + std::to_string(p.checkpoint_every) + " s"
                               : std::string("at the end/signal"))
    << ", snapshots at";
  for (double t : p.snapshots) s << " " << t;
  s << " s\n";
}

// The plan of the [model] section: the kinematic field, the markers, shear and integrator.
void describe_model(std::ostream& s, const ModelParams& m) {
  s << "\n[model] interface: v_X = dv(t) tanh(Y/delta), v_Y = c sin(k X)\n";
  s << "  c = " << m.c << " cm/s, k = " << m.k << " 1/cm, delta = " << m.delta
    << " cm, L = " << m.box_length() << " cm, markers " << m.markers << " (h in [" << m.resolved_h_min()
    << ", " << m.resolved_h_max() << "] cm, cap " << m.max_markers << ")\n";
  s << "  shear: "
    << (m.shear_from_dem ? "measured from the DEM (series.csv, " + m.shear_column + ")"
                         : std::to_string(m.shear.term_count()) +
                               " term(s), |dv| <= " + std::to_string(m.shear.bound()) + " cm/s")
    << "\n  integrator " << m.method << ", rtol " << m.rtol << ", atol " << m.atol << " cm, t_end " << m.t_end
    << " s, init " << m.init << "\n";
}
}  // namespace

std::string describe_plan(const CaseSpec& spec) {
  std::ostringstream s;
  s.precision(6);
  s << "case " << spec.name << " (" << spec.file << "), seed " << spec.seed << "\n";
  std::vector<std::string> modules;
  if (spec.sweep) modules.push_back("sweep");
  if (spec.dem) modules.push_back("dem");
  if (spec.analysis) modules.push_back("analysis");
  if (spec.model) modules.push_back("model");
  if (spec.compare) modules.push_back("compare");
  s << "modules:";
  for (const auto& m : modules) s << " " << m;
  s << "\n";
  std::vector<std::string> files = {"case.toml", "report.md", "summary.json"};
  if (spec.sweep) {
    const auto points = sweep_points(*spec.sweep);
    s << "\n[sweep] " << points.size() << " points (" << spec.sweep->combine << ") over:";
    for (const auto& a : spec.sweep->axes) s << " " << a.key << " (" << a.values.size() << " values)";
    s << "\n  each point runs as: granmix run " << spec.file << " --sweep-point --set ... in points/NNNN/\n";
    files.insert(files.end(), {"sweep.csv", "sweep.json", "sweep_statistics.csv", "ensembles.csv",
                               "dispersion.csv", "dispersion.png", "points/NNNN/..."});
    if (spec.compare) files.insert(files.end() - 1, {"ensemble_growth.csv", "ensemble_growth.png"});
    if (spec.sweep->plot == "phase_diagram") files.push_back("phase_diagram.png");
    if (spec.sweep->plot == "lambda") files.push_back("lambda.png");
  }
  if (spec.dem) {
    describe_dem(s, *spec.dem);
    files.insert(files.end(), {"dem/frames.xyz", "dem/series.csv", "dem/checkpoint.bin",
                               "dem/snapshot_t*.png", "dem/velocities.png"});
  }
  if (spec.analysis) {
    const AnalysisParams& a = *spec.analysis;
    s << "\n[analysis] of "
      << (spec.analysis_dem_run.empty() ? std::string("this case's DEM frames") : spec.analysis_dem_run)
      << "\n  heavy species "
      << (a.heavy_species < static_cast<int>(spec.species_names.size())
              ? spec.species_names[static_cast<std::size_t>(a.heavy_species)]
              : std::to_string(a.heavy_species))
      << ", kernel width " << a.kernel_width << " cm, grid cell " << a.cell << " cm, modes 1.." << a.modes
      << ", fit window " << a.window << ", g(r) to " << a.gr_r_max << " cm in bins of " << a.gr_bin
      << " cm\n";
    const PhaseParams& ph = a.phase;
    s << "  phase: glassy below " << ph.blocked_displacement
      << " D of rms displacement, stripes at contrast >= " << ph.contrast_min
      << " and order >= " << ph.segregation_min << " (bands: the same contrast across y in layers of "
      << ph.band_cell << " cm)"
      << "; lambda from the last " << 100.0 * ph.lambda_window
      << " % of the run";
    if (spec.dem && spec.dem->dump_every > 0) {
      const int n = dem_frames_in(*spec.dem, spec.dem->t_end * (1.0 - ph.lambda_window), spec.dem->t_end, 10);
      if (n >= 10)
        s << " (10 frames or more)";
      else
        s << " (about " << n << " frames: fewer than 10, lambda will be noisy; lower dem.dump_every)";
    }
    s << "\n";
    files.insert(files.end(), {"analysis/modes.csv", "analysis/growth.csv", "analysis/stripes.csv",
                               "analysis/spectrum_final.csv", "analysis/gr.csv", "analysis/wavelength.csv",
                               "analysis/mobility.csv", "analysis/*.png"});
  }
  if (spec.model) {
    describe_model(s, *spec.model);
    files.insert(files.end(), {"model/amplitude.csv", "model/interface_t*.csv", "model/amplitude.png",
                               "model/interface.png"});
  }
  if (spec.dem_work_precision) {
    s << "\n[dem_work_precision] the DEM at dt =";
    for (double dt : spec.dem_work_precision->dts) {
      if (dt > 0)
        s << " " << dt;
      else
        s << " auto";
    }
    s << " s against a small-dt reference\n";
    files.insert(files.end(), {"dem/work_precision.csv", "dem/work_precision.png"});
  }
  if (spec.compare) {
    const CompareParams& c = *spec.compare;
    s << "\n[compare] DEM against model, shear " << c.shear << ", fit:" << (c.fit_c ? " c" : "")
      << (c.fit_delta ? " delta" : "") << (c.fit_k ? " k" : "") << "\n";
    files.insert(files.end(), {"compare/amplitudes.csv", "compare/fit.csv", "compare/amplitudes.png",
                               "compare/overlay.png"});
  }
  s << "\noutputs (in the report folder):\n";
  for (const auto& f : files) s << "  " << f << "\n";
  return s.str();
}

}  // namespace granmix
