// Per-grain arrays that start on a cache line, staggered within the page.
//
// The step's loops stream 15–20 per-grain arrays at the same index with 64-byte vectors. Large
// allocations come from mmap, page-aligned plus glibc's 16-byte header: no vector lay within one
// line, and element i of every array fell in the same L1 set (a 48 kB, 12-way L1 indexes sets by
// address bits 6–11). Both are mended here. Measured (bench/README), plain
// loop at 5·10⁴ grains: 3.0–3.1 ns per grain and step before, 2.6 with the starts on lines and
// staggered, 3.0–3.3 staggered but one or two doubles off a line; so the alignment is what
// mattered there. (At 2·10⁵: 4.6 → 3.6 ns.) Where the data lies changes no result.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace granmix {

namespace detail {
// Staggers every allocation of at least kColourFrom bytes by a multiple of 5 cache lines modulo
// the page (5 is prime to 64: 64 allocations in a row get distinct sets).
constexpr std::size_t kColourFrom = 64 * 1024, kPage = 4096, kLine = 64;
inline std::size_t next_colour() {
  static std::atomic<unsigned> count{0};
  return (5u * count.fetch_add(1, std::memory_order_relaxed) % 64u) * kLine;
}
}  // namespace detail

template <class T>
struct ColouredAllocator {
  using value_type = T;
  ColouredAllocator() = default;
  template <class U>
  ColouredAllocator(const ColouredAllocator<U>&) noexcept {}

  T* allocate(std::size_t count) {
    if (count > (static_cast<std::size_t>(-1) - 2 * detail::kPage) / sizeof(T))
      throw std::bad_array_new_length();
    const std::size_t bytes = count * sizeof(T);
    if (bytes < detail::kColourFrom)
      return static_cast<T*>(::operator new(bytes, std::align_val_t(detail::kLine)));
    // (Small arrays too start on a cache line: the vector loops' accesses stay within lines.)
    // A page-aligned block two pages longer; the data start one line past the page start plus the
    // colour; the block's address in the line before the data.
    char* block =
        static_cast<char*>(::operator new(bytes + 2 * detail::kPage, std::align_val_t(detail::kPage)));
    char* data = block + detail::kLine + detail::next_colour();
    reinterpret_cast<char**>(data)[-1] = block;
    return reinterpret_cast<T*>(data);
  }
  void deallocate(T* p, std::size_t count) noexcept {
    const std::size_t bytes = count * sizeof(T);
    if (bytes < detail::kColourFrom) {
      ::operator delete(p, std::align_val_t(detail::kLine));
      return;
    }
    ::operator delete(reinterpret_cast<char**>(p)[-1], std::align_val_t(detail::kPage));
  }
  template <class U>
  bool operator==(const ColouredAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const ColouredAllocator<U>&) const noexcept {
    return false;
  }
};

// A per-grain array (std::vector with staggered large allocations).
template <class T>
using GrainArray = std::vector<T, ColouredAllocator<T>>;

}  // namespace granmix
