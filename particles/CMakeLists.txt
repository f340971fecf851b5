# particles: the DEM. Depends on no other granmix module but common.
granmix_module(particles DEPS granmix_common OpenMP::OpenMP_CXX granmix_random123)
# The step kernels select between values computed for every lane (wall reflection and its
# contact-kick correction); with the default -ftrapping-math GCC keeps a division that might trap
# inside a branch and gives up vectorising the integration loop. No trapping changes no value.
# Without errno, sqrt is the instruction (no libm call kept for negative arguments), so the
# contact-force loop vectorises too; no code here reads errno.
# Every source of the step loop (simulation.cpp and the files split from it) gets them.
foreach(src simulation simulation_setup simulation_observables contact_forces list_update thread_balance
            skew_layout skew_blocks checkpoint)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/${src}.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-trapping-math;-fno-math-errno")
endforeach()
# No contraction of a*b + c into FMA, which rounds once instead of twice: the portable build's
# AVX-512 clones (GCC's avx512f target enables FMA), its AVX2 and SSE2 clones and a -march=native
# build then all give the same trajectory bit for bit (the initial state and the pair order too).
target_compile_options(granmix_particles PRIVATE -ffp-contract=off)

# An SSE2-only twin of this library for tests/ (the same sources, flags, includes and dependencies,
# without the kernels' AVX-512 / AVX2 clones): it must give the same trajectory bit for bit. Only
# in the plain portable build (no clones with --native; the sanitizer build would only repeat it).
if(NOT GRANMIX_NATIVE AND NOT GRANMIX_SANITIZE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  get_target_property(twin_sources granmix_particles SOURCES)
  add_library(granmix_particles_sse2 STATIC EXCLUDE_FROM_ALL ${twin_sources})
  foreach(prop INCLUDE_DIRECTORIES INTERFACE_INCLUDE_DIRECTORIES COMPILE_OPTIONS LINK_LIBRARIES
               INTERFACE_LINK_LIBRARIES)
    set_target_properties(granmix_particles_sse2 PROPERTIES ${prop} "$<TARGET_PROPERTY:granmix_particles,${prop}>")
  endforeach()
  target_compile_definitions(granmix_particles_sse2 PRIVATE GRANMIX_NO_CLONES)
endif()
