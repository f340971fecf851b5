// Per-grain arrays whose starts are staggered within a page.
//
// The step's loops stream 15–20 per-grain arrays at the same index. Large allocations come from
// mmap, page-aligned plus the same 16-byte header, so element i of every array falls in the same
// L1 set (a 48 kB, 12-way L1 indexes sets by address bits 6–11): more streams than ways, and
// lines evict each other. Small arrays from the heap land at unrelated offsets, so the effect
// appears only beyond ≈ 10⁴ grains: the plain loop ran 3.0–3.1 ns per grain and step at 5·10⁴
// grains against 2.6–2.7 with the starts staggered, and 4.6 against 3.6 at 2·10⁵ (bench/README,
// fourteenth session). Staggering changes only where the data lies, never a result.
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
