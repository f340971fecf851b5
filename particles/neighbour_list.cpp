// Cell list (counting sort, x-major cells) and the flattened half Verlet list built from it.
// Cost O(N); the pair list is (i, j, shift) arrays so the per-step distance test is one flat loop.
#include "particles/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "particles/kernel_clones.hpp"
#include "particles/pair_simd.hpp"

namespace granmix {

void NeighbourList::configure(double Lx, double Ly, double max_diameter, double skin, double outer_skin) {
  Lx_ = Lx;
  Ly_ = Ly;
  skin_ = skin;
  outer_skin_ = std::max(skin, outer_skin);
  const double side = max_diameter + outer_skin_;
  nx_ = static_cast<int>(std::floor(Lx / side));
  ny_ = std::max(1, static_cast<int>(std::floor(Ly / side)));
  if (nx_ < 3)
    throw std::invalid_argument("tray length Lx = " + std::to_string(Lx) +
                                " cm is shorter than three cells of " + std::to_string(side) +
                                " cm (largest diameter + skin)");
  cell_x_ = Lx / nx_;
  cell_y_ = Ly / ny_;
  cell_start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  cell_fill_.assign(cell_start_.size(), 0);
}

namespace {
// Clamped before the conversion, so that a non-finite position gives a cell instead of undefined
// behaviour (the step loop stops such a run anyway); for finite positions this is the truncation
// clamped to [0, n − 1]. std::max(0.0, NaN) is 0.0, and min/max let the loop vectorise.
inline int cell_index(double x, double y, double cell_x, double cell_y, int nx, int ny) {
  const double fx = std::min(std::max(0.0, x / cell_x), nx - 1.0);
  const double fy = std::min(std::max(0.0, y / cell_y), ny - 1.0);
  return static_cast<int>(fx) * ny + static_cast<int>(fy);
}
}  // namespace

void NeighbourList::cell_order(const double* x, const double* y, std::size_t n,
                               std::vector<std::int32_t>& order) {
  prepare_cells(n);
  assign_cells(x, y, 0, n);
  cell_order_assigned(n, order);
}

GRANMIX_KERNEL void NeighbourList::assign_cells(const double* x, const double* y, std::size_t a,
                                                std::size_t e) {
  std::int32_t* __restrict cell = cell_index_.data();
  const double cx = cell_x_, cy = cell_y_;
  const int nx = nx_, ny = ny_;
#pragma omp simd
  for (std::size_t i = a; i < e; ++i) cell[i] = cell_index(x[i], y[i], cx, cy, nx, ny);
}

void NeighbourList::cell_order_assigned(std::size_t n, std::vector<std::int32_t>& order) {
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_index_[i] + 1];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::copy(cell_start_.begin(), cell_start_.end(), cell_fill_.begin());
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[cell_fill_[cell_index_[i]]++] = static_cast<std::int32_t>(i);
}

void PairList::reserve(std::size_t cap, bool outer) {
  if (cap <= i.size()) return;
  i.resize(cap);
  j.resize(cap);
  shift.resize(cap);
  contact2.resize(cap);
  if (outer) inner2.resize(cap);
}

void PairList::append(const PairList& o, bool outer) {
  reserve(n + o.n, outer);
  std::copy_n(o.i.begin(), o.n, i.begin() + n);
  std::copy_n(o.j.begin(), o.n, j.begin() + n);
  std::copy_n(o.shift.begin(), o.n, shift.begin() + n);
  std::copy_n(o.contact2.begin(), o.n, contact2.begin() + n);
  if (outer) std::copy_n(o.inner2.begin(), o.n, inner2.begin() + n);
  n += o.n;
}

std::size_t PairList::memory_bytes() const {
  return (i.capacity() + j.capacity()) * 4 + (shift.capacity() + contact2.capacity() + inner2.capacity()) * 8;
}

void NeighbourList::build(const double* x, const double* y, const double* radius, std::size_t n) {
  cell_order(x, y, n, sorted_);
  pairs.n = 0;
  parts_ = 1;
  if (outer_.empty()) outer_.resize(1);
  outer_[0].n = 0;
  append_pairs<false>(0, nx_, x, y, radius, outer_[0]);
  refilter_part(0, x, y);
}

