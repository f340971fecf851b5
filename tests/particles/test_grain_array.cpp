// GrainArray (particles/grain_array.hpp): per-grain arrays start on a cache line (the vector loops'
// accesses stay within lines), the large ones at staggered offsets within a page (element i of
// the step's 15–20 streams not in one L1 set).
#include <catch2/catch.hpp>
#include <cstdint>
#include <numeric>
#include <set>
#include <vector>

#include "particles/grain_array.hpp"

using namespace granmix;

namespace {
std::uintptr_t page_offset(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 4096; }
}  // namespace

TEST_CASE("large grain arrays start on distinct cache-line offsets within a page", "[grain_array]") {
  // 20 arrays of 10⁵ doubles, as the step streams: mmap would place each at the same page offset.
  std::vector<GrainArray<double>> arrays(20);
  std::set<std::uintptr_t> lines;
  for (auto& a : arrays) {
    a.assign(100000, 1.5);
    const std::uintptr_t off = page_offset(a.data());
    CHECK(off % 64 == 0);  // whole cache lines (and 64-byte vector alignment)
    lines.insert(off / 64);
  }
  // Consecutive colours are 5 lines apart modulo 64 lines: 20 arrays, 20 distinct offsets.
  CHECK(lines.size() == arrays.size());
}

TEST_CASE("grain arrays keep their contents through growth, copies and swaps", "[grain_array]") {
  GrainArray<std::int32_t> a(10);  // small: an ordinary allocation, on a cache line too
  CHECK(reinterpret_cast<std::uintptr_t>(a.data()) % 64 == 0);
  std::iota(a.begin(), a.end(), 0);
  a.resize(200000);  // grows past the staggering threshold: reallocated, contents moved
  CHECK(a[9] == 9);
  CHECK(a[199999] == 0);
  a[199999] = 7;
  GrainArray<std::int32_t> b = a;  // a copy has its own staggered block
  CHECK(b.data() != a.data());
  CHECK(b[199999] == 7);
  GrainArray<std::int32_t> c(5, 3);
  c.swap(b);  // stateless allocators: swapping exchanges the blocks
  CHECK(c.size() == 200000);
  CHECK(b.size() == 5);
  CHECK(c[9] == 9);
  b.clear();
  b.shrink_to_fit();  // frees a small block; c and a free their large ones at scope end
  CHECK(b.capacity() == 0);
}
