// Event loop of a DEM run: advances the Simulation to the next output step (frames, series,
// snapshots, checkpoints, end), in chunks of at most 20000 steps so that stop requests are seen
// (2000 while the caller limits the threads, so that they come back soon).
// Output times are converted to steps once (round(t/dt)) so a resumed run hits the same steps.
#include "particles/dem_run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "common/atomic_file.hpp"
#include "particles/frames_io.hpp"
#include "particles/hash.hpp"
#include "particles/simulation.hpp"
#include "particles/team_choice.hpp"

namespace granmix {

namespace {
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "stop flag must be lock-free");

constexpr char kRunMagic[8] = {'G', 'M', 'X', 'D', 'E', 'M', 'R', 'N'};

// One grain of the first species mid-tray: enough to construct a Simulation whose state a
// checkpoint then replaces.
Configuration placeholder_configuration(const DemParams& p) {
  Configuration c;
  c.Lx = p.tray.Lx;
  c.Ly = p.tray.Ly;
  for (const auto& s : p.species) c.species_names.push_back(s.name);
  c.add_grain(0, 0.5 * c.Lx, 0.5 * c.Ly, 0.5 * std::min(p.species.at(0).diameter, c.Ly),
              p.species.at(0).mass);
  return c;
}

std::int64_t to_steps(double t, double dt) { return static_cast<std::int64_t>(std::llround(t / dt)); }

// Next multiple of `every_steps` strictly after `step` (every_steps ≤ 0: never).
std::int64_t next_multiple(std::int64_t step, std::int64_t every) {
  if (every <= 0) return INT64_MAX;
  return (step / every + 1) * every;
}

// Frames: multiples of `every`, plus multiples of `early` up to step `early_until` (dense early
// frames resolve the growth, sparse late ones the stripes). A function of the step only, so a
// resumed run writes the same frames.
std::int64_t next_frame_step(std::int64_t step, std::int64_t every, std::int64_t early,
                             std::int64_t early_until) {
  std::int64_t next = next_multiple(step, every);
  const std::int64_t e = next_multiple(step, early);
  if (e <= early_until) next = std::min(next, e);
  return next;
}

void write_series_header(std::ostream& out, const DemParams& p) {
  out << "t";
  for (const auto& s : p.species) out << ",vx_" << s.name << ",ke_" << s.name;
  if (p.species.size() >= 2) out << ",delta_v";
  out << '\n';
}

// A series value that overflowed (finite velocities whose kinetic energy is not, e.g. |v| ~ 1e300
// from an init file) stops the run instead of writing "inf"; names the fastest grain.
void check_finite_stats(const Simulation& sim, const Simulation::SpeciesStats& st, const DemParams& p) {
  bool ok = std::isfinite(st.delta_v);
  for (std::size_t q = 0; q < st.mean_vx.size(); ++q)
    ok = ok && std::isfinite(st.mean_vx[q]) && std::isfinite(st.kinetic_energy_per_grain[q]);
  if (ok) return;
  const Configuration c = sim.configuration();
  std::size_t k = 0;
  double vmax = -1;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double v = std::hypot(c.vx[i], c.vy[i]);
    if (!(v <= vmax)) k = i, vmax = v;
  }
  std::ostringstream os;
  os.precision(6);
  os << "step " << sim.step() << " (t = " << sim.time() << " s): particle " << k << " (species "
     << (c.size() ? c.species_names.at(c.species[k]) : "?") << ", |v| = " << vmax
     << " cm/s): the per-species velocity or kinetic energy is not finite; likely cause: initial velocities "
        "far too"
     << " large, or dt = " << sim.dt() << " s too large / kn = " << p.contact.kn << " g/s² too stiff";
  throw NumericalError(os.str());
}

void write_series_row(std::ostream& out, const Simulation& sim, const DemParams& p) {
  const auto st = sim.stats();
  check_finite_stats(sim, st, p);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", sim.time());
  out << buf;
  for (std::size_t q = 0; q < st.mean_vx.size(); ++q) {
    std::snprintf(buf, sizeof buf, ",%.10g,%.10g", st.mean_vx[q], st.kinetic_energy_per_grain[q]);
    out << buf;
  }
  if (st.mean_vx.size() >= 2) {
    std::snprintf(buf, sizeof buf, ",%.10g", st.delta_v);
    out << buf;
  }
  out << '\n';
}

void write_checkpoint(const std::string& path, const Simulation& sim, std::uint64_t hash,
                      std::uint64_t frames_len, std::uint64_t series_len) {
  std::string head(kRunMagic, 8);
  head.append(reinterpret_cast<const char*>(&frames_len), 8);
  head.append(reinterpret_cast<const char*>(&series_len), 8);
  const std::uint64_t sum = fnv1a64(head);
  head.append(reinterpret_cast<const char*>(&sum), 8);
  AtomicFile f(path, std::ios::out | std::ios::trunc | std::ios::binary);
  f.stream().write(head.data(), static_cast<std::streamsize>(head.size()));
  sim.save_checkpoint(f.stream(), hash);
  f.commit();
}
// The run's output schedule in steps (round(t/dt) once, so a resumed run hits the same steps).
struct OutputSteps {
  std::int64_t end = 0;
  std::int64_t frame_every = 0, frame_early = 0, frame_early_until = -1;
  std::int64_t series_every = 0, ckpt_every = 0;
  std::vector<std::int64_t> snapshots;  // sorted
};

