// What Simulation reports of its state: the snapshot, per-species statistics, energies, contact
// counts, momentum and memory. Velocities are reported at the step time (synced: the stored
// velocities plus the pending half kick).
#include <algorithm>
#include <cmath>

#include "particles/simulation_state.hpp"

namespace granmix {

double Simulation::time() const { return impl_->time_at(impl_->step); }
std::int64_t Simulation::step() const { return impl_->step; }
double Simulation::dt() const { return impl_->dt; }
std::size_t Simulation::size() const { return impl_->n; }
int Simulation::threads() const { return impl_->nthreads; }

std::string Simulation::kernels() const {
  const Impl& S = *impl_;
  const char* distance = S.pair_kernel == Impl::kAvx512 ? "avx512"
                         : S.pair_kernel == Impl::kAvx2 ? "avx2"
                                                        : "portable";
  return std::string(distance) + (S.contact_avx512() ? "/avx512" : "/generic");
}

void Simulation::Impl::synced(std::vector<double>& svx, std::vector<double>& svy) const {
  svx.assign(vx.begin(), vx.end());
  svy.assign(vy.begin(), vy.end());
  for (const auto& tb : touch)
    for (std::size_t q = 0; q < tb.n; ++q) {
      const std::int32_t i = tb.i[q], j = tb.j[q];
      svx[i] += half_dt * tb.fx[q] * inv_m[i];
      svy[i] += half_dt * tb.fy[q] * inv_m[i];
      svx[j] -= half_dt * tb.fx[q] * inv_m[j];
      svy[j] -= half_dt * tb.fy[q] * inv_m[j];
    }
}

Configuration Simulation::configuration() const {
  const Impl& S = *impl_;
  Configuration cfg;
  cfg.time = time();
  cfg.Lx = S.Lx;
  cfg.Ly = S.Ly;
  cfg.species_names = S.names;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  cfg.species.resize(S.n);
  cfg.x.resize(S.n);
  cfg.y.resize(S.n);
  cfg.vx.resize(S.n);
  cfg.vy.resize(S.n);
  cfg.radius.resize(S.n);
  cfg.mass.resize(S.n);
  for (std::size_t k = 0; k < S.n; ++k) {
    const std::size_t q = static_cast<std::size_t>(S.id[k]);
    double xw = S.x[k] - S.Lx * std::floor(S.x[k] / S.Lx);
    if (xw >= S.Lx) xw -= S.Lx;
    cfg.species[q] = S.sp[k];
    cfg.x[q] = xw;
    cfg.y[q] = S.y[k];
    cfg.vx[q] = svx[k];
    cfg.vy[q] = svy[k];
    cfg.radius[q] = S.r[k];
    cfg.mass[q] = S.m[k];
  }
  return cfg;
}

Simulation::SpeciesStats Simulation::stats() const {
  const Impl& S = *impl_;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  SpeciesStats out;
  out.mean_vx.assign(S.ns, 0.0);
  out.mean_vy.assign(S.ns, 0.0);
  out.kinetic_energy_per_grain.assign(S.ns, 0.0);
  std::vector<double> count(S.ns, 0.0);
  for (std::size_t k = 0; k < S.n; ++k) {
    const int q = S.sp[k];
    count[q] += 1;
    out.mean_vx[q] += svx[k];
    out.mean_vy[q] += svy[k];
    out.kinetic_energy_per_grain[q] += 0.5 * S.m[k] * (svx[k] * svx[k] + svy[k] * svy[k]);
  }
  for (int q = 0; q < S.ns; ++q)
    if (count[q] > 0) {
      out.mean_vx[q] /= count[q];
      out.mean_vy[q] /= count[q];
      out.kinetic_energy_per_grain[q] /= count[q];
    }
  out.delta_v = S.ns >= 2 ? out.mean_vx[0] - out.mean_vx[1] : 0.0;
  return out;
}

double Simulation::kinetic_energy() const {
  const Impl& S = *impl_;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  double e = 0;
  for (std::size_t k = 0; k < S.n; ++k) e += 0.5 * S.m[k] * (svx[k] * svx[k] + svy[k] * svy[k]);
  return e;
}

// Calls f(δ) for every listed touching pair (δ > 0 at the present positions).
template <class F>
void Simulation::Impl::each_overlap(F&& f) const {
  for (const auto& tb : touch)
    for (std::size_t q = 0; q < tb.n; ++q) {
      const std::int32_t i = tb.i[q], j = tb.j[q];
      double dx = x[i] - x[j];
      dx -= Lx * std::round(dx / Lx);
      const double dy = y[i] - y[j];
      const double delta = r[i] + r[j] - std::sqrt(dx * dx + dy * dy);
      if (delta > 0) f(delta);
    }
}

double Simulation::elastic_energy() const {
  double e = 0;
  impl_->each_overlap([&](double delta) { e += 0.5 * impl_->kn * delta * delta; });
  return e;
}

std::size_t Simulation::contacts() const {
  std::size_t n = 0;
  impl_->each_overlap([&](double) { ++n; });
  return n;
}

Simulation::ListSizes Simulation::list_sizes() const {
  const NeighbourList& nl = impl_->nl;
  ListSizes out;
  out.pairs = nl.size();
  for (int p = 0; p < nl.parts(); ++p) out.outer_pairs += nl.outer_part(p).n;
  return out;
}

double Simulation::momentum_x() const {
  const Impl& S = *impl_;
  std::vector<double> svx, svy;
  S.synced(svx, svy);
  double P = 0;
  for (std::size_t k = 0; k < S.n; ++k) P += S.m[k] * svx[k];
  return P;
}

std::size_t Simulation::memory_bytes() const {
  const Impl& S = *impl_;
  std::size_t bytes = sizeof(Impl) + S.nl.memory_bytes();
  for (const auto* v : {&S.x, &S.y, &S.vx, &S.vy, &S.xref, &S.yref, &S.xout, &S.yout, &S.r, &S.m, &S.inv_m,
                        &S.decay, &S.tilt_kick, &S.noise_kick})
    bytes += v->capacity() * sizeof(double);
  for (const auto* v : {&S.x_gathered, &S.y_gathered, &S.vx_gathered, &S.vy_gathered, &S.scratch_d})
    bytes += v->capacity() * sizeof(double);
  bytes += (S.id_gathered.capacity() + S.sp_gathered.capacity()) * 4;
  bytes += (S.id.capacity() + S.sp.capacity() + S.order.capacity()) * 4;
  bytes += (S.kick.capacity() + S.row_kick.capacity() + S.xy.capacity()) * sizeof(double);
  for (const auto& tb : S.touch)
    bytes += (tb.idx.capacity() + tb.i.capacity() + tb.j.capacity() + tb.foreign.capacity()) * 4 +
             (tb.dx.capacity() + tb.dy.capacity() + tb.fx.capacity() + tb.fy.capacity()) * 8 +
             tb.hit.capacity();
  // The time-skewed blocks' spare state, pair areas and per-slab tables (when used).
  const Impl::Skew& k = S.skew;
  for (const auto* v : {&k.sx, &k.sy, &k.svx, &k.svy}) bytes += v->capacity() * sizeof(double);
  for (const auto* v : {&k.tdx, &k.tdy, &k.tfx, &k.tfy}) bytes += v->capacity() * sizeof(double);
  bytes +=
      (k.ti.capacity() + k.tj.capacity() + k.idx.capacity() + k.first.capacity() + k.edge.capacity()) * 4 +
      k.hit.capacity() + k.pair0.capacity() * 8 + k.part.capacity() * sizeof(Impl::Skew::Part);
  return bytes;
}

}  // namespace granmix
