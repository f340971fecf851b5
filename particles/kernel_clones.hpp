// Function multiversioning for the portable build: the hot kernels get AVX-512 and AVX2 clones
// chosen at load time (ifunc) on CPUs that have them, and the SSE2 "default" clone elsewhere. The
// particles module is compiled with -ffp-contract=off (particles/CMakeLists.txt; GCC's avx512f
// target would otherwise fuse multiply-adds), so every clone, and a -march=native build, executes
// the same IEEE double operations in the same order and gives bit-identical results (the same
// trajectory on any x86-64, any thread count). Caged bench without and with the AVX-512 clone: 2.10 and
// 2.49·10⁸ on 1 thread, 2.96 and 3.39·10⁸ on 2 (interleaved, 6 rounds). Builds that already target AVX2
// (-march=native) skip the clones.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX2__) && \
    !defined(GRANMIX_NO_CLONES)
#define GRANMIX_KERNEL __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define GRANMIX_KERNEL
#endif
