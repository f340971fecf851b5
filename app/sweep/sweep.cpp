#include "app/sweep/sweep.hpp"

#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app/report/plot.hpp"
#include "app/report/report.hpp"
#include "app/run/progress.hpp"
#include "app/run/thread_share.hpp"
#include "app/sweep/sweep_dispersion.hpp"
#include "app/sweep/sweep_growth_band.hpp"
#include "app/sweep/sweep_ensemble.hpp"
#include "common/atomic_file.hpp"
#include "common/csv_line.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::atomic<bool> g_sweep_stop{false};
extern "C" void sweep_signal_handler(int) { g_sweep_stop.store(true); }

bool finished(const fs::path& point) { return fs::exists(point / "summary.json"); }

// A point's thread share (thread_share.hpp), beside its log: points/NNNN.threads.
std::string share_file(const fs::path& point) { return point.string() + ".threads"; }

// The cores this process may run on: its CPU affinity mask, which a batch scheduler's binding
// (Slurm's cgroups or task affinity) narrows to the job's cores, unlike hardware_concurrency().
int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  const int seen = sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0
                       ? CPU_COUNT(&set)
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return points_at_once(seen, std::getenv("SLURM_CPUS_PER_TASK"));
}

// A headline number of a point's summary: results.<module>.<key>, or null.
json lookup(const json& j, const std::string& dotted) {
  const json* cur = &j;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot - start);
    if (!cur->is_object() || !cur->contains(part)) return json();
    cur = &(*cur)[part];
    if (dot == std::string::npos) return *cur;
    start = dot + 1;
  }
}

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_text(v.get<std::string>());  // messages hold commas
  if (v.is_number_float()) {
    std::ostringstream s;
    s.precision(10);
    s << v.get<double>();
    return s.str();
  }
  return csv_text(v.dump());  // a list's commas
}

// Timings, the kernels a CPU picks and the threads a point was lent differ between machines and
// runs; sweep.csv holds only reproducible numbers.
bool run_detail(const std::string& key) {
  return key.find("wall_s") != std::string::npos || key.find("per_s") != std::string::npos ||
         key == "kernels" || key == "threads_max" || key == "model_beside_s";
}

// The dotted names of every number, string or bool under j (nested objects included, arrays
// left out), e.g. "compare.fit.c", appended to keys in first-seen order without repeats, run
// details left out.
void collect_result_keys(const json& j, const std::string& prefix, std::vector<std::string>& keys) {
  for (auto k = j.begin(); k != j.end(); ++k) {
    const std::string name = prefix.empty() ? k.key() : prefix + "." + k.key();
    if (k->is_object()) {
      collect_result_keys(*k, name, keys);
    } else if (k->is_primitive() && !k->is_null()) {
      if (run_detail(k.key())) continue;
      if (std::find(keys.begin(), keys.end(), name) == keys.end()) keys.push_back(name);
    }
  }
}

// Per result key over the points that report it as a number: count, mean, sample standard
// deviation (null below two points), min and max. For a sweep over seeds these are the spread
// of a result over realisations of one scene. A flag (true/false, e.g. compare.mode_at_cap): the
// points reporting it and how many say true.
json result_statistics(const json& rows, const std::vector<std::string>& keys) {
  json out = json::object();
  for (const auto& k : keys) {
    std::vector<double> v;
    std::size_t flags = 0, flags_true = 0;
    for (const auto& row : rows) {
      if (!row.contains("results")) continue;
      const json x = row["results"].value(k, json());
      if (x.is_number()) v.push_back(x.get<double>());
      if (x.is_boolean()) {
        ++flags;
        flags_true += x.get<bool>() ? 1 : 0;
      }
    }
    if (v.empty() && flags > 0) {
      out[k] = json{{"n", flags}, {"true", flags_true}};
      continue;
    }
    if (v.empty()) continue;
    double mean = 0;
    for (double a : v) mean += a;
    mean /= static_cast<double>(v.size());
    json st;
    st["n"] = v.size();
    st["mean"] = finite_or_null(mean);  // (a sum of huge values may overflow)
    if (v.size() >= 2) {
      double ss = 0;
      for (double a : v) ss += (a - mean) * (a - mean);
      st["std"] = finite_or_null(std::sqrt(ss / static_cast<double>(v.size() - 1)));
    } else {
      st["std"] = nullptr;
    }
    st["min"] = *std::min_element(v.begin(), v.end());
    st["max"] = *std::max_element(v.begin(), v.end());
    // The mean of the error each point quotes for it (<key>_err), beside the points' spread: a
    // spread far above it says the quoted errors are too small.
    double err_sum = 0;
    std::size_t err_n = 0;
    for (const auto& row : rows) {
      if (!row.contains("results")) continue;
      const json x = row["results"].value(k, json()), e = row["results"].value(k + "_err", json());
      if (x.is_number() && e.is_number() && std::isfinite(e.get<double>())) {
        err_sum += e.get<double>();
        ++err_n;
      }
    }
    if (err_n > 0) st["mean_err"] = err_sum / static_cast<double>(err_n);
    out[k] = st;
  }
  return out;
}