std::size_t NeighbourList::size() const {
  std::size_t total = 0;
  for (int p = 0; p < parts_; ++p) total += part(p).n;
  return total;
}

std::size_t NeighbourList::largest_part() const {
  std::size_t most = 0;
  for (int p = 0; p < parts_; ++p) most = std::max(most, part(p).n);
  return most;
}

void NeighbourList::prepare_sorted(int parts) {
  // The cells of the last cell_order hold consecutive indices after the caller's permutation:
  // build_part reads slot k as grain k.
  if (part_.size() < static_cast<std::size_t>(parts)) part_.resize(static_cast<std::size_t>(parts));
  if (outer_.size() < static_cast<std::size_t>(parts)) outer_.resize(static_cast<std::size_t>(parts));
  parts_ = parts;
}

void NeighbourList::build_part(int part, int cx0, int cx1, const double* x, const double* y,
                               const double* radius, const double* xy) {
  PairList& out = outer_[static_cast<std::size_t>(part)];
  out.n = 0;
  append_pairs<true>(cx0, cx1, x, y, radius, out);
  refilter_part(part, x, y, xy);
}

namespace {
// The outer list a refilter reads and the list it writes.
struct Filter {
  const std::int32_t* __restrict FI;
  const std::int32_t* __restrict FJ;
  const double* __restrict FS;
  const double* __restrict FC;
  const double* __restrict F2;
  std::int32_t* __restrict PI;
  std::int32_t* __restrict PJ;
  double* __restrict SH;
  double* __restrict C2;
};

#if GRANMIX_X86_DISPATCH
// refilter_part's loop for the pairs [0, k1), k1 a multiple of 8, eight per round, with positions
// from the interleaved copy XY (the same values as x, y): the distance as in the portable loop
// (the same IEEE operations), the kept pairs packed by register compresses. Returns the count.
__attribute__((target("avx512f,avx512vl,avx512dq"))) std::size_t refilter_avx512(
    const Filter& f, std::size_t k1, const double* __restrict XY) {
  const std::int32_t* __restrict FI = f.FI;
  const std::int32_t* __restrict FJ = f.FJ;
  const double* __restrict FS = f.FS;
  const double* __restrict FC = f.FC;
  const double* __restrict F2 = f.F2;
  std::int32_t* __restrict PI = f.PI;
  std::int32_t* __restrict PJ = f.PJ;
  double* __restrict SH = f.SH;
  double* __restrict C2 = f.C2;
  std::size_t nt = 0;
  for (std::size_t k = 0; k < k1; k += 8) {
    const __m512d sh = _mm512_loadu_pd(FS + k);
    const __mmask8 keep =
        _mm512_cmp_pd_mask(separations8(XY, FI + k, FJ + k, sh).r2, _mm512_loadu_pd(F2 + k), _CMP_LT_OQ);
    const __m256i pi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(FI + k));
    const __m256i pj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(FJ + k));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(PI + nt), _mm256_maskz_compress_epi32(keep, pi));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(PJ + nt), _mm256_maskz_compress_epi32(keep, pj));
    _mm512_storeu_pd(SH + nt, _mm512_maskz_compress_pd(keep, sh));
    _mm512_storeu_pd(C2 + nt, _mm512_maskz_compress_pd(keep, _mm512_loadu_pd(FC + k)));
    nt += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return nt;
}
#endif
}  // namespace

void NeighbourList::refilter_part(int part, const double* x, const double* y, const double* xy) {
  const PairList& from = outer_[static_cast<std::size_t>(part)];
  PairList& out = inner(part);
  out.reserve(from.n + 8);  // + 8: the compressing loop stores eight lanes at a time
  const Filter f{from.i.data(), from.j.data(), from.shift.data(), from.contact2.data(), from.inner2.data(),
                 out.i.data(),  out.j.data(),  out.shift.data(),  out.contact2.data()};
  // Branch-free like append_pairs: every outer pair is written at slot nt and kept by nt += hit.
  std::size_t nt = 0, k = 0;
#if GRANMIX_X86_DISPATCH
  if (xy) {
    k = from.n - from.n % 8;
    nt = refilter_avx512(f, k, xy);
  }
#else
  (void)xy;
#endif
  for (; k < from.n; ++k) {
    const std::int32_t i = f.FI[k], j = f.FJ[k];
    const double dx = x[i] - x[j] + f.FS[k], dy = y[i] - y[j];
    f.PI[nt] = i;
    f.PJ[nt] = j;
    f.SH[nt] = f.FS[k];
    f.C2[nt] = f.FC[k];
    nt += dx * dx + dy * dy < f.F2[k];
  }
  out.n = nt;
}

