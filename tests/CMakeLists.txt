# One Catch2 executable per module folder (tests/<module>/*.cpp), registered with ctest through
# catch_discover_tests so each TEST_CASE is its own ctest entry.
add_library(granmix_test_main STATIC test_main.cpp)
# Catch2's own runner, unoptimised and (in the sanitizer build) uninstrumented: it checks none of
# granmix, and it took 117 s to compile instrumented at -O2 -g, 22 s at -O3.
set(test_main_options -O0)
if(GRANMIX_SANITIZE)
  list(APPEND test_main_options -fno-sanitize=all)
endif()
# GCC 12's flow analysis under ASan reports std::function members inside libstdc++'s <regex>
# as maybe uninitialized, a false positive: in the files that compile <regex> (Catch2's
# implementation in test_main.cpp, two tests of the program) it stays a warning, not an error.
if(GRANMIX_SANITIZE AND GRANMIX_WERROR AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(cases/test_scenes.cpp cases/test_reliability.cpp
                              PROPERTIES COMPILE_OPTIONS "-Wno-error=maybe-uninitialized")
  list(APPEND test_main_options -Wno-error=maybe-uninitialized)
endif()
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "${test_main_options}")
target_link_libraries(granmix_test_main PUBLIC Catch2::Catch2)
target_include_directories(granmix_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

function(granmix_test_folder folder)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(exe test_${folder})
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE granmix_test_main ${T_LIBS})
  target_compile_definitions(${exe} PRIVATE
    GRANMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRANMIX_BINARY="$<TARGET_FILE:granmix>")
  add_dependencies(${exe} granmix)  # end-to-end tests run the program
  # --warn NoTests: a ctest entry whose name filter matches nothing fails instead of passing empty.
  catch_discover_tests(${exe} TEST_PREFIX "${folder}: " EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 900)
endfunction()

granmix_test_folder(particles LIBS granmix_particles)
granmix_test_folder(continuum LIBS granmix_continuum)
granmix_test_folder(interface LIBS granmix_interface)
granmix_test_folder(analysis LIBS granmix_analysis)
granmix_test_folder(compare LIBS granmix_compare)
# tests/cases/: the granmix program (app/) end to end and its parts, on the scenes in cases/.
granmix_test_folder(cases LIBS granmix_app)

# The portable build's DEM kernels have AVX-512 and AVX2 clones chosen from the CPU at load time.
# The SSE2-only twin of the particles library (particles/CMakeLists.txt) must give the same
# trajectory bit for bit as whichever clone this CPU runs.
if(TARGET granmix_particles_sse2)
  add_executable(dem_bench_sse2 ${PROJECT_SOURCE_DIR}/bench/dem_bench_main.cpp)
  target_link_libraries(dem_bench_sse2 PRIVATE granmix_particles_sse2)
  add_test(NAME "particles: an SSE2-only build and the multiversioned build give the same trajectory"
           COMMAND ${CMAKE_COMMAND} -DA=$<TARGET_FILE:dem_bench> -DB=$<TARGET_FILE:dem_bench_sse2>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/same_state_hash.cmake)
endif()
# The distance-test kernels (AVX-512, AVX2, the portable loop; particles/simulation.cpp) must give
# the same trajectory; a kernel this CPU lacks falls back to the portable loop.
foreach(kernel portable avx2)
  add_test(NAME "particles: the ${kernel} distance test and the default one give the same trajectory, 2 threads"
           COMMAND ${CMAKE_COMMAND} -DA=$<TARGET_FILE:dem_bench> -DB=$<TARGET_FILE:dem_bench>
                   -DENV_B=GRANMIX_PAIR_KERNEL=${kernel} -DTHREADS=2
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/same_state_hash.cmake)
endforeach()

# Time-skewed blocks (one thread; GRANMIX_SKEW, particles/simulation.cpp "Skew") must give the
# plain step loop's trajectory: forced on for the paper's 5085 grains (63 slabs of 4 columns), and
# the blocks must really have run (a count of blocks ≥ 100 in dem_bench's line).
add_test(NAME "particles: time-skewed blocks and the plain step loop give the same trajectory, 1 thread"
         COMMAND ${CMAKE_COMMAND} -DA=$<TARGET_FILE:dem_bench> -DB=$<TARGET_FILE:dem_bench>
                 -DENV_A=GRANMIX_SKEW=off -DENV_B=GRANMIX_SKEW=on -DENV2_B=GRANMIX_SKEW_SHAPE=4,16,8
                 "-DEXPECT_B=skewed blocks [0-9.]+ s \\([1-9][0-9][0-9]+, " -DTHREADS=1
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/same_state_hash.cmake)

# libFuzzer target for the case parser (clang only): cmake -DGRANMIX_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
if(GRANMIX_FUZZ)
  add_executable(fuzz_case_parser fuzz/fuzz_case_parser.cpp)
  target_compile_options(fuzz_case_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_case_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_case_parser PRIVATE granmix_app)
endif()