// The spread between seeds alone, pooled over the ensembles (points that differ only in the seed):
// seed_std = sqrt(Σ_e Σ_i (x_i − mean_e)² / Σ_e (n_e − 1)). Over a sweep of ν or φ the spread over
// all points holds the parameter's effect too; only this one is set beside the quoted errors.
void add_seed_spread(json& stats, const std::vector<Ensemble>& ensembles) {
  for (auto it = stats.begin(); it != stats.end(); ++it) {
    double ss = 0;
    int dof = 0;
    for (const auto& e : ensembles) {
      const auto n = e.numbers.find(it.key());
      if (n == e.numbers.end() || n->second.n < 2) continue;
      for (double x : n->second.values) ss += (x - n->second.mean) * (x - n->second.mean);
      dof += n->second.n - 1;
    }
    if (dof > 0 && std::isfinite(ss)) {
      (*it)["seed_std"] = std::sqrt(ss / dof);
      (*it)["seed_dof"] = dof;
    }
  }
}

// The axis label of a swept key, with its unit.
std::string axis_label(const CaseSpec& spec, const std::string& key) {
  if (key == "tray.nu")
    return spec.dem && spec.dem->tray.angular_nu ? "\u03bd (rad/s, drive sin(\u03bd t))" : "\u03bd (Hz)";
  if (key == "tray.A") return "A (cm)";
  if (key.find("area_fraction") != std::string::npos) return key + " (area fraction)";
  return key;
}

double number_of(const std::string& text) {
  try {
    return std::stod(text);
  } catch (const std::exception&) {
    return std::nan("");
  }
}

// The paper's Fig. 3 from the seed ensembles: the phase diagram (the most common label of each
// point and the share of seeds that give it), or lambda against the swept key (each seed, and
// the seeds' mean with its standard error).
void write_sweep_plot(const CaseSpec& spec, const std::vector<Ensemble>& ensembles,
                      const std::string& out_dir) {
  if (spec.sweep->plot == "phase_diagram") {
    // x: the species whose g(r) the label reads (the paper's big grains), whatever its name.
    std::string big_key;
    if (spec.analysis && spec.analysis->gr_species >= 0 &&
        static_cast<std::size_t>(spec.analysis->gr_species) < spec.species_names.size())
      big_key = "species." + spec.species_names[spec.analysis->gr_species] + ".area_fraction";
    std::vector<PhasePoint> pp;
    for (const auto& e : ensembles) {
      PhasePoint p{};
      int found = 0;
      bool big_found = false;
      for (const auto& [key, value] : e.keys) {
        if (key.find("area_fraction") == std::string::npos) continue;
        if (key == big_key) {
          p.phi_b = number_of(value);
          big_found = true;
        } else {
          p.phi_s = number_of(value);
        }
        ++found;
      }
      if (!big_found) continue;
      const auto label = e.labels.find("analysis.phase");
      if (found < 2 || label == e.labels.end()) continue;
      p.phase = label->second.value;
      p.agree = label->second.agree;
      p.seeds = label->second.n;
      pp.push_back(p);
    }
    write_phase_diagram(pp, (fs::path(out_dir) / "phase_diagram.png").string());
  } else if (spec.sweep->plot == "lambda") {
    PlotSpec plot;
    plot.title = "stripe wavelength of the late stage";
    plot.xlabel = axis_label(spec, spec.sweep->plot_x);
    plot.ylabel = "\u03bb (cm)";
    Series mean{"mean over seeds \u00b1 standard error", {}, {}, Series::LinePoints, 0};
    Series each{"each seed", {}, {}, Series::Points, 7};
    Series single{"one seed only (no error to draw)", {}, {}, Series::Points, 3};
    for (const auto& e : ensembles) {
      double x = std::nan("");
      for (const auto& [key, value] : e.keys)
        if (key == spec.sweep->plot_x) x = number_of(value);
      const auto l = e.numbers.find("analysis.lambda");
      if (!std::isfinite(x) || l == e.numbers.end() || l->second.n == 0) continue;
      if (!l->second.has_spread) {  // no error bar of 0: a point of one seed is marked as such
        single.x.push_back(x);
        single.y.push_back(l->second.mean);
        continue;
      }
      mean.x.push_back(x);
      mean.y.push_back(l->second.mean);
      mean.y_err.push_back(l->second.sem);
      for (double v : l->second.values) {
        each.x.push_back(x);
        each.y.push_back(v);
      }
    }
    // Every point of one seed: only those are drawn; no point at all: the empty mean, an empty plot.
    if (!mean.x.empty() || single.x.empty()) plot.series.push_back(mean);
    if (!each.x.empty()) plot.series.push_back(each);
    if (!single.x.empty()) plot.series.push_back(single);
    write_line_plot(plot, (fs::path(out_dir) / "lambda.png").string());
  }
}

}  // namespace

