// Cell list and flattened half Verlet list for disks in a tray periodic in x (length Lx) with walls
// at y = 0, Ly. A pair (i, j) is listed when |r_i − r_j| < R_i + R_j + skin; the periodic image is
// stored as a shift added to x_i − x_j, valid while positions stay unwrapped until the next build.
//
// Two levels: the cells build an outer list with a wider skin (outer_skin ≥ skin), and the list
// the force loop reads is the outer list's pairs within R_i + R_j + skin, filtered from it in its
// order (refilter: one pass over the outer pairs, no cell sort). The outer list holds every pair
// within R_i + R_j + skin of a refilter while the grains' displacements since the outer build
// span a box of diagonal ≤ outer_skin − skin (the caller checks).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "particles/grain_array.hpp"

namespace granmix {

// Listed pairs as a structure of arrays. The vectors are storage: they only grow (to the largest
// list seen, so a rebuild neither reallocates nor re-initialises them) and n pairs are valid.
struct PairList {
  GrainArray<std::int32_t> i, j;  // pair members, i < j not implied
  GrainArray<double> shift;       // cm, added to x_i − x_j
  GrainArray<double> contact2;    // (R_i + R_j)², the squared contact distance of the pair
  GrainArray<double> inner2;      // outer lists only: (R_i + R_j + skin)², the inner list's cut
  std::size_t n = 0;

  std::size_t size() const { return n; }
  // Grows the storage to at least cap pairs, keeping the first n (inner2 too when outer).
  void reserve(std::size_t cap, bool outer = false);
  // Appends o's pairs after these.
  void append(const PairList& o, bool outer = false);
  std::size_t memory_bytes() const;
};

class NeighbourList {
 public:
  // Sets the geometry; cell side ≥ max diameter + skin. Throws std::invalid_argument when the tray
  // is shorter than three cells in x.
  void configure(double Lx, double Ly, double max_diameter, double skin) {
    configure(Lx, Ly, max_diameter, skin, skin);
  }
  // Two levels: cell side ≥ max diameter + outer_skin; outer_skin < skin is taken as skin.
  void configure(double Lx, double Ly, double max_diameter, double skin, double outer_skin);
  // Cell-sorted order of the particles (stable counting sort, cells x-major): order[k] is the old
  // index of the particle that goes to slot k. x must lie in [0, Lx).
  void cell_order(const double* x, const double* y, std::size_t n, std::vector<std::int32_t>& order);
  // The same in two steps, the first one split over threads: prepare_cells(n) once, then
  // assign_cells for disjoint ranges [a, e) that cover [0, n) (concurrently), then
  // cell_order_assigned.
  void prepare_cells(std::size_t n) { cell_index_.resize(n); }
  void assign_cells(const double* x, const double* y, std::size_t a, std::size_t e);
  void cell_order_assigned(std::size_t n, std::vector<std::int32_t>& order);
  // Builds the half list (and the outer one) from positions in [0, Lx) × [0, Ly] and radii.
  void build(const double* x, const double* y, const double* radius, std::size_t n);
  // The same for particles already permuted into the order of the last cell_order call (same
  // positions, no second sort), split over threads: prepare_sorted once, then build_part(p, …)
  // for p = 0 … P−1 (concurrently: part p writes only its own buffers), part p taking the cell
  // columns [cx0, cx1) with the parts' columns consecutive from 0 to columns(). The parts in
  // order are build's list, pair for pair, for any P and any such split; the thread that built a
  // part can use it in place (part(p)), or merge_parts() joins them into one (part(0)).
  void prepare_sorted(int parts);
  void build_part(int part, int cx0, int cx1, const double* x, const double* y, const double* radius,
                  const double* xy = nullptr);
  // The list of part p (or the whole list, p = 0, after build or merge_parts) filtered again from
  // its outer list at the positions x, y (unwrapped since that build). Concurrently for distinct p.
  // xy: the same positions interleaved, or null; given (only on an AVX-512 CPU: the caller has
  // checked, as Simulation's choose_pair_kernel does), the filter reads it with AVX-512 (the same
  // pairs, faster).
  void refilter_part(int part, const double* x, const double* y, const double* xy = nullptr);
  void merge_parts();
  int columns() const { return nx_; }
  // After cell_order and the permutation: the grains of columns [0, cx) are slots [0, first_in_column(cx)).
  std::int32_t first_in_column(int cx) const { return cell_start_[static_cast<std::size_t>(cx) * ny_]; }

  int parts() const { return parts_; }
  const PairList& part(int p) const { return p == 0 ? pairs : part_[static_cast<std::size_t>(p)]; }
  // The outer list part p's list was filtered from (its pairs, in the same order, and more).
  const PairList& outer_part(int p) const { return outer_[static_cast<std::size_t>(p)]; }
  std::size_t size() const;  // pairs over all parts
  std::size_t largest_part() const;
  double skin() const { return skin_; }
  double outer_skin() const { return outer_skin_; }
  PairList pairs;  // the whole list after build or merge_parts, else part 0
  std::size_t memory_bytes() const;

 private:
  // Appends the pairs of cell columns [cx0, cx1) to out (after its first out.n); Sorted: slot k
  // holds grain k (after prepare_sorted), else sorted_ maps slots to grains.
  template <bool Sorted>
  void append_pairs(int cx0, int cx1, const double* x, const double* y, const double* radius,
                    PairList& out) const;
  PairList& inner(int p) { return p == 0 ? pairs : part_[static_cast<std::size_t>(p)]; }
  std::vector<PairList> part_;   // pairs of parts 1 … P−1 (part 0 writes pairs directly)
  std::vector<PairList> outer_;  // the outer list of each part (0 … P−1)
  int parts_ = 1;
  double Lx_ = 0, Ly_ = 0, skin_ = 0, outer_skin_ = 0, cell_x_ = 1, cell_y_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<std::int32_t> cell_start_, cell_fill_, cell_index_, sorted_;
};

}  // namespace granmix
