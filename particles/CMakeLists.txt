# particles: the DEM. Depends on no other granmix module.
granmix_module(particles DEPS OpenMP::OpenMP_CXX granmix_random123)
# The step kernels select between values computed for every lane (wall reflection and its
# contact-kick correction); with the default -ftrapping-math GCC keeps a division that might trap
# inside a branch and gives up vectorising the integration loop. No trapping changes no value.
# The portable build's AVX-512 clones would contract a*b + c into FMA (GCC's avx512f target enables
# it), which rounds once instead of twice: no contraction keeps every clone's result bit-identical.
if(GRANMIX_NATIVE)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/simulation.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
else()
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/simulation.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
endif()