namespace {
// The spread over the finished points (sweep.json's statistics) of the headline results: growth
// rate, wavelengths, stripe contrast, the fitted model parameters, the DEM-model differences.
json headline_spread(const json& all) {
  json out = json::object();
  if (!all.contains("statistics")) return out;
  const json& stats = all["statistics"];
  for (auto it = stats.begin(); it != stats.end(); ++it) {
    const std::string& k = it.key();
    const bool headline = k == "analysis.growth_rate" || k == "analysis.lambda" ||
                          k == "analysis.lambda_peak" || k == "analysis.lambda_mean" ||
                          k == "analysis.stripe_contrast" || k == "analysis.dominant_mode" ||
                          k.rfind("compare.fit.", 0) == 0 || k.find(".rms_cm") != std::string::npos ||
                          k.rfind("compare.measured.", 0) == 0 || k == "compare.mode_at_cap";
    if (headline && k.find("_err") == std::string::npos) out[k] = *it;
  }
  return out;
}
}  // namespace

void add_sweep_report(const std::string& folder, Report& report, json& results) {
  if (fs::exists(report.path("phase_diagram.png")))
    report.add("phase_diagram.png",
               "Late-stage states in the (phi_b, phi_s) plane, drawn like the paper's Fig. 3a");
  if (fs::exists(report.path("lambda.png")))
    report.add("lambda.png", "Stripe wavelength at late times against the swept parameter (Fig. 3b, c)");
  if (fs::exists(report.path("dispersion.png")))
    report.add("dispersion.png", "Growth rate of each interface mode over the seeds: mean and 95 % interval");
  // One per ensemble where there are several: shown up to six (a 25-point grid's stay in the folder).
  int ensemble_plots = 0;
  while (fs::exists(report.path("dispersion_" + std::to_string(ensemble_plots + 1) + ".png"))) ++ensemble_plots;
  for (int e = 1; ensemble_plots <= 6 && e <= ensemble_plots; ++e)
    report.add("dispersion_" + std::to_string(e) + ".png",
               "Growth rate of each interface mode over the seeds of ensemble " + std::to_string(e) +
                   " (ensembles.csv row " + std::to_string(e) + "): mean and 95 % interval");
  const fs::path file = fs::path(folder) / "sweep.json";
  const json all = fs::exists(file) ? json::parse(read_file_text(file.string())) : json::object();
  const json spread = headline_spread(all);  // e.g. over seeds: realisations
  if (!spread.empty()) results["spread"] = spread;
  const json growth = all.value("ensemble_growth", json::array());
  for (const auto& g : growth) {
    if (!fs::exists(report.path(g.value("figure", "")))) continue;
    report.add(g["figure"].get<std::string>(),
               "The compared mode |h_m| in cm over " + std::to_string(g.value("seeds", 0)) +
                   " seeds: the DEM's mean with the band of \u00b1 1 sd of the seeds, and the mean of the "
                   "model predicted from each seed's measured parameters (dashed)");
  }
  if (growth.size() == 1) {
    json g = growth.front();
    g.erase("ensemble");
    g.erase("figure");
    results["ensemble_growth"] = g;
  } else if (!growth.empty()) {
    results["ensemble_growth"] = growth;
  }
}