OutputSteps output_steps(const DemParams& p, double dt) {
  const auto period = [dt](double every) -> std::int64_t {
    return every > 0 ? std::max<std::int64_t>(1, to_steps(every, dt)) : 0;
  };
  OutputSteps o;
  o.end = to_steps(p.t_end, dt);
  o.frame_every = period(p.dump_every);
  o.frame_early = period(p.dump_early_every);
  o.frame_early_until = o.frame_early > 0 ? to_steps(p.dump_early_until, dt) : -1;
  o.series_every = period(p.series_every);
  o.ckpt_every = period(p.checkpoint_every);
  for (double t : p.snapshots) o.snapshots.push_back(to_steps(t, dt));
  std::sort(o.snapshots.begin(), o.snapshots.end());
  return o;
}

// Reads the run checkpoint (its header: the lengths of frames.xyz and series.csv it covers, then
// the Simulation's state) into `sim`; returns the two lengths.
std::pair<std::uint64_t, std::uint64_t> load_run_checkpoint(const std::string& ckpt_path, Simulation& sim,
                                                            std::uint64_t case_hash) {
  std::ifstream in(ckpt_path, std::ios::binary);
  if (!in) throw CheckpointError("cannot resume: " + ckpt_path + " is missing");
  char head[32];
  if (!in.read(head, 32) || std::memcmp(head, kRunMagic, 8) != 0)
    throw CheckpointError(ckpt_path + ": not a granmix DEM run checkpoint");
  std::uint64_t frames_len, series_len, sum;
  std::memcpy(&frames_len, head + 8, 8);
  std::memcpy(&series_len, head + 16, 8);
  std::memcpy(&sum, head + 24, 8);
  if (fnv1a64(std::string(head, 24)) != sum)
    throw CheckpointError(ckpt_path + ": checksum mismatch (corrupt file)");
  try {
    sim.load_checkpoint(in, case_hash);
  } catch (const CheckpointError& e) {  // name the file
    throw CheckpointError(ckpt_path + ": " + e.what());
  }
  return {frames_len, series_len};
}

// Cuts each output's .part back to the length the checkpoint covers.
void truncate_parts(const std::string& frames_path, std::uint64_t frames_len, const std::string& series_path,
                    std::uint64_t series_len) {
  namespace fs = std::filesystem;
  for (const auto& [part, len] :
       {std::pair{frames_path + ".part", frames_len}, std::pair{series_path + ".part", series_len}}) {
    if (!fs::exists(part) || fs::file_size(part) < len)
      throw CheckpointError("cannot resume: " + part + " is missing or shorter than the checkpoint says");
    fs::resize_file(part, len);
  }
}

// The open outputs of a run.
struct RunFiles {
  AtomicFile& frames;
  AtomicFile& series;
  const std::string& ckpt_path;
};

void checkpoint_now(const RunFiles& f, const Simulation& sim, std::uint64_t case_hash) {
  f.frames.stream().flush();
  f.series.stream().flush();
  const auto fl = static_cast<std::uint64_t>(f.frames.stream().tellp());
  const auto sl = static_cast<std::uint64_t>(f.series.stream().tellp());
  write_checkpoint(f.ckpt_path, sim, case_hash, fl, sl);
}

