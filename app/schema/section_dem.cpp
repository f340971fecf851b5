// [tray], [species.<name>], [contact], [dem] -> DemParams, with every range checked through
// schema::Section so errors carry file:line:col. Physical checks: φ_total ≤ 0.85 (packable),
// dt ≤ t_c,min/10 with t_c = π/√(ω0² − γ_n²/4) of the stiffest pair, ν > 0 when A > 0.
#include "app/schema/section_dem.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "particles/frames_io.hpp"
#include "particles/initial_state.hpp"

namespace granmix {
namespace {
using schema::InputError;
using schema::Range;
using schema::Section;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

TrayParams parse_tray(Section& tray) {
  TrayParams t;
  t.Lx = tray.number("Lx", 320, Range::positive());
  t.Ly = tray.number("Ly", 16, Range::positive());
  t.A = tray.number("A", 0, Range::nonnegative());
  t.nu = tray.number("nu", 0, Range::nonnegative());
  t.angular_nu = tray.choice("sine_argument", "2 pi nu t", {"2 pi nu t", "nu t"}) == "nu t";
  t.theta_deg = tray.number("theta", 0, Range::closed_open(0, 90));
  t.g = tray.number("g", 981, Range::positive());
  return t;
}

namespace {
// [species.<name>] tables, in file order; *max_d is the largest grain diameter (cm).
std::vector<SpeciesParams> parse_species(Section& root, const TrayParams& tray, double* max_d) {
  Section species = root.table("species");
  const auto names = species.table_keys();
  if (names.empty())
    throw InputError(root.file() + ": species: at least one [species.<name>] table is needed");
  std::vector<SpeciesParams> out;
  double phi_total = 0;
  *max_d = 0;
  for (const auto& name : names) {
    Section s = species.table(name);
    SpeciesParams sp;
    sp.name = name;
    sp.mass = s.number("mass", 1.0, Range::positive());
    sp.diameter = s.number("diameter", 1.0, Range::positive());
    sp.polydispersity = s.number("polydispersity", 0.0, Range::closed_open(0, 0.3));
    sp.mu = s.number("mu", 0.28, Range::nonnegative());
    const bool has_phi = s.has("area_fraction"), has_count = s.has("count");
    if (has_phi == has_count)
      s.fail(has_phi ? "count" : "area_fraction", "give exactly one of area_fraction and count");
    if (has_phi) {
      sp.area_fraction = s.number("area_fraction", 0, Range::open_closed(0, 0.85));
      phi_total += sp.area_fraction;
      // The grains it makes, held to count's limit (a huge tray or tiny grains would otherwise
      // run out of memory at the start).
      const double grains = sp.area_fraction * tray.Lx * tray.Ly / mean_grain_area(sp);
      if (!(grains <= 1e8))
        s.fail("area_fraction", "gives " + fmt(grains) + " grains on this tray, more than the 10^8 a species may have");
    } else {
      sp.count = s.integer("count", 0, 1, 100000000);
      phi_total += sp.count * M_PI * 0.25 * sp.diameter * sp.diameter *
                   (1 + sp.polydispersity * sp.polydispersity) / (tray.Lx * tray.Ly);
    }
    const double largest = max_relative_diameter(sp.polydispersity) * sp.diameter;
    if (largest > tray.Ly)
      s.fail("diameter", "largest grain (" + fmt(largest) +
                             " cm) does not fit between the walls (Ly = " + fmt(tray.Ly) + " cm)");
    *max_d = std::max(*max_d, largest);
    s.finish();
    out.push_back(sp);
  }
  if (phi_total > 0.85 + 1e-12)
    throw InputError(species.file() + ": species: total area fraction " + fmt(phi_total) +
                     " is above 0.85 and cannot be packed without overlaps");
  return out;
}

// [contact] with its [contact.restitution_pairs] ("a-b" = e) over the species `names`.
ContactParams parse_contact(Section& root, const std::vector<std::string>& names) {
  ContactParams c;
  Section contact = root.table("contact");
  c.kn = contact.number("kn", 2e5, Range::positive());
  const double e_all =
      contact.number("restitution", ContactParams::kDefaultRestitution, Range::open_closed(0, 1));
  const std::size_t ns = names.size();
  c.restitution.assign(ns * ns, e_all);
  c.clip_attractive = contact.boolean("clip_attractive", false);
  Section pairs = contact.table("restitution_pairs");
  if (pairs.present()) {
    for (const auto& key : pairs.keys()) {
      const auto dash = key.find('-');
      const std::string a = key.substr(0, dash), b = dash == std::string::npos ? "" : key.substr(dash + 1);
      const auto ia = std::find(names.begin(), names.end(), a), ib = std::find(names.begin(), names.end(), b);
      if (dash == std::string::npos || ia == names.end() || ib == names.end())
        pairs.fail(key,
                   "expected a pair of species names like \"" + names.front() + "-" + names.back() + "\"");
      const double e = pairs.number(key, e_all, Range::open_closed(0, 1));
      const std::size_t i = ia - names.begin(), j = ib - names.begin();
      c.restitution[i * ns + j] = c.restitution[j * ns + i] = e;
    }
    pairs.finish();
  }
  contact.finish();
  return c;
}

// What read_initial_file refuses in p's init file ("" if nothing), remembered per file version
// and tray: a sweep loads its case once per point to validate it and once more to cost it, and
// each check reads the file's last frame and tests its every pair for overlap.
std::string initial_file_problem(const DemParams& p) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(p.init_file, ec);
  const auto mtime = std::filesystem::last_write_time(p.init_file, ec);
  std::ostringstream key;
  key << p.init_file << '\n' << size << '\n' << mtime.time_since_epoch().count() << '\n' << p.tray.Lx << '\n'
      << p.tray.Ly;
  for (const auto& sp : p.species) key << '\n' << sp.name;
  static std::mutex mutex;
  static std::map<std::string, std::string> verdicts;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!ec) {
    const auto it = verdicts.find(key.str());
    if (it != verdicts.end()) return it->second;
  }
  std::string problem;
  try {
    read_initial_file(p);
  } catch (const FormatError& e) {
    problem = e.what();
  }
  if (!ec) verdicts[key.str()] = problem;
  return problem;
}

// init_file resolved against the case's folder; it must be a regular file.
std::string resolve_init_file(Section& dem, const std::string& name) {
  if (name.empty()) dem.fail("init_file", "is required when init = \"file\"");
  std::filesystem::path f(name);
  if (f.is_relative()) f = std::filesystem::path(dem.file()).parent_path() / f;
  // Non-throwing overloads: a path the OS rejects (too long, ...) is bad input, not a crash.
  std::error_code ec;
  const auto st = std::filesystem::status(f, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    dem.fail("init_file", "cannot use " + f.string() + ": " + ec.message());
  if (!std::filesystem::exists(st)) dem.fail("init_file", "file " + f.string() + " does not exist");
  if (!std::filesystem::is_regular_file(st))
    dem.fail("init_file", f.string() + " is not a regular file");  // e.g. /dev/zero
  return f.string();
}

// The initial state's keys: init, init_file, band_order, init_max_overlap.
void parse_initial_state(Section& dem, const std::vector<std::string>& names, DemParams& p) {
  p.init = dem.choice("init", InitialState::segregated, kInitialStateWords);
  p.init_file = dem.string("init_file", "");
  if (p.init == InitialState::file) p.init_file = resolve_init_file(dem, p.init_file);
  p.band_order = dem.strings("band_order", names);
  // Above 0.1 D the first contact kicks (½ kn δ² per pair) would dominate the dynamics.
  p.init_max_overlap = dem.number("init_max_overlap", 0.01, Range::open_closed(0, 0.1));
  auto sorted = p.band_order, want = names;
  std::sort(sorted.begin(), sorted.end());
  std::sort(want.begin(), want.end());
  if (sorted != want) dem.fail("band_order", "must list every species exactly once");
}

// The output keys: frames (dump_*), series, snapshots, checkpoints.
void parse_outputs(Section& dem, DemParams& p) {
  p.dump_every = dem.number("dump_every", 1.0, Range::nonnegative());
  p.dump_early_every = dem.number("dump_early_every", 0.0, Range::nonnegative());
  p.dump_early_until = dem.number("dump_early_until", 0.0, Range::nonnegative());
  if (p.dump_early_every > 0 && !(p.dump_early_until > 0))
    dem.fail("dump_early_until",
             "must be > 0 when dump_early_every is set (the end of the dense early frames, s)");
  p.series_every = dem.number("series_every", 0.01, Range::nonnegative());
  p.snapshots = dem.numbers("snapshots", {}, Range::nonnegative());
  for (double t : p.snapshots)
    if (t > p.t_end)
      dem.fail("snapshots", "snapshot time " + fmt(t) + " s is after t_end = " + fmt(p.t_end) + " s");
  p.checkpoint_every = dem.number("checkpoint_every", 0.0, Range::nonnegative());
}

// skin and outer_skin (a number or "auto", stored as 0).
void parse_skins(Section& dem, DemParams& p) {
  double skin = 0;
  const auto skin_word = dem.number_or_word("skin", &skin, Range::open_closed(0, 1), {"auto"});
  p.skin = skin_word ? 0.0 : skin;  // 0 = auto (resolved_skin)
  double outer_skin = 0;
  const auto outer_word = dem.number_or_word("outer_skin", &outer_skin, Range::open_closed(0, 2), {"auto"});
  p.outer_skin = outer_word ? 0.0 : outer_skin;  // 0 = auto (resolved_outer_skin)
  if (p.outer_skin > 0 && p.outer_skin < resolved_skin(p))
    dem.fail("outer_skin",
             "must be at least the skin (" + fmt(resolved_skin(p)) + " × largest D), or \"auto\"");
}

// [dem.execution] (defaults when absent).
ExecutionOptions parse_execution(Section& dem) {
  ExecutionOptions o;
  Section execution = dem.table("execution");
  if (!execution.present()) return o;
  o.pair_kernel = execution.choice("pair_kernel", PairKernel::fastest, kPairKernelWords);
  o.skew = execution.choice("time_skewed_blocks", SkewMode::automatic, kSkewModeWords);
  const std::string shape = execution.string("skew_shape", to_string(o.skew_shape));
  try {
    o.skew_shape = parse_skew_shape(shape);
  } catch (const std::invalid_argument& e) {
    execution.fail("skew_shape", e.what());
  }
  o.extra_refilters = static_cast<int>(execution.integer("extra_refilters", 0, 0, 1000000000));
  execution.finish();
  return o;
}
}  // namespace

DemParams parse_dem(Section& root) {
  DemParams p;
  p.seed = static_cast<std::uint64_t>(root.integer("seed", 1, 0));

  Section tray = root.table("tray");
  p.tray = parse_tray(tray);
  // (The DEM's drive needs ν here; a model-only case may give its frequency in [model.shear].)
  if (p.tray.A > 0 && !(p.tray.nu > 0))
    tray.fail("nu", "must be > 0 when A > 0 (the tray oscillates with frequency ν)");

  double max_d = 0;
  p.species = parse_species(root, p.tray, &max_d);
  std::vector<std::string> names;
  for (const auto& sp : p.species) names.push_back(sp.name);
  p.contact = parse_contact(root, names);

  Section dem = root.table("dem");
  p.t_end = dem.number("t_end", 1.0, Range::positive());
  double dt = 6e-6;
  const auto word = dem.number_or_word("dt", &dt, Range::positive(), {"auto"});
  p.dt_auto = word.has_value();
  p.dt = p.dt_auto ? 6e-6 : dt;
  // At least 10 steps per contact: the same limit as an explicit dt (t_c,min/10).
  p.steps_per_collision = dem.number("steps_per_collision", 50.0, Range::closed(10, 1e4));
  if (!p.dt_auto && dem.has("steps_per_collision"))
    dem.fail("steps_per_collision",
             "sets the step of dt = \"auto\" only; this case gives dt = " + fmt(p.dt) + " s");
  parse_initial_state(dem, names, p);
  p.noise_gamma = dem.number("noise", 0.2, Range::nonnegative());
  p.noise = dem.choice("noise_distribution", NoiseDistribution::uniform, kNoiseDistributionWords);
  p.integrator = dem.choice("integrator", Integrator::ou_split, kIntegratorWords);
  parse_outputs(dem, p);
  parse_skins(dem, p);
  p.mass_scales_with_area = dem.boolean("mass_scales_with_area", false);
  p.threads = static_cast<int>(dem.integer("threads", 0, 0, 1024));
  p.execution = parse_execution(dem);

  double tc = 0;
  try {
    tc = min_contact_time(p);
  } catch (const NoReboundError& e) {  // refused at the first such pair's mass
    const std::string& a = p.species[e.species_a].name;
    root.table("species").table(a).fail(
        "mass", "gives no rebounding contact of species " + a + " with " + p.species[e.species_b].name +
                    " at kn = " + fmt(p.contact.kn) + " g/s² (" + e.what() + ", reduced mass " + fmt(e.m_red) +
                    " g): a mass far outside kn's range");
  }
  if (!p.dt_auto && p.dt > tc / 10)
    dem.fail("dt", "dt = " + fmt(p.dt) + " s is above the limit t_c,min/10 = " + fmt(tc / 10) +
                       " s (stiffest pair contact time " + fmt(tc) +
                       " s); use a smaller dt or dt = \"auto\"");
  const double skin_used = resolved_skin(p);
  if (p.tray.Lx < 3 * max_d * (1 + skin_used))
    tray.fail("Lx", "must be at least three cells (3 × (largest diameter + skin) = " +
                        fmt(3 * max_d * (1 + skin_used)) + " cm)");
  if (p.init == InitialState::file) {  // read now, so a bad file is refused before any output
    const std::string problem = initial_file_problem(p);
    if (!problem.empty()) dem.fail("init_file", problem);
  }
  dem.finish();
  return p;
}

}  // namespace granmix
