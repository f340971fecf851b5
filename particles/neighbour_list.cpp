// Cell list (counting sort, x-major cells) and the flattened half Verlet list built from it.
// Cost O(N); the pair list is (i, j, shift) arrays so the per-step distance test is one flat loop.
#include "particles/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace granmix {

void NeighbourList::configure(double Lx, double Ly, double max_diameter, double skin) {
  Lx_ = Lx;
  Ly_ = Ly;
  skin_ = skin;
  const double side = max_diameter + skin;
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

int NeighbourList::cell_of(double x, double y) const {
  int cx = static_cast<int>(x / cell_x_);
  int cy = static_cast<int>(y / cell_y_);
  cx = std::min(std::max(cx, 0), nx_ - 1);
  cy = std::min(std::max(cy, 0), ny_ - 1);
  return cx * ny_ + cy;
}

void NeighbourList::cell_order(const double* x, const double* y, std::size_t n,
                               std::vector<std::int32_t>& order) {
  cell_index_.resize(n);
  std::fill(cell_start_.begin(), cell_start_.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_index_[i] = cell_of(x[i], y[i]);
    ++cell_start_[cell_index_[i] + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::copy(cell_start_.begin(), cell_start_.end(), cell_fill_.begin());
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[cell_fill_[cell_index_[i]]++] = static_cast<std::int32_t>(i);
}

void NeighbourList::build(const double* x, const double* y, const double* radius, std::size_t n) {
  cell_order(x, y, n, sorted_);
  clear_pairs(pi, pj, shift, contact2);
  append_pairs(0, nx_, x, y, radius, pi, pj, shift, contact2);
}

void NeighbourList::prepare_sorted(std::size_t n, int parts) {
  // The cells of the last cell_order hold consecutive indices after the caller's permutation.
  sorted_.resize(n);
  for (std::size_t k = 0; k < n; ++k) sorted_[k] = static_cast<std::int32_t>(k);
  if (part_.size() < static_cast<std::size_t>(parts)) part_.resize(static_cast<std::size_t>(parts));
}

void NeighbourList::build_part(int part, int parts, const double* x, const double* y, const double* radius) {
  // Part p takes the cell columns [nx p/P, nx (p+1)/P): the parts in order are the serial list.
  const int cx0 = nx_ * part / parts, cx1 = nx_ * (part + 1) / parts;
  if (part == 0) {
    clear_pairs(pi, pj, shift, contact2);
    append_pairs(cx0, cx1, x, y, radius, pi, pj, shift, contact2);
  } else {
    Part& q = part_[static_cast<std::size_t>(part)];
    clear_pairs(q.pi, q.pj, q.shift, q.contact2);
    append_pairs(cx0, cx1, x, y, radius, q.pi, q.pj, q.shift, q.contact2);
  }
}

void NeighbourList::merge_parts(int parts) {
  for (int p = 1; p < parts; ++p) {
    const Part& q = part_[static_cast<std::size_t>(p)];
    pi.insert(pi.end(), q.pi.begin(), q.pi.end());
    pj.insert(pj.end(), q.pj.begin(), q.pj.end());
    shift.insert(shift.end(), q.shift.begin(), q.shift.end());
    contact2.insert(contact2.end(), q.contact2.begin(), q.contact2.end());
  }
}

void NeighbourList::clear_pairs(std::vector<std::int32_t>& ti, std::vector<std::int32_t>& tj,
                                std::vector<double>& tshift, std::vector<double>& tc2) {
  ti.clear();
  tj.clear();
  tshift.clear();
  tc2.clear();
}

void NeighbourList::append_pairs(int cx0, int cx1, const double* x, const double* y, const double* radius,
                                 std::vector<std::int32_t>& ti, std::vector<std::int32_t>& tj,
                                 std::vector<double>& tshift, std::vector<double>& tc2) const {
  auto test_pair = [&](std::int32_t i, std::int32_t j, double sh) {
    const double dx = x[i] - x[j] + sh, dy = y[i] - y[j];
    const double cut = radius[i] + radius[j] + skin_;
    if (dx * dx + dy * dy < cut * cut) {
      ti.push_back(i);
      tj.push_back(j);
      tshift.push_back(sh);
      const double rs = radius[i] + radius[j];
      tc2.push_back(rs * rs);
    }
  };
  // Half stencil: own cell (k < l), then (0,+1), (+1,−1), (+1,0), (+1,+1).
  static const int stencil[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
  for (int cx = cx0; cx < cx1; ++cx)
    for (int cy = 0; cy < ny_; ++cy) {
      const int c = cx * ny_ + cy;
      const int a0 = cell_start_[c], a1 = cell_start_[c + 1];
      for (int k = a0; k < a1; ++k)
        for (int l = k + 1; l < a1; ++l) test_pair(sorted_[k], sorted_[l], 0.0);
      for (const auto& s : stencil) {
        const int ncy = cy + s[1];
        if (ncy < 0 || ncy >= ny_) continue;
        int ncx = cx + s[0];
        double sh = 0.0;
        if (ncx >= nx_) {  // neighbour cell is the periodic image at x + Lx
          ncx -= nx_;
          sh = -Lx_;
        }
        const int nc = ncx * ny_ + ncy;
        const int b0 = cell_start_[nc], b1 = cell_start_[nc + 1];
        for (int k = a0; k < a1; ++k)
          for (int l = b0; l < b1; ++l) test_pair(sorted_[k], sorted_[l], sh);
      }
    }
}

std::size_t NeighbourList::memory_bytes() const {
  return pi.capacity() * 4 + pj.capacity() * 4 + (shift.capacity() + contact2.capacity()) * 8 +
         (cell_start_.capacity() + cell_fill_.capacity() + cell_index_.capacity() +
          sorted_.capacity()) * 4 +
         parts_bytes();
}

std::size_t NeighbourList::parts_bytes() const {
  std::size_t b = 0;
  for (const auto& q : part_) b += (q.pi.capacity() + q.pj.capacity()) * 4 + (q.shift.capacity() + q.contact2.capacity()) * 8;
  return b;
}

}  // namespace granmix