int points_at_once(int cores_seen, const char* slurm_cpus_per_task) {
  int cores = std::max(1, cores_seen);
  if (slurm_cpus_per_task) {
    char* end = nullptr;
    const long k = std::strtol(slurm_cpus_per_task, &end, 10);
    if (end != slurm_cpus_per_task && *end == '\0' && k > 0) cores = std::min<long>(cores, k);
  }
  return cores;
}

std::string point_folder_name(std::size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04zu", index);
  return std::string("points/") + buf;
}

void validate_sweep_points(const CaseSpec& spec, const std::vector<std::string>& overrides) {
  // Every point is validated before any runs: a typo in the sweep fails now, not hours later.
  const auto points = sweep_points(*spec.sweep);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<std::string> o = overrides;
    o.insert(o.end(), points[i].begin(), points[i].end());
    try {
      load_case(spec.file, o, true);
    } catch (const schema::InputError& e) {
      // Name the point: its values come from [sweep.values], not from the command line.
      std::string values;
      for (const auto& v : points[i]) values += (values.empty() ? "" : ", ") + v;
      std::string what = e.what();
      const std::string from_set = spec.file + " (--set): ";
      if (what.rfind(from_set, 0) == 0) what = what.substr(from_set.size());
      throw schema::InputError(spec.file + ": [sweep.values] point " + std::to_string(i) + " (" + values +
                               "): " + what);
    }
  }
}

double estimated_point_cost(const CaseSpec& spec, const std::vector<std::string>& overrides,
                            const std::vector<std::string>& point) {
  std::vector<std::string> o = overrides;
  o.insert(o.end(), point.begin(), point.end());
  const CaseSpec c = load_case(spec.file, o, true);
  if (!c.dem) return 0.0;
  const DemParams& d = *c.dem;
  double grains = 0;
  for (const auto& sp : d.species)
    grains += sp.count > 0 ? static_cast<double>(sp.count)
                           : sp.area_fraction * d.tray.Lx * d.tray.Ly / mean_grain_area(sp);
  return grains * d.t_end / resolved_dt(d);
}

namespace {
// The seeds' shared model copies (app/run/model_share.hpp) serve one invocation of a sweep: a
// resumed sweep may run other code, or its case may read a file edited since.
void clear_shared_models(const fs::path& points) {
  std::error_code ec;
  std::vector<fs::path> old;
  for (const auto& e : fs::directory_iterator(points, ec))
    if (e.path().filename().string().rfind("model-", 0) == 0) old.push_back(e.path());
  for (const auto& p : old) fs::remove_all(p, ec);
}
}  // namespace