void NeighbourList::merge_parts() {
  for (int p = 1; p < parts_; ++p) {
    pairs.append(part_[static_cast<std::size_t>(p)]);
    outer_[0].append(outer_[static_cast<std::size_t>(p)], true);
  }
  parts_ = 1;
}

template <bool Sorted>
void NeighbourList::append_pairs(int cx0, int cx1, const double* x, const double* y, const double* radius,
                                 PairList& out) const {
  // Half stencil: own cell (k < l), then (0,+1), (+1,−1), (+1,0), (+1,+1). Cells are x-major, so
  // in slot order a grain's candidates are two runs: the rest of its own cell with the cell above,
  // and the three cells of the next column. Each grain is tested against run A, then run B.
  // Branch-free: every tested pair is written at slot nt and kept by nt += hit (about half of the
  // tested pairs are listed, so a branch here mispredicts often; measured 9-10 % of a step).
  // Before each cell the storage is grown to hold all of that cell's tests.
  std::size_t nt = out.n;
  const std::int32_t* order = sorted_.data();
  const double skin = outer_skin_, inner_skin = skin_;
  for (int cx = cx0; cx < cx1; ++cx) {
    int ncx = cx + 1;
    double sh = 0.0;
    if (ncx >= nx_) {  // the next column is the periodic image at x + Lx
      ncx -= nx_;
      sh = -Lx_;
    }
    for (int cy = 0; cy < ny_; ++cy) {
      const int c = cx * ny_ + cy;
      const int a0 = cell_start_[c], a1 = cell_start_[c + 1];
      if (a0 == a1) continue;
      const int up = std::min(cy + 1, ny_ - 1), down = std::max(cy - 1, 0);
      const int endA = cell_start_[cx * ny_ + up + 1];
      const int b0 = cell_start_[ncx * ny_ + down], b1 = cell_start_[ncx * ny_ + up + 1];
      const std::size_t tests =
          static_cast<std::size_t>(a1 - a0) * static_cast<std::size_t>(endA - a0 + b1 - b0);
      if (nt + tests > out.i.size()) {  // an outer list grows only here and in append: inner2 too
        out.n = nt;
        out.reserve(2 * (nt + tests) + 64, true);
      }
      std::int32_t* PI = out.i.data();
      std::int32_t* PJ = out.j.data();
      double* SH = out.shift.data();
      double* C2 = out.contact2.data();
      double* I2 = out.inner2.data();
      for (int k = a0; k < a1; ++k) {
        // Sorted: the grains are in cell order (build_part), slot l holds grain l.
        const std::int32_t i = Sorted ? k : order[k];
        const double xi = x[i], yi = y[i], ri = radius[i];
        const auto run = [&](int l0, int l1, double shift) {
          for (int l = l0; l < l1; ++l) {
            const std::int32_t j = Sorted ? l : order[l];
            const double dx = xi - x[j] + shift, dy = yi - y[j];
            const double rs = ri + radius[j], cut = rs + skin, inner_cut = rs + inner_skin;
            PI[nt] = i;
            PJ[nt] = j;
            SH[nt] = shift;
            C2[nt] = rs * rs;
            I2[nt] = inner_cut * inner_cut;
            nt += dx * dx + dy * dy < cut * cut;
          }
        };
        run(k + 1, endA, 0.0);
        run(b0, b1, sh);
      }
    }
  }
  out.n = nt;
}

std::size_t NeighbourList::memory_bytes() const {
  std::size_t b = pairs.memory_bytes();
  for (const auto& q : part_) b += q.memory_bytes();
  for (const auto& q : outer_) b += q.memory_bytes();
  return b +
         (cell_start_.capacity() + cell_fill_.capacity() + cell_index_.capacity() + sorted_.capacity()) * 4;
}

}  // namespace granmix
