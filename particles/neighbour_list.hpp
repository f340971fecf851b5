// Cell list and flattened half Verlet list for disks in a tray periodic in x (length Lx) with walls
// at y = 0, Ly. A pair (i, j) is listed when |r_i − r_j| < R_i + R_j + skin; the periodic image is
// stored as a shift added to x_i − x_j, valid while positions stay unwrapped until the next build.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace granmix {

// Listed pairs as a structure of arrays. The vectors are storage: they only grow (to the largest
// list seen, so a rebuild neither reallocates nor re-initialises them) and n pairs are valid.
struct PairList {
  std::vector<std::int32_t> i, j;  // pair members, i < j not implied
  std::vector<double> shift;       // cm, added to x_i − x_j
  std::vector<double> contact2;    // (R_i + R_j)², the squared contact distance of the pair
  std::size_t n = 0;

  std::size_t size() const { return n; }
  // Grows the storage to at least cap pairs, keeping the first n.
  void reserve(std::size_t cap);
  // Appends o's pairs after these.
  void append(const PairList& o);
  std::size_t memory_bytes() const;
};

class NeighbourList {
 public:
  // Sets the geometry; cell side ≥ max diameter + skin. Throws std::invalid_argument when the tray
  // is shorter than three cells in x.
  void configure(double Lx, double Ly, double max_diameter, double skin);
  // Cell-sorted order of the particles (stable counting sort, cells x-major): order[k] is the old
  // index of the particle that goes to slot k. x must lie in [0, Lx).
  void cell_order(const double* x, const double* y, std::size_t n, std::vector<std::int32_t>& order);
  // The same in two steps, the first one split over threads: prepare_cells(n) once, then
  // assign_cells for disjoint ranges [a, e) that cover [0, n) (concurrently), then
  // cell_order_assigned.
  void prepare_cells(std::size_t n) { cell_index_.resize(n); }
  void assign_cells(const double* x, const double* y, std::size_t a, std::size_t e);
  void cell_order_assigned(std::size_t n, std::vector<std::int32_t>& order);
  // Builds the half list from positions in [0, Lx) × [0, Ly] and radii.
  void build(const double* x, const double* y, const double* radius, std::size_t n);
  // The same for particles already permuted into the order of the last cell_order call (same
  // positions, no second sort), split over threads: prepare_sorted once, then build_part(p, …)
  // for p = 0 … P−1 (concurrently: part p writes only its own buffers), part p taking the cell
  // columns [cx0, cx1) with the parts' columns consecutive from 0 to columns(). The parts in
  // order are build's list, pair for pair, for any P and any such split; the thread that built a
  // part can use it in place (part(p)), or merge_parts() joins them into one (part(0)).
  void prepare_sorted(int parts);
  void build_part(int part, int cx0, int cx1, const double* x, const double* y, const double* radius);
  void merge_parts();
  int columns() const { return nx_; }
  // After cell_order and the permutation: the grains of columns [0, cx) are slots [0, first_in_column(cx)).
  std::int32_t first_in_column(int cx) const { return cell_start_[static_cast<std::size_t>(cx) * ny_]; }

  int parts() const { return parts_; }
  const PairList& part(int p) const { return p == 0 ? pairs : part_[static_cast<std::size_t>(p)]; }
  std::size_t size() const;              // pairs over all parts
  std::size_t largest_part() const;
  double skin() const { return skin_; }
  PairList pairs;  // the whole list after build or merge_parts, else part 0
  std::size_t memory_bytes() const;

 private:
  // Appends the pairs of cell columns [cx0, cx1) to out (after its first out.n); Sorted: slot k
  // holds grain k (after prepare_sorted), else sorted_ maps slots to grains.
  template <bool Sorted>
  void append_pairs(int cx0, int cx1, const double* x, const double* y, const double* radius, PairList& out) const;
  std::vector<PairList> part_;  // pairs of parts 1 … P−1 (part 0 writes pairs directly)
  int parts_ = 1;
  double Lx_ = 0, Ly_ = 0, skin_ = 0, cell_x_ = 1, cell_y_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<std::int32_t> cell_start_, cell_fill_, cell_index_, sorted_;
};

}  // namespace granmix