int run_sweep(const CaseSpec& spec, const RunOptions& options, const std::string& folder) {
  const auto points = sweep_points(*spec.sweep);
  int shard_i = 0, shard_n = 1;
  if (!options.shard.empty()) std::tie(shard_i, shard_n) = parse_shard(options.shard);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (static_cast<int>(i % shard_n) == shard_i && !finished(fs::path(folder) / point_folder_name(i)))
      todo.push_back(i);
  // Longest first (grains × steps): the run ends when its last point does, and a dense point
  // started last would leave the other cores idle (a Fig. 3a grid's points differ 50-fold).
  // The order changes no result: every point is its own process with its own seed.
  std::vector<double> cost(points.size(), 0.0);
  for (std::size_t i : todo) cost[i] = estimated_point_cost(spec, options.overrides, points[i]);
  std::stable_sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  fs::create_directories(fs::path(folder) / "points");
  clear_shared_models(fs::path(folder) / "points");

  int parallel = spec.sweep->parallel;
  if (parallel <= 0) parallel = usable_cores();
  struct sigaction sa {};
  sa.sa_handler = sweep_signal_handler;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  Progress progress("sweep " + spec.name, options.quiet);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, done = 0, failed = 0;
  const std::size_t total = todo.size();
  while ((next < todo.size() && !g_sweep_stop.load()) || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < parallel && !g_sweep_stop.load()) {
      const std::size_t idx = todo[next++];
      const fs::path pdir = fs::path(folder) / point_folder_name(idx);
      // Up to every core, one at first: the share file says how many at any moment.
      const std::string share = share_file(pdir);
      write_thread_share(share, 1);
      std::vector<std::string> args = {options.self_exe, "run", spec.file,    "--sweep-point",
                                       "--quiet",        "-o",  pdir.string()};
      args.insert(args.end(), {"--threads", std::to_string(parallel), "--thread-share", share});
      if (fs::exists(pdir / ".granmix-run")) args.push_back("--resume");
      for (const auto& o : options.overrides) args.insert(args.end(), {"--set", o});
      for (const auto& o : points[idx]) args.insert(args.end(), {"--set", o});
      const std::string log = pdir.string() + ".log";
      const pid_t pid = fork();
      if (pid == 0) {
        FILE* f = std::fopen(log.c_str(), "a");
        if (f) {
          dup2(fileno(f), STDOUT_FILENO);
          dup2(fileno(f), STDERR_FILENO);
        }
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
      }
      if (pid < 0) throw std::runtime_error("fork failed for sweep point " + std::to_string(idx));
      running[pid] = idx;
    }
    // Nothing left to start: the cores of the finished points go to the running ones.
    if (next >= todo.size() && !running.empty()) {
      const std::vector<int> shares = split_cores(parallel, static_cast<int>(running.size()));
      std::size_t k = 0;
      for (const auto& [p, i] : running)
        write_thread_share(share_file(fs::path(folder) / point_folder_name(i)), shares[k++]);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        if (g_sweep_stop.load())
          for (auto& [p, i] : running) kill(p, SIGTERM);  // children checkpoint and stop
        continue;
      }
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) {
      ++failed;
      if (!options.quiet)
        std::fprintf(stderr, "sweep point %zu failed (see %s.log)\n", it->second,
                     (fs::path(folder) / point_folder_name(it->second)).string().c_str());
    }
    std::error_code ec;
    fs::remove(share_file(fs::path(folder) / point_folder_name(it->second)), ec);
    running.erase(it);
    ++done;
    progress.update(static_cast<double>(done), static_cast<double>(total), 0.0, "");
  }
  progress.done();
  summarise_sweep({folder}, folder);
  if (g_sweep_stop.load()) {
    std::fprintf(stderr, "granmix: sweep interrupted; rerun with --resume to finish it\n");
    return 1;
  }
  return failed == 0 ? 0 : 1;
}

