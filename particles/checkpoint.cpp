// Checkpoints of the DEM state: "GMXDEMCK", version, case hash, payload size, payload, FNV-1a 64
// of all before. The payload holds what continues the run bit for bit: the grains in their
// present order, the skin check's reference positions and centre, and the pending contact forces.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>

#include "particles/simulation_state.hpp"

namespace granmix {

// ---- checkpoints: "GMXDEMCK", version, case hash, payload size, payload, FNV-1a 64 of all before.
namespace {
constexpr char kMagic[8] = {'G', 'M', 'X', 'D', 'E', 'M', 'C', 'K'};
// The payload's layout, in order: n, n_species, step, t0, dt; the skin check's centre (box centre,
// its rate and its value at the last list update, 6 doubles: without them a resumed run would
// update its list at other steps than the run that wrote it); id, species; x, y, vx, vy; xref,
// yref (the list's reference positions) and xout, yout (the outer list's, at the last cell
// rebuild); radius, mass; the contact count, then all i, all j, all fx, all fy. A checkpoint of any
// other version is refused: its noise, contact table or list state would not continue the run.
constexpr std::uint32_t kVersion = 6;

std::uint64_t fnv1a(const char* data, std::size_t len) {
  std::uint64_t hsh = 0xcbf29ce484222325ull;
  for (std::size_t k = 0; k < len; ++k) {
    hsh ^= static_cast<unsigned char>(data[k]);
    hsh *= 0x100000001b3ull;
  }
  return hsh;
}

struct Writer {
  std::string buf;
  template <class T>
  void put(const T& v) {
    buf.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class V>
  void put_vec(const V& v, std::size_t n) {
    using T = typename V::value_type;
    buf.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
  }
};

struct Reader {
  const std::string& buf;
  std::size_t pos = 0;
  template <class T>
  T get() {
    if (pos + sizeof(T) > buf.size()) throw CheckpointError("checkpoint: truncated payload");
    T v;
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class V>
  void get_vec(V& v, std::size_t n) {
    using T = typename V::value_type;
    if (pos + n * sizeof(T) > buf.size()) throw CheckpointError("checkpoint: truncated payload");
    v.resize(n);
    std::memcpy(v.data(), buf.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
};
}  // namespace

void Simulation::save_checkpoint(std::ostream& out, std::uint64_t case_hash) const {
  const Impl& S = *impl_;
  Writer w;
  w.buf.append(kMagic, 8);
  w.put(kVersion);
  w.put(case_hash);
  Writer pl;
  pl.put(static_cast<std::uint64_t>(S.n));
  pl.put(static_cast<std::uint32_t>(S.ns));
  pl.put(S.step);
  pl.put(S.t0);
  pl.put(S.dt);
  for (double v :
       {S.centre.box_x, S.centre.box_y, S.centre.rate_x, S.centre.rate_y, S.centre.ref_x, S.centre.ref_y})
    pl.put(v);
  pl.put_vec(S.id, S.n);
  pl.put_vec(S.sp, S.n);
  for (const auto* v : {&S.x, &S.y, &S.vx, &S.vy, &S.xref, &S.yref, &S.xout, &S.yout, &S.r, &S.m})
    pl.put_vec(*v, S.n);
  std::uint64_t nt = 0;
  for (const auto& tb : S.touch) nt += tb.n;
  pl.put(nt);
  // All buffers' i, then all j, fx, fy (in thread order, as load_checkpoint reads them).
  for (const auto& tb : S.touch) pl.put_vec(tb.i, tb.n);
  for (const auto& tb : S.touch) pl.put_vec(tb.j, tb.n);
  for (const auto& tb : S.touch) pl.put_vec(tb.fx, tb.n);
  for (const auto& tb : S.touch) pl.put_vec(tb.fy, tb.n);
  w.put(static_cast<std::uint64_t>(pl.buf.size()));
  w.buf += pl.buf;
  w.put(fnv1a(w.buf.data(), w.buf.size()));
  out.write(w.buf.data(), static_cast<std::streamsize>(w.buf.size()));
  if (!out) throw CheckpointError("checkpoint: write failed");
}

namespace {
// The payload of a checkpoint read from in, after its magic, version, length, checksum and case
// hash have been checked.
std::string read_payload(std::istream& in, std::uint64_t case_hash) {
  std::string head(8 + 4 + 8 + 8, '\0');
  if (!in.read(&head[0], static_cast<std::streamsize>(head.size())))
    throw CheckpointError("checkpoint: file too short");
  if (std::memcmp(head.data(), kMagic, 8) != 0)
    throw CheckpointError("checkpoint: bad magic (not a granmix DEM checkpoint)");
  std::uint32_t version;
  std::uint64_t hash, len;
  std::memcpy(&version, head.data() + 8, 4);
  std::memcpy(&hash, head.data() + 12, 8);
  std::memcpy(&len, head.data() + 20, 8);
  if (version != kVersion)
    throw CheckpointError("checkpoint: version " + std::to_string(version) + ", this build reads " +
                          std::to_string(kVersion));
  if (len > (std::uint64_t(1) << 40)) throw CheckpointError("checkpoint: corrupt length");
  std::string payload(len, '\0');
  std::uint64_t sum = 0;
  if (!in.read(&payload[0], static_cast<std::streamsize>(len)) ||
      !in.read(reinterpret_cast<char*>(&sum), sizeof sum))
    throw CheckpointError("checkpoint: truncated");
  const std::string all = head + payload;
  if (fnv1a(all.data(), all.size()) != sum)
    throw CheckpointError("checkpoint: checksum mismatch (corrupt file)");
  if (hash != case_hash)
    throw CheckpointError("checkpoint: written for another case (hash differs); start without --resume");
  return payload;
}
}  // namespace

void Simulation::load_checkpoint(std::istream& in, std::uint64_t case_hash) {
  Impl& S = *impl_;
  const std::string payload = read_payload(in, case_hash);
  Reader rd{payload};
  const auto n = rd.get<std::uint64_t>();
  const auto ns = rd.get<std::uint32_t>();
  if (ns != static_cast<std::uint32_t>(S.ns)) throw CheckpointError("checkpoint: species count differs");
  S.step = rd.get<std::int64_t>();
  S.t0 = rd.get<double>();
  const double dt = rd.get<double>();
  if (dt != S.dt) throw CheckpointError("checkpoint: written with another dt");
  for (double* v : {&S.centre.box_x, &S.centre.box_y, &S.centre.rate_x, &S.centre.rate_y, &S.centre.ref_x,
                    &S.centre.ref_y})
    *v = rd.get<double>();
  if (!std::isfinite(S.centre.box_x + S.centre.box_y + S.centre.rate_x + S.centre.rate_y + S.centre.ref_x +
                     S.centre.ref_y))
    throw CheckpointError("checkpoint: corrupt skin-check centre");
  S.n = n;
  rd.get_vec(S.id, n);
  rd.get_vec(S.sp, n);
  for (auto* v : {&S.x, &S.y, &S.vx, &S.vy, &S.xref, &S.yref, &S.xout, &S.yout, &S.r, &S.m})
    rd.get_vec(*v, n);
  if (n == 0) throw CheckpointError("checkpoint: no grains");
  for (std::size_t k = 0; k < n; ++k)
    if (S.sp[k] < 0 || S.sp[k] >= S.ns || S.id[k] < 0 || static_cast<std::size_t>(S.id[k]) >= n ||
        !(S.r[k] > 0) || !(2 * S.r[k] <= S.Ly))
      throw CheckpointError("checkpoint: corrupt particle table");
  // The grains may differ from the ones this object was built with (run_dem resumes from a
  // placeholder instead of generating the initial state again): size the cells from them.
  double dmax = 0;
  for (std::size_t k = 0; k < n; ++k) dmax = std::max(dmax, 2 * S.r[k]);
  S.configure_list(dmax);
  S.split.clear();  // the grain count may differ
  S.setup_coefficients();
  S.kick.assign(2 * n, 0.0);
  S.xy.resize(2 * n);
  S.interleave_positions(0, n);
  // The outer list as built at the last cell rebuild, the forces' list as last filtered from it.
  S.nl.build(S.xout.data(), S.yout.data(), S.r.data(), n);
  S.nl.refilter_part(0, S.xref.data(), S.yref.data());
  S.skew.stale = true;
  S.skew.outer_checked = false;
  S.touch_recomputable = false;
  const auto nt = rd.get<std::uint64_t>();
  if (nt > S.nl.size()) throw CheckpointError("checkpoint: corrupt contact table");
  std::vector<std::int32_t> ti, tj;
  std::vector<double> fx, fy;
  rd.get_vec(ti, nt);
  rd.get_vec(tj, nt);
  rd.get_vec(fx, nt);
  rd.get_vec(fy, nt);
  for (std::size_t q = 0; q < nt; ++q)
    if (ti[q] < 0 || tj[q] < 0 || static_cast<std::size_t>(ti[q]) >= n ||
        static_cast<std::size_t>(tj[q]) >= n)
      throw CheckpointError("checkpoint: corrupt contact table");
  S.ensure_touch_capacity(nt);
  for (auto& tb : S.touch) tb.clear();
  Impl::Touch& t0 = S.touch[0];
  std::copy(ti.begin(), ti.end(), t0.i.begin());
  std::copy(tj.begin(), tj.end(), t0.j.begin());
  std::copy(fx.begin(), fx.end(), t0.fx.begin());
  std::copy(fy.begin(), fy.end(), t0.fy.begin());
  t0.n = nt;
  // Computed by no thread: its range is all grains, so every scatter reads all of its pairs.
  t0.lo = 0;
  t0.hi = static_cast<std::int32_t>(n);
}

}  // namespace granmix