// Advances `sim` to the end step, writing every output at its step and reporting progress;
// returns true when a stop request ended it early. Adds the time run on fewer threads (lent to
// the caller) to *lent_s and keeps the most threads an advance call ran on in *threads_max.
bool advance_to_end(Simulation& sim, const DemParams& p, const DemRunOptions& opt, const OutputSteps& o,
                    const RunFiles& files, double* lent_s, int* threads_max) {
  std::int64_t next_frame = next_frame_step(sim.step(), o.frame_every, o.frame_early, o.frame_early_until);
  std::int64_t next_series = next_multiple(sim.step(), o.series_every);
  std::int64_t next_ckpt = next_multiple(sim.step(), o.ckpt_every);
  auto snap_it = std::upper_bound(o.snapshots.begin(), o.snapshots.end(), sim.step());
  auto last_report = std::chrono::steady_clock::now();
  const auto start = last_report;
  std::int64_t last_report_step = sim.step();
  TeamChooser chooser;
  const auto seconds = [&start](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(t - start).count();
  };
  while (sim.step() < o.end) {
    if (g_stop.load(std::memory_order_relaxed)) return true;
    int allowed = opt.threads_now ? opt.threads_now() : 0;
    if (opt.choose_team) {
      const int team =
          chooser.choose(allowed > 0 ? allowed : sim.threads(), seconds(std::chrono::steady_clock::now()));
      allowed = team >= sim.threads() ? 0 : team;
    }
    sim.limit_threads(allowed);
    const bool limited = allowed > 0 && allowed < sim.threads();
    std::int64_t target = std::min({o.end, next_frame, next_series, next_ckpt,
                                    sim.step() + (limited || opt.choose_team ? 2000 : 20000)});
    if (snap_it != o.snapshots.end()) target = std::min(target, *snap_it);
    const auto before = std::chrono::steady_clock::now();
    const std::int64_t from = sim.step();
    sim.advance(target - from);
    const auto after = std::chrono::steady_clock::now();
    const double took = std::chrono::duration<double>(after - before).count();
    if (limited) *lent_s += took;
    *threads_max = std::max(*threads_max, sim.timings().team);
    if (took > 0)
      chooser.record(sim.timings().team, static_cast<double>(sim.step() - from) / took, seconds(after));
    const std::int64_t st = sim.step();
    if (st == next_frame) {
      write_xyz_frame(files.frames.stream(), sim.configuration());
      next_frame = next_frame_step(st, o.frame_every, o.frame_early, o.frame_early_until);
    }
    if (st == next_series) {
      write_series_row(files.series.stream(), sim, p);
      next_series = next_multiple(st, o.series_every);
    }
    while (snap_it != o.snapshots.end() && *snap_it <= st) {
      if (*snap_it == st && opt.on_snapshot) opt.on_snapshot(sim.configuration());
      ++snap_it;
    }
    if (st == next_ckpt && st < o.end) {
      checkpoint_now(files, sim, opt.case_hash);
      next_ckpt = next_multiple(st, o.ckpt_every);
    }
    const auto now = std::chrono::steady_clock::now();
    const double since = std::chrono::duration<double>(now - last_report).count();
    if (opt.on_progress && (since > 1.0 || st == o.end)) {
      opt.on_progress(sim.time(), p.t_end, since > 0 ? (st - last_report_step) / since : 0.0);
      last_report = now;
      last_report_step = st;
    }
  }
  return false;
}
}  // namespace

void request_stop() { g_stop.store(true, std::memory_order_relaxed); }
void clear_stop_request() { g_stop.store(false, std::memory_order_relaxed); }

DemRunResult run_dem(const DemParams& p, const DemRunOptions& opt) {
  namespace fs = std::filesystem;
  clear_stop_request();
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string frames_path = opt.out_dir + "/frames.xyz";
  const std::string series_path = opt.out_dir + "/series.csv";
  const std::string ckpt_path = opt.out_dir + "/checkpoint.bin";
  if (!fs::is_directory(opt.out_dir)) throw IoError("DEM output folder " + opt.out_dir + " does not exist");

  // A resume loads every grain from the checkpoint: start from a one-grain placeholder rather than
  // generating the initial state again (a dense polydisperse start takes a minute to pack).
  Simulation sim = opt.resume ? Simulation(p, placeholder_configuration(p)) : Simulation(p);
  const OutputSteps o = output_steps(p, sim.dt());
  if (opt.resume) {
    const auto [frames_len, series_len] = load_run_checkpoint(ckpt_path, sim, opt.case_hash);
    if (sim.step() >= o.end && fs::exists(frames_path) && fs::exists(series_path)) {
      DemRunResult done;
      done.final_time = sim.time();
      done.final_delta_v = sim.stats().delta_v;
      done.particles = sim.size();
      done.kernels = sim.kernels();
      return done;  // the run had completed
    }
    truncate_parts(frames_path, frames_len, series_path, series_len);
  }
  const auto mode = opt.resume ? (std::ios::out | std::ios::app) : (std::ios::out | std::ios::trunc);
  AtomicFile frames(frames_path, mode), series(series_path, mode);
  const RunFiles files{frames, series, ckpt_path};
  const std::int64_t start_step = sim.step();
  const auto rebuilds0 = sim.timings().rebuilds, refilters0 = sim.timings().refilters;
  if (!opt.resume) {
    write_series_header(series.stream(), p);
    if (o.frame_every > 0 || o.frame_early > 0) write_xyz_frame(frames.stream(), sim.configuration());
    if (o.series_every > 0) write_series_row(series.stream(), sim, p);
    for (auto s : o.snapshots)
      if (s == 0 && opt.on_snapshot) opt.on_snapshot(sim.configuration());
  }

  DemRunResult res;
  res.interrupted = advance_to_end(sim, p, opt, o, files, &res.lent_s, &res.threads_max);
  checkpoint_now(files, sim, opt.case_hash);
  if (res.interrupted) {
    frames.release();
    series.release();
  } else {
    frames.commit();
    series.commit();
  }
  res.steps = sim.step() - start_step;
  res.total_steps = sim.step();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.particles = sim.size();
  res.particle_steps_per_s = res.wall_s > 0 ? res.steps * static_cast<double>(sim.size()) / res.wall_s : 0;
  res.final_time = sim.time();
  res.final_delta_v = sim.stats().delta_v;
  res.rebuilds = sim.timings().rebuilds - rebuilds0;
  res.kernels = sim.kernels();
  res.refilters = sim.timings().refilters - refilters0;
  return res;
}

}  // namespace granmix