// A non-empty run of decimal digits (a point's or an ensemble's number).
static bool all_digits(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// The per-ensemble files' stem: `base` for a sweep of one ensemble, base_<e> (from 1) for several.
static std::string ensemble_stem(const std::string& base, std::size_t e, std::size_t ensembles) {
  return ensembles == 1 ? base : base + "_" + std::to_string(e + 1);
}

// The dispersion relation σ(k) of every seed ensemble from its points' analysis/growth.csv:
// dispersion.csv and dispersion.png for a sweep of one ensemble, dispersion_<e>.csv/.png (e from
// 1, in the order of ensembles.csv) for several. Ensembles whose points wrote no growth.csv get
// none; a point whose growth.csv cannot be read is left out of it.
static void write_dispersions(const std::vector<Ensemble>& ensembles,
                              const std::map<std::size_t, fs::path>& point_dirs, const std::string& out_dir) {
  for (std::size_t e = 0; e < ensembles.size(); ++e) {
    std::vector<std::vector<SeedGrowth>> seeds;
    for (int p : ensembles[e].points) {
      const auto it = point_dirs.find(static_cast<std::size_t>(p));
      if (it == point_dirs.end() || !fs::exists(it->second / "analysis" / "growth.csv")) continue;
      try {
        seeds.push_back(read_growth_csv((it->second / "analysis" / "growth.csv").string()));
      } catch (const std::exception&) {
        continue;
      }
    }
    if (seeds.empty()) continue;
    const std::string stem = ensemble_stem("dispersion", e, ensembles.size());
    const std::vector<DispersionRow> rows = seed_dispersion(seeds);
    write_file_atomic((fs::path(out_dir) / (stem + ".csv")).string(), dispersion_csv(rows));
    write_dispersion_plot(rows, (fs::path(out_dir) / (stem + ".png")).string());
  }
}

// The compared mode's growth of every seed ensemble from its points' compare/amplitudes.csv:
// ensemble_growth.csv / .png (ensemble_growth_<e> for several ensembles, as for the dispersion),
// and the headline of each ({ensemble, seeds, rms_cm, rms_rel, within_2sem}) for sweep.json.
// Ensembles whose points ran no comparison get none.
static json write_growth_bands(const std::vector<Ensemble>& ensembles,
                               const std::map<std::size_t, fs::path>& point_dirs, const std::string& out_dir) {
  json out = json::array();
  for (std::size_t e = 0; e < ensembles.size(); ++e) {
    std::vector<SeedAmplitudes> seeds;
    for (int p : ensembles[e].points) {
      const auto it = point_dirs.find(static_cast<std::size_t>(p));
      if (it == point_dirs.end()) continue;
      const fs::path file = it->second / "compare" / "amplitudes.csv";
      if (!fs::exists(file)) continue;
      try {
        seeds.push_back(read_compare_amplitudes(file.string()));
      } catch (const std::exception&) {
        continue;
      }
    }
    if (seeds.size() < 2) continue;
    const std::string stem = ensemble_stem("ensemble_growth", e, ensembles.size());
    const GrowthBand band = growth_band(seeds);
    write_file_atomic((fs::path(out_dir) / (stem + ".csv")).string(), growth_band_csv(band));
    write_growth_band_plot(band, (fs::path(out_dir) / (stem + ".png")).string());
    json j;
    j["ensemble"] = e + 1;
    j["figure"] = stem + ".png";
    j["seeds"] = band.seeds;
    if (band.skipped > 0) j["skipped_seeds"] = band.skipped;
    if (band.compared) {
      j["rms_cm"] = band.rms_cm;
      j["rms_rel"] = band.rms_rel;
      j["within_2sem"] = band.within_2sem;
    }
    out.push_back(j);
  }
  return out;
}

// dispersion[_<e>].csv/.png and ensemble_growth[_<e>].csv/.png, as ensemble_stem names them.
void remove_ensemble_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  auto ours = [](const std::string& stem, const std::string& base) {
    return stem == base || (stem.rfind(base + "_", 0) == 0 && all_digits(stem.substr(base.size() + 1)));
  };
  std::vector<fs::path> old;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string(), stem = e.path().stem().string();
    if ((ext == ".csv" || ext == ".png") && (ours(stem, "dispersion") || ours(stem, "ensemble_growth")))
      old.push_back(e.path());
  }
  for (const auto& p : old) fs::remove(p, ec);
}

// The case hash a folder was made with: its run marker, else (a folder put together by hand)
// that of its case.toml.
std::uint64_t run_identity(const fs::path& dir) {
  if (const auto h = run_marker_hash(dir.string())) return *h;
  return load_case((dir / "case.toml").string(), {}).hash;
}

// A point's folder is named by its index alone (points/0003); anything else there (a copy,
// points/0003.bak) is not a point.
bool point_index(const fs::path& dir, std::size_t* idx) {
  const std::string name = dir.filename().string();
  if (name.size() > 12 || !all_digits(name)) return false;
  *idx = std::stoul(name);
  return true;
}

bool has_finished_point(const std::string& folder) {
  std::error_code ec;
  std::size_t idx = 0;
  for (const auto& e : fs::directory_iterator(fs::path(folder) / "points", ec))
    if (e.is_directory() && point_index(e.path(), &idx) && finished(e.path())) return true;
  return false;
}

