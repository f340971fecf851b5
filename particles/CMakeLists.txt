# particles: the DEM. Depends on no other granmix module.
granmix_module(particles DEPS OpenMP::OpenMP_CXX granmix_random123)
# The step kernels select between values computed for every lane (wall reflection and its
# contact-kick correction); with the default -ftrapping-math GCC keeps a division that might trap
# inside a branch and gives up vectorising the integration loop. No trapping changes no value.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/simulation.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# No contraction of a*b + c into FMA, which rounds once instead of twice: the portable build's
# AVX-512 clones (GCC's avx512f target enables FMA), its AVX2 and SSE2 clones and a -march=native
# build then all give the same trajectory bit for bit (the initial state and the pair order too).
target_compile_options(granmix_particles PRIVATE -ffp-contract=off)