SweepCount summarise_sweep(const std::vector<std::string>& folders, const std::string& out_dir) {
  std::string case_file;
  std::uint64_t case_hash = 0;
  std::map<std::size_t, json> results;  // index → summary
  std::map<std::size_t, fs::path> point_dirs;
  for (const auto& f : folders) {
    const fs::path dir(f);
    if (!fs::exists(dir / "case.toml")) throw schema::InputError(f + ": not a sweep folder (no case.toml)");
    // The run's identity, as --resume checks it (the folder's .granmix-run, written from the case
    // as given): shards may differ in sweep.parallel only, and may come from other checkouts.
    const std::uint64_t hash = run_identity(dir);
    if (case_file.empty()) {
      case_file = (dir / "case.toml").string();
      case_hash = hash;
    } else if (hash != case_hash) {
      throw schema::InputError(f + ": holds a sweep of another case than " + folders.front() +
                               "; not merged");
    }
    if (!fs::exists(dir / "points")) continue;
    for (const auto& e : fs::directory_iterator(dir / "points")) {
      if (!e.is_directory() || !finished(e.path())) continue;
      std::size_t idx = 0;
      if (!point_index(e.path(), &idx)) continue;
      results[idx] = json::parse(read_file_text((e.path() / "summary.json").string()));
      point_dirs[idx] = e.path();
    }
  }
  if (case_file.empty()) throw schema::InputError("gather: no sweep folders given");
  const CaseSpec spec = load_case(case_file, {});
  if (!spec.sweep) throw schema::InputError(case_file + ": the case has no [sweep]");
  const auto points = sweep_points(*spec.sweep);

  // Columns: the swept keys, then every headline result any point reported, nested ones by
  // their dotted path (sorted, stable).
  std::vector<std::string> result_keys;
  for (const auto& [i, s] : results)
    if (s.contains("results") && s["results"].is_object()) collect_result_keys(s["results"], "", result_keys);
  std::sort(result_keys.begin(), result_keys.end());
  std::ostringstream csv;
  csv << "point";
  for (const auto& a : spec.sweep->axes) csv << "," << a.key;
  for (const auto& k : result_keys) csv << "," << k;
  csv << "\n";
  json all = json::array();
  for (const auto& [i, s] : results) {
    if (i >= points.size()) continue;
    csv << i;
    json row;
    row["point"] = i;
    for (std::size_t a = 0; a < spec.sweep->axes.size(); ++a) {
      const std::string& assignment = points[i][a];
      const std::string value = assignment.substr(assignment.find('=') + 1);
      csv << "," << csv_text(value);
      row["keys"][spec.sweep->axes[a].key] = value;
    }
    for (const auto& k : result_keys) {
      const json v = lookup(s["results"], k);
      csv << "," << csv_cell(v);
      row["results"][k] = v;
    }
    csv << "\n";
    all.push_back(row);
  }
  fs::create_directories(out_dir);
  write_file_atomic((fs::path(out_dir) / "sweep.csv").string(), csv.str());
  json summary;
  summary["case"] = spec.name;
  summary["points_total"] = points.size();
  summary["points_finished"] = results.size();
  summary["points"] = all;
  std::vector<std::string> axes;
  for (const auto& a : spec.sweep->axes) axes.push_back(a.key);
  const std::vector<Ensemble> ensembles = seed_ensembles(all, axes);
  json stats = result_statistics(all, result_keys);
  add_seed_spread(stats, ensembles);
  summary["statistics"] = stats;
  std::ostringstream st_csv;
  st_csv << "result,n,mean,std,min,max,true\n";  // true: how many say true, for a flag (then no mean)
  for (auto it = stats.begin(); it != stats.end(); ++it) {
    const json& q = *it;
    st_csv << it.key() << "," << q["n"].get<std::size_t>() << ",";
    if (q.contains("true"))
      st_csv << ",,,," << q["true"].get<std::size_t>() << "\n";
    else
      st_csv << csv_cell(q["mean"]) << "," << csv_cell(q["std"]) << "," << csv_cell(q["min"]) << ","
             << csv_cell(q["max"]) << ",\n";
  }
  write_file_atomic((fs::path(out_dir) / "sweep_statistics.csv").string(), st_csv.str());
  write_file_atomic((fs::path(out_dir) / "ensembles.csv").string(), ensembles_csv(ensembles));

  write_sweep_plot(spec, ensembles, out_dir);
  remove_ensemble_files(out_dir);  // a regather with fewer ensembles leaves none of the old ones
  write_dispersions(ensembles, point_dirs, out_dir);
  const json bands = write_growth_bands(ensembles, point_dirs, out_dir);
  if (!bands.empty()) summary["ensemble_growth"] = bands;
  write_file_atomic((fs::path(out_dir) / "sweep.json").string(), summary.dump(2) + "\n");
  return {static_cast<int>(results.size()), static_cast<int>(points.size())};
}

}  // namespace granmix
